#pragma once
/// @file frame.hpp
/// FrameData: what one frame hands to the stages and what they write back. Vectors are reused
/// from frame to frame, so a warmed-up pipeline does not allocate.

#include <mlpslam/camera.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/types.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace mlpslam {

/// Input of one frame (views of the frontend's data) and the per-point results of the stages.
struct FrameData {
    // ---- input, owned by the frontend ----
    StereoCamera camera;
    std::span<const Correspondence> correspondences;
    std::span<const ObjectBox> boxes;
    GrayImageView previous_left;
    GrayImageView current_left;
    RigidMotion motion_prior;  ///< T_{t<-t-1} guess (constant velocity, IMU, or identity)
    /// Ground truth, for diagnosis only (FilterMode::Oracle): entry b is non-zero when the object
    /// of boxes[b] truly moves. Empty when unknown.
    std::span<const std::uint8_t> box_is_moving;

    // ---- results, one entry per correspondence ----
    std::vector<PointLabel> labels;
    std::vector<int> box_of_point;          ///< -1 outside every box
    std::vector<ErrorFeature> errors;       ///< filled for Candidate points
    RigidMotion coarse_motion;              ///< T_{t<-t-1} from outside + background points
    RigidMotion fine_motion;                ///< T_{t<-t-1} from every static point

    /// Resizes the per-point results to the number of correspondences.
    void prepare() {
        labels.resize(correspondences.size());
        box_of_point.resize(correspondences.size());
        errors.resize(correspondences.size());
    }
};

}  // namespace mlpslam
