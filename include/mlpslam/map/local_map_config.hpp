#pragma once
/// @file map/local_map_config.hpp
/// LocalMapConfig: the settings of LocalMap (map/local_map.hpp): the close range, which stereo
/// keypoints become points, far observations, point culling and the release of old keyframes'
/// keypoints. Eigen only.
/// @note ORB-SLAM2's stereo settings (ThDepth, the 100-point rule, MapPointCulling).

#include <mlpslam/error.hpp>
#include <mlpslam/map/point_geometry.hpp>

#include <cstddef>

namespace mlpslam {

/// Settings of LocalMap; the defaults are ORB-SLAM2's stereo settings.
struct LocalMapConfig {
    ScalePyramid pyramid;                    ///< the frontend's pyramid
    /// Close points are nearer than this many baselines (ORB-SLAM2's ThDepth = 35 for KITTI).
    double close_depth_baselines = 35.0;
    /// A new keyframe creates points from its close stereo keypoints, then from farther ones
    /// until it observes this many (ORB-SLAM2's 100-point rule).
    std::size_t min_keyframe_points = 100;
    /// Every admitted stereo keypoint of a keyframe becomes a point, far ones too. ORB-SLAM2
    /// makes far points by triangulating matches between neighbouring keyframes in local
    /// mapping, which this map does not do; its stereo depth stands in, and culling keeps only
    /// the ones a second keyframe sees. false: the close-first, 100-point rule alone.
    bool far_points = true;
    /// A keypoint farther than the close range (close_depth_baselines) is observed as mono by the
    /// pose and by local BA: its right-image column is not a residual. Its stereo depth only
    /// places a new far point, whose position local BA then refines from the keyframes that see
    /// it, as ORB-SLAM2's paper asks of far points (accurate for rotation, weak for scale and
    /// translation, triangulated from several views). On the shared drive, single-pair
    /// disparities beyond 35 baselines read 0.1-0.5 px short of depths triangulated with the true
    /// motion (examples/far_disparity_check.cpp), and as stereo residuals they made the whole
    /// trajectory 0.7 % too long; on the simulator's streets, whose disparities are unbiased,
    /// mono far points cost about 1 cm of ATE (docs/local_map.md). false: every stereo keypoint
    /// is a stereo observation (ORB-SLAM2's code). While it is on, the map's own check of its far
    /// disparities (map/far_stereo_check.hpp, run by the tracker after each local BA) may find them
    /// unbiased in this run and make far keypoints stereo observations again
    /// (LocalMap::set_far_stereo_trusted).
    bool far_observations_mono = true;
    /// Culling: a point found in fewer than this fraction of the frames that saw it is retired.
    double min_found_ratio = 0.25;
    /// Culling: two keyframes after its creation, a point with an observation weight (2 per
    /// stereo, 1 per mono observation) at most this is retired (ORB-SLAM2's cnThObs = 3 for stereo:
    /// one keyframe's stereo observation is not enough).
    int max_culled_observation_weight = 3;
    /// A point stays on the recently created list, open to culling, for this many keyframes.
    std::size_t recent_keyframes = 3;
    /// A keyframe this many keyframes older than the newest keeps only the keypoints that observe
    /// a map point; the others, with their descriptors, are freed (release_unobserved_keypoints).
    /// Nothing reads them by then: points are created at a keyframe's insertion only, and every
    /// later use of a keyframe's keypoint goes through a point's observation. The trajectory is
    /// the same bytes with any value; what it changes is the memory a long drive holds (on the
    /// 5,000-frame simulated street a released keyframe keeps about 370 of its 2,000 keypoints,
    /// docs/local_map.md "A bounded map"). 0: never.
    std::size_t release_keypoints_after_keyframes = 20;

    void validate() const {
        if (!(pyramid.scale_factor > 1.0) || pyramid.levels < 1 || !(close_depth_baselines > 0.0) ||
            !(min_found_ratio >= 0.0 && min_found_ratio <= 1.0) || recent_keyframes < 1)
            throw InvalidArgument("LocalMapConfig: scale_factor > 1, levels >= 1, close_depth_baselines > 0, "
                                  "min_found_ratio in [0, 1], recent_keyframes >= 1");
    }
};

}  // namespace mlpslam
