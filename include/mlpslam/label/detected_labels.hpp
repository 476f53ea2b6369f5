#pragma once
/// @file label/detected_labels.hpp
/// Labelled rows as a detector sees them. The ground-truth label of each correspondence
/// (label_correspondence, label_from_object_ids) is kept, but which rows exist and how they are
/// grouped is decided by the detector stand-in's boxes (detection/stand_in.hpp), as in a live
/// run with `--detector noisy`:
/// - a point in no detected box is no row (the pipeline never judges it: a missed object, or the
///   part of an object a jittered box leaves out);
/// - a point in a detected box that no ground-truth box holds is a static background row (a false
///   positive, or the part of the background a jittered box takes in);
/// - every row's track is the detected box's tracker id and its class the detection's, so the
///   box-context features a model is trained on (stages/box_context.hpp, grouped by frame and
///   track) are computed over the detector's groups, which is what the pipeline feeds it.
/// Eigen only.

#include <mlpslam/camera.hpp>
#include <mlpslam/detection/stand_in.hpp>
#include <mlpslam/label/geometry.hpp>
#include <mlpslam/label/objects.hpp>
#include <mlpslam/stages/depth_filter.hpp>
#include <mlpslam/types.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mlpslam::label {

/// The stand-in's boxes for every frame of `by_frame`: the boxes a detector would report for the
/// ground-truth objects (boxes_from_objects: the potentially dynamic classes in the image),
/// through DetectorStandInConfig's noise and tracker, seeded by its seed, in frame order.
/// @throws InvalidArgument on a bad config or a camera without an image size.
[[nodiscard]] inline DetectedSequence detect_objects(std::span<const std::vector<FrameObject>> by_frame,
                                                     const StereoCamera& camera, const DetectorStandInConfig& config) {
    std::vector<std::vector<ObjectBox>> truth(by_frame.size());
    std::vector<std::vector<std::uint8_t>> moving(by_frame.size());
    for (std::size_t t = 0; t < by_frame.size(); ++t) boxes_from_objects(by_frame[t], truth[t], moving[t]);
    return detect_sequence(truth, moving, DetectorGeometry::from_camera(camera, config.camera_height_m), config);
}

/// The row of correspondence `c` as the detected boxes of its current frame give it, from its
/// ground-truth label `truth`: no row (OutsideBoxes) when no detected box holds the current pixel
/// (box_at, the pipeline's assignment); a static background row when one does but no
/// ground-truth box did (NoDepth without a stereo depth); otherwise `truth` with the detected
/// box's track id and class. The other outcomes (no depth, no previous box, behind the camera)
/// pass through.
[[nodiscard]] inline GeometricLabel label_in_detections(GeometricLabel truth, const Correspondence& c,
                                                        std::span<const ObjectBox> detections) noexcept {
    const int b = box_at(c.u2, c.v2, detections);
    if (b < 0) return GeometricLabel{};  // OutsideBoxes
    if (truth.outcome == LabelOutcome::OutsideBoxes) {
        truth = GeometricLabel{};
        truth.outcome = c.has_depth1() ? LabelOutcome::Labelled : LabelOutcome::NoDepth;
        truth.label = kStaticClass;
    }
    if (truth.outcome != LabelOutcome::Labelled) return truth;
    const ObjectBox& box = detections[static_cast<std::size_t>(b)];
    truth.track_id = box.track_id;
    truth.object_class = box.object_class;
    return truth;
}

/// What a labeller needs of the stand-in: the detected boxes of a whole sequence, computed once
/// (Noisy), or nothing (Ideal: every label passes unchanged).
class SequenceDetections {
public:
    /// @throws InvalidArgument on a bad config or a camera without an image size.
    SequenceDetections(std::span<const std::vector<FrameObject>> by_frame, const StereoCamera& camera,
                       const DetectorStandInConfig& config)
        : active_((config.validate(), config.kind == DetectorKind::Noisy)) {
        if (active_) detected_ = detect_objects(by_frame, camera, config);
    }

    /// True when the detector's boxes decide the rows (Noisy).
    [[nodiscard]] bool active() const noexcept { return active_; }
    /// The row of `c` in frame t: label_in_detections with frame t's boxes, or `truth` unchanged.
    [[nodiscard]] GeometricLabel label(GeometricLabel truth, const Correspondence& c, std::size_t t) const noexcept {
        return active_ ? label_in_detections(truth, c, detected_.boxes[t]) : truth;
    }
    /// The stand-in's counts (zeros when not active).
    [[nodiscard]] const DetectorStandInStats& stats() const noexcept { return detected_.stats; }

private:
    bool active_;
    DetectedSequence detected_;
};

}  // namespace mlpslam::label
