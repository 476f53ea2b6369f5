#pragma once
/// @file ceres/bundle_check.hpp
/// Input checks of a BundleProblem that every adjuster needs (indices, finiteness, rotations,
/// octaves), with messages naming the bad keyframe, point or observation. Eigen only; it lives
/// beside the Ceres adjuster that uses it.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/map/bundle.hpp>
#include <mlpslam/pose/point_model.hpp>

#include <cmath>
#include <cstddef>
#include <string>

namespace mlpslam {

/// Throws InvalidArgument naming the first bad entry: keyframe_fixed not one per keyframe, a
/// non-finite or invalid camera or scale factor, a pose with a non-finite entry or a rotation that
/// is not orthonormal within `rotation_tolerance`, a non-finite point, an observation whose
/// keyframe or point index is out of range, whose u or v is not finite, whose right_u is infinite
/// (NaN is a mono observation) or whose octave lies outside [0, kMaxPoseOctave].
inline void check_bundle_problem(const BundleProblem& problem, double rotation_tolerance = 1e-5) {
    using detail::number_text;
    const std::size_t keyframes = problem.keyframe_poses.size();
    const std::size_t points = problem.points_world.size();
    if (problem.keyframe_fixed.size() != keyframes)
        throw InvalidArgument("bundle problem: keyframe_fixed has " + std::to_string(problem.keyframe_fixed.size()) +
                              " entries for " + std::to_string(keyframes) + " keyframes");
    if (!problem.camera.is_valid() || !std::isfinite(problem.camera.cx) || !std::isfinite(problem.camera.cy))
        throw InvalidArgument("bundle problem: the camera is not valid (fx=" + number_text(problem.camera.fx) +
                              " fy=" + number_text(problem.camera.fy) + " cx=" + number_text(problem.camera.cx) +
                              " cy=" + number_text(problem.camera.cy) +
                              " baseline=" + number_text(problem.camera.baseline_m) + " m)");
    if (!(problem.scale_factor >= 1.0) || !std::isfinite(problem.scale_factor))
        throw InvalidArgument("bundle problem: scale_factor must be finite and >= 1, got " +
                              number_text(problem.scale_factor));
    for (std::size_t k = 0; k < keyframes; ++k) {
        const RigidMotion& pose = problem.keyframe_poses[k];
        if (!pose.rotation.allFinite() || !pose.translation.allFinite())
            throw InvalidArgument("bundle problem: keyframe " + std::to_string(k) + " has a non-finite pose");
        if (!pose.is_valid(rotation_tolerance))
            throw InvalidArgument("bundle problem: keyframe " + std::to_string(k) +
                                  " has a rotation that is not orthonormal with det +1");
    }
    for (std::size_t p = 0; p < points; ++p)
        if (!problem.points_world[p].allFinite())
            throw InvalidArgument("bundle problem: point " + std::to_string(p) + " is not finite");
    for (std::size_t i = 0; i < problem.observations.size(); ++i) {
        const BundleObservation& o = problem.observations[i];
        const std::string which = "bundle problem: observation " + std::to_string(i);
        if (o.keyframe >= keyframes)
            throw InvalidArgument(which + " names keyframe " + std::to_string(o.keyframe) + " of " +
                                  std::to_string(keyframes));
        if (o.point >= points)
            throw InvalidArgument(which + " names point " + std::to_string(o.point) + " of " + std::to_string(points));
        if (!std::isfinite(o.u) || !std::isfinite(o.v))
            throw InvalidArgument(which + " has a non-finite pixel (" + number_text(o.u) + ", " + number_text(o.v) +
                                  ")");
        if (std::isinf(o.right_u)) throw InvalidArgument(which + " has an infinite right_u (NaN means mono)");
        if (o.octave < 0 || o.octave > kMaxPoseOctave)
            throw InvalidArgument(which + " has octave " + std::to_string(o.octave) + " outside [0, " +
                                  std::to_string(kMaxPoseOctave) + "]");
    }
}

}  // namespace mlpslam
