#pragma once
/// @file pipeline/box_verdicts.hpp
/// BoxVerdicts: what the classifier modes decided about each box of a frame, from the labels of
/// its judged candidates. FilterPipeline::refuses_unjudged reads it for the keypoints no
/// correspondence judged (a box's new keypoints follow its judged ones), and a host may read it
/// (FilterPipeline::box_verdicts). docs/architecture.md, "Unjudged keypoints".

#include <mlpslam/frame.hpp>
#include <mlpslam/types.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mlpslam {

/// What the classifier modes decided about one box of a frame: how many of its candidates were
/// judged, and how many of them were labelled Dynamic (after the evidence stage).
struct BoxVerdict {
    std::uint32_t judged = 0;
    std::uint32_t dynamic = 0;
    /// The box as a whole is refused: none of its candidates was judged (nothing says it is
    /// still), or at least half of them were labelled Dynamic.
    [[nodiscard]] constexpr bool refused() const noexcept { return judged == 0 || 2 * dynamic >= judged; }
};

/// The BoxVerdict of every box of the last frame tallied, with the boxes themselves, so a caller
/// can tell whether the boxes it holds are the ones judged. Each frame stands alone (a track's
/// earlier verdicts are not carried: tried, no gain over the suite's seeds, docs/architecture.md).
/// A warmed-up instance does not allocate.
class BoxVerdicts {
public:
    /// Forgets the last frame (no boxes judged).
    void clear() noexcept {
        verdicts_.clear();
        boxes_.clear();
    }

    /// Tallies the candidates `judged` (indices into frame's correspondences) by frame.box_of_point,
    /// from their frame.labels.
    void tally(const FrameData& frame, std::span<const std::size_t> judged) {
        verdicts_.assign(frame.boxes.size(), BoxVerdict{});
        boxes_.assign(frame.boxes.begin(), frame.boxes.end());
        for (const std::size_t i : judged) {
            if (i >= frame.box_of_point.size() || i >= frame.labels.size()) continue;
            const int b = frame.box_of_point[i];
            if (b < 0 || static_cast<std::size_t>(b) >= verdicts_.size()) continue;
            BoxVerdict& v = verdicts_[static_cast<std::size_t>(b)];
            ++v.judged;
            v.dynamic += frame.labels[i] == PointLabel::Dynamic;
        }
    }

    /// Whether `boxes` are the boxes of the last tally (the same rectangles, classes and tracks,
    /// in the same order).
    [[nodiscard]] bool tallied(std::span<const ObjectBox> boxes) const noexcept {
        if (boxes.size() != boxes_.size()) return false;
        for (std::size_t b = 0; b < boxes.size(); ++b) {
            const ObjectBox& x = boxes[b];
            const ObjectBox& y = boxes_[b];
            if (x.object_class != y.object_class || x.track_id != y.track_id || x.box.x_min != y.box.x_min ||
                x.box.y_min != y.box.y_min || x.box.x_max != y.box.x_max || x.box.y_max != y.box.y_max)
                return false;
        }
        return true;
    }

    /// One verdict per box of the last tally, in the frame's box order (empty after clear()).
    [[nodiscard]] std::span<const BoxVerdict> verdicts() const noexcept { return verdicts_; }

private:
    std::vector<BoxVerdict> verdicts_;
    std::vector<ObjectBox> boxes_;
};

}  // namespace mlpslam
