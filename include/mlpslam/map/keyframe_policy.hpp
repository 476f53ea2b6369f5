#pragma once
/// @file map/keyframe_policy.hpp
/// When a tracked frame becomes a keyframe: ORB-SLAM2's stereo rules of NeedNewKeyFrame. Eigen
/// free, no state.
/// @note ORB-SLAM2 Tracking::NeedNewKeyFrame (stereo branch).

#include <mlpslam/error.hpp>

#include <cstddef>

namespace mlpslam {

/// Settings of the keyframe decision; the defaults are ORB-SLAM2's for a 10 Hz stereo camera.
struct KeyFramePolicy {
    std::size_t max_frames = 10;   ///< frames since the last keyframe that force one (= fps)
    std::size_t min_frames = 0;    ///< frames since the last keyframe before one may come when mapping is idle
    /// Local mapping is idle: true here, because mapping runs synchronously after each keyframe
    /// (ORB-SLAM2 asks its mapping thread).
    bool mapping_idle = true;
    double reference_ratio = 0.75;       ///< tracked inliers under this fraction of the reference keyframe's points
    double reference_ratio_first = 0.4;  ///< the same while the map holds a single keyframe
    double weak_ratio = 0.25;            ///< tracked inliers under this fraction force a keyframe
    std::size_t close_tracked_max = 100; ///< fewer tracked close points than this ...
    std::size_t close_untracked_min = 70;  ///< ... and more untracked close points: insert for close points
    std::size_t min_inliers = 15;        ///< a keyframe needs more tracked inliers than this

    void validate() const {
        if (!(reference_ratio > 0.0 && reference_ratio <= 1.0) || !(weak_ratio >= 0.0 && weak_ratio <= 1.0) ||
            max_frames < 1)
            throw InvalidArgument("KeyFramePolicy: ratios in (0, 1], max_frames >= 1");
    }
};

/// What the decision looks at.
struct KeyFrameEvidence {
    std::size_t frames_since_last = 0;   ///< frames since the last keyframe (1 = the previous frame was one)
    std::size_t keyframes = 0;           ///< keyframes in the map
    std::size_t inliers = 0;             ///< map points tracked in this frame (pose inliers)
    std::size_t reference_tracked = 0;   ///< points of the reference keyframe with enough observations
    std::size_t close_tracked = 0;       ///< close stereo keypoints matched to an inlier map point
    std::size_t close_untracked = 0;     ///< close stereo keypoints without a map point, not refused
};

/// ORB-SLAM2's stereo rule: (frames since last >= max_frames, or >= min_frames with mapping
/// idle, or inliers < weak_ratio x reference, or close points needed) and (inliers <
/// reference_ratio x reference or close points needed) and inliers > min_inliers; close points
/// are needed with fewer than close_tracked_max tracked and more than close_untracked_min
/// untracked.
[[nodiscard]] inline bool need_keyframe(const KeyFramePolicy& policy, const KeyFrameEvidence& e) noexcept {
    const double ratio = e.keyframes < 2 ? policy.reference_ratio_first : policy.reference_ratio;
    const auto reference = static_cast<double>(e.reference_tracked);
    const auto inliers = static_cast<double>(e.inliers);
    const bool need_close = e.close_tracked < policy.close_tracked_max && e.close_untracked > policy.close_untracked_min;
    const bool c1a = e.frames_since_last >= policy.max_frames;
    const bool c1b = e.frames_since_last >= policy.min_frames && policy.mapping_idle;
    const bool c1c = inliers < policy.weak_ratio * reference || need_close;
    const bool c2 = (inliers < ratio * reference || need_close) && e.inliers > policy.min_inliers;
    return (c1a || c1b || c1c) && c2;
}

}  // namespace mlpslam
