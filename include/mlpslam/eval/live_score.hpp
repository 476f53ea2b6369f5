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

#include <cstddef>
#include <span>
#include <vector>

namespace mlpslam::eval {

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
            if (labels[i] != PointLabel::Static && labels[i] != PointLabel::Dynamic) continue;
            candidates.add(g.label, predicted);
            if (g.label == kDynamicClass && !(g.motion_px >= min_motion_px)) continue;
            observable.add(g.label, predicted);
        }
    }
};

}  // namespace mlpslam::eval
