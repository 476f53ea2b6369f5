#pragma once
/// @file eval/live_score.hpp
/// Scores the labels a running pipeline gives its points against the geometric ground truth of
/// `mlpslam label` (the 3-D-box rule of label/geometry.hpp): Table 1 measured live, on the
/// points and errors the tracker really has (errors from the estimated coarse pose, not from
/// ground truth). Eigen only.

#include <mlpslam/camera.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/label/geometry.hpp>
#include <mlpslam/label/objects.hpp>
#include <mlpslam/types.hpp>

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace mlpslam::eval {

/// The depth ranges of LiveScore::in_box_by_depth: [0, 10), [10, 20), [20, 40), [40, inf) m of the
/// point's stereo depth in the previous frame (the one its label is computed from).
inline constexpr std::array<double, 3> kLiveScoreDepthEdgesM{10.0, 20.0, 40.0};
inline constexpr std::size_t kLiveScoreDepthBins = kLiveScoreDepthEdgesM.size() + 1;
inline constexpr std::size_t kObjectClassCount = static_cast<std::size_t>(ObjectClass::Unknown) + 1;

/// Confusion matrices of live labels (dynamic positive) over a run.
struct LiveScore {
    /// Every in-box point the 3-D-box rule labels and does not call ambiguous; predicted dynamic
    /// when the pipeline's label is Dynamic (whatever decided it: the classifier or the mode).
    ConfusionMatrix in_box;
    /// The points the classifier judged (labels Static or Dynamic), not ambiguous.
    ConfusionMatrix candidates;
    /// `candidates` less the dynamic points whose own motion moves them by under `min_motion_px`
    /// between the two frames (Table 1's observable filter: --drop-ambiguous --min-motion-px 1).
    ConfusionMatrix observable;
    std::size_t ambiguous = 0;  ///< points left out as ambiguous
    double min_motion_px = 1.0;
    /// `in_box` broken down by the class of the object whose box holds the point (ObjectClass
    /// order) and by the point's depth (kLiveScoreDepthEdgesM): which objects and ranges the
    /// misjudged points come from. A static point predicted dynamic (a false positive) is a
    /// static point the map loses.
    std::array<ConfusionMatrix, kObjectClassCount> in_box_by_class{};
    std::array<ConfusionMatrix, kLiveScoreDepthBins> in_box_by_depth{};

    /// The share of the static in-box points predicted dynamic: fp / (fp + tn) of `in_box` (0
    /// without static points). Issue 19 calls it the static-point loss.
    [[nodiscard]] double static_point_loss() const noexcept {
        const auto statics = in_box.false_positive + in_box.true_negative;
        return statics > 0 ? static_cast<double>(in_box.false_positive) / static_cast<double>(statics) : 0.0;
    }

    /// The bin of kLiveScoreDepthEdgesM that holds `depth_m` (a non-finite depth goes to the last).
    [[nodiscard]] static std::size_t depth_bin(double depth_m) noexcept {
        std::size_t b = 0;
        while (b < kLiveScoreDepthEdgesM.size() && depth_m >= kLiveScoreDepthEdgesM[b]) ++b;
        return depth_m == depth_m ? b : kLiveScoreDepthBins - 1;
    }

    /// Adds one frame pair: `labels[i]` is the pipeline's label of `points[i]`; `motion` the
    /// ground-truth T_{t<-t-1}; `previous`/`current` the objects of both frames.
    void add(const StereoCamera& camera, const RigidMotion& motion, const std::vector<label::FrameObject>& previous,
             const std::vector<label::FrameObject>& current, std::span<const Correspondence> points,
             std::span<const PointLabel> labels, const label::LabelMarginConfig& margin = {}) {
        const std::size_t n = points.size() < labels.size() ? points.size() : labels.size();
        for (std::size_t i = 0; i < n; ++i) {
            const label::GeometricLabel g = label::label_correspondence(camera, motion, previous, current, points[i], margin);
            if (g.outcome != label::LabelOutcome::Labelled) continue;
            if (g.ambiguous) {
                ++ambiguous;
                continue;
            }
            const std::uint8_t predicted = labels[i] == PointLabel::Dynamic ? kDynamicClass : kStaticClass;
            in_box.add(g.label, predicted);
            in_box_by_class[static_cast<std::size_t>(g.object_class) < kObjectClassCount
                                ? static_cast<std::size_t>(g.object_class)
                                : kObjectClassCount - 1]
                .add(g.label, predicted);
            in_box_by_depth[depth_bin(points[i].depth1_m)].add(g.label, predicted);
            if (labels[i] != PointLabel::Static && labels[i] != PointLabel::Dynamic) continue;
            candidates.add(g.label, predicted);
            if (g.label == kDynamicClass && !(g.motion_px >= min_motion_px)) continue;
            observable.add(g.label, predicted);
        }
    }
};

}  // namespace mlpslam::eval
