#pragma once
/// @file map/bundle.hpp
/// The local bundle-adjustment problem as plain data, and the concept a bundle adjuster meets.
/// The local map (map/) fills a BundleProblem from its covisible keyframes and map points, hands
/// it to any LocalBundleAdjuster (the optional Ceres one in mlpslam/ceres/local_ba.hpp, or the
/// user's own g2o one) and reads back the poses, the points and the outlier observations.
/// Eigen only.
/// @note ORB-SLAM2 Optimizer::LocalBundleAdjustment; docs/local_ba.md.

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>

#include <Eigen/Core>

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stop_token>
#include <string>
#include <vector>

namespace mlpslam {

/// One observation of a map point by a keyframe: left-image pixel, right-image column (NaN for a
/// mono observation) and the pyramid level the keypoint was found at (its information is
/// 1 / scale_factor^(2 octave), as in the pose solver).
struct BundleObservation {
    std::uint32_t keyframe = 0;  ///< index into BundleProblem::keyframe_poses
    std::uint32_t point = 0;     ///< index into BundleProblem::points_world
    double u = 0;                ///< left column, pixels
    double v = 0;                ///< left row, pixels
    double right_u = std::numeric_limits<double>::quiet_NaN();  ///< right column; NaN = mono
    int octave = 0;

    [[nodiscard]] bool is_stereo() const noexcept { return right_u == right_u; }
};

/// A windowed bundle-adjustment problem. Poses are T_{camera<-world}. Keyframes with
/// keyframe_fixed[k] != 0 are anchors: their observations constrain the points, their poses do
/// not move. Every point is optimised.
struct BundleProblem {
    StereoCamera camera;
    double scale_factor = 1.2;  ///< sigma^2 = scale_factor^(2 octave), as PoseOptimizerConfig
    std::vector<RigidMotion> keyframe_poses;    ///< T_{camera<-world}, adjusted in place
    std::vector<std::uint8_t> keyframe_fixed;   ///< one per keyframe
    std::vector<Eigen::Vector3d> points_world;  ///< adjusted in place
    std::vector<BundleObservation> observations;

    void clear() {
        keyframe_poses.clear();
        keyframe_fixed.clear();
        points_world.clear();
        observations.clear();
    }
};

/// What an adjuster did.
struct BundleResult {
    bool ok = false;            ///< false: poses and points are left as they were
    std::string failure;        ///< why, when !ok
    std::size_t iterations = 0;
    double initial_cost = 0;    ///< robust cost before, after (the solver's own units)
    double final_cost = 0;
    /// One per observation: 1 inlier, 0 outlier (chi2 above 7.815 stereo / 5.991 mono, or depth
    /// <= 0, at the adjusted estimate). The map drops the outliers' observations.
    std::vector<std::uint8_t> observation_inlier;
    double solve_ms = 0;        ///< wall-clock time of adjust()
    /// A stop was requested while it ran (InterruptibleBundleAdjuster): it ended early with the
    /// estimate it had (still ok when that estimate is usable), as ORB-SLAM2's local BA aborts
    /// when the tracker inserts a new keyframe.
    bool interrupted = false;
};

/// A local bundle adjuster: adjusts `problem` in place.
template <class A>
concept LocalBundleAdjuster = requires(A& adjuster, BundleProblem& problem) {
    { adjuster.adjust(problem) } -> std::same_as<BundleResult>;
};

/// A local bundle adjuster that can be asked to stop early: adjust(problem, stop) ends after the
/// iteration in which `stop` is requested, with the estimate it has (BundleResult::interrupted).
/// A BundleThread asks it to when the tracker needs the map for a new keyframe.
template <class A>
concept InterruptibleBundleAdjuster =
    LocalBundleAdjuster<A> && requires(A& adjuster, BundleProblem& problem, std::stop_token stop) {
        { adjuster.adjust(problem, stop) } -> std::same_as<BundleResult>;
    };

}  // namespace mlpslam
