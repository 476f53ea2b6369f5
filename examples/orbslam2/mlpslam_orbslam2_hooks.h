#pragma once
// mlpslam_orbslam2_hooks.h: the calls ORB-SLAM2's own code makes into mlpslam (examples/orbslam2/).
//
// scripts/orbslam2_host.sh inserts each call at one named place of ORB-SLAM2's Tracking.cc,
// LocalMapping.cc and ORBmatcher.cc (docs/frontend_adapter.md lists them); nothing else of
// ORB-SLAM2 changes. This header is compiled as ORB-SLAM2 compiles (C++14): declarations only.
// Until a filter host is installed (mlpslam::orbslam2::install_filters) every hook does nothing,
// so a build with the hooks and no filters is ORB-SLAM2 as published.

namespace ORB_SLAM2 {
class Frame;
class KeyFrame;
}  // namespace ORB_SLAM2

namespace mlpslam_orbslam2 {

/// Tracking::TrackReferenceKeyFrame and Tracking::TrackWithMotionModel, just before their
/// Optimizer::PoseOptimization: judges the frame's matches to the last frame with the filters and
/// takes every refused point out of `current` (its map point slot emptied), so that neither the
/// pose optimisation nor TrackLocalMap uses it. An error in the filters ends the process with a
/// message (ORB-SLAM2 is not exception-safe).
void filter_tracked_frame(const ORB_SLAM2::Frame& last, ORB_SLAM2::Frame& current);

/// Tracking::TrackLocalMap, after SearchLocalPoints: empties again the slots of the refused
/// keypoints that the local-map search matched, and every slot the search gave a map point the
/// filters refused in this frame.
void refuse_local_map_matches(ORB_SLAM2::Frame& current);

/// Tracking::StereoInitialization and Tracking::CreateNewKeyFrame, before a keypoint becomes a
/// map point: true when the filters refused keypoint `index` of `frame`.
bool refuses_keypoint(const ORB_SLAM2::Frame& frame, int index);

/// Tracking::StereoInitialization and Tracking::CreateNewKeyFrame, after `keyframe` was made from
/// `frame`: remembers which of its keypoints the filters refused (read by keyframe_refuses from
/// the local mapping thread).
void remember_keyframe(const ORB_SLAM2::Frame& frame, const ORB_SLAM2::KeyFrame* keyframe);

/// LocalMapping::CreateNewMapPoints and ORBmatcher::Fuse, before a keyframe's keypoint creates or
/// joins a map point: true when the filters refused keypoint `index` of `keyframe`.
bool keyframe_refuses(const ORB_SLAM2::KeyFrame* keyframe, int index);

}  // namespace mlpslam_orbslam2
