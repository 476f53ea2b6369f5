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
    /// motion_prior is a measured motion (a velocity from tracked frames, an IMU), not a guess:
    /// the pose solver may then refuse a consensus that contradicts it (RobustPoseSolverConfig::
    /// max_motion_model_deviation_m). false (an identity guess, the first frames): nothing refused.
    bool motion_prior_measured = false;
    /// Ground truth, for diagnosis only (FilterMode::Oracle): entry b is non-zero when the object
    /// of boxes[b] truly moves. Empty when unknown.
    std::span<const std::uint8_t> box_is_moving;
    /// Identity over time of each correspondence's feature (a feature track or map point id;
    /// kNoPointId = 0 means none, so a host whose ids start at 0, as ORB-SLAM2's mnId, passes
    /// id + 1), for a pipeline that keeps evidence per point (stages/dynamic_belief.hpp). Empty
    /// or one per correspondence; empty: the evidence is kept per object only.
    std::span<const std::uint64_t> point_ids;
    /// This call re-runs the frame of the previous process() call (the frontend matched the
    /// same images again): evidence over time replaces that call's instead of adding to it.
    bool repeat_of_last_frame = false;

    // ---- results, one entry per correspondence ----
    std::vector<PointLabel> labels;
    std::vector<int> box_of_point;          ///< -1 outside every box
    std::vector<ErrorFeature> errors;       ///< filled for the in-box points (Candidate and Background)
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
