#pragma once
/// @file vo/detector.hpp
/// The detector stand-in applied to a StereoSequence: its ground-truth boxes and moving flags
/// replaced by the stand-in's (detection/stand_in.hpp). Part of mlpslam::opencv.

#include <mlpslam/detection/stand_in.hpp>
#include <mlpslam/vo/sequence.hpp>

namespace mlpslam::vo {

/// The counts of an Ideal stand-in over `sequence`: every box in is a box out.
[[nodiscard]] inline DetectorStandInStats apply_detector_counts(const StereoSequence& sequence) noexcept {
    DetectorStandInStats stats;
    for (const auto& frame : sequence.boxes) {
        for (const auto& b : frame) stats.truth_boxes += b.box.is_valid();
        stats.detections += frame.size();
        stats.output_boxes += frame.size();
    }
    return stats;
}

/// Replaces the boxes and moving flags of `sequence` by what the stand-in gives for them (Ideal:
/// unchanged), with the geometry of the sequence's camera; a sequence without boxes is left
/// alone. Call it after restrict_frames: frame t of the noise is frame t of the run.
/// @throws InvalidArgument on a bad config or a camera without an image size.
inline DetectorStandInStats apply_detector(StereoSequence& sequence, const DetectorStandInConfig& config) {
    config.validate();
    if (config.kind == DetectorKind::Ideal || !sequence.has_boxes()) return apply_detector_counts(sequence);
    DetectedSequence d = detect_sequence(sequence.boxes, sequence.box_is_moving,
                                         DetectorGeometry::from_camera(sequence.camera, config.camera_height_m), config);
    sequence.boxes = std::move(d.boxes);
    sequence.box_is_moving = std::move(d.box_is_moving);
    return d.stats;
}

}  // namespace mlpslam::vo
