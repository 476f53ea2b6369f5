#pragma once
/// @file pose/interpolation.hpp
/// Poses between samples: a rigid motion a fraction of the way from one pose to the next
/// (translation linearly, rotation along the geodesic), and a trajectory resampled at other
/// times. KITTI raw ground truth is sampled at the OXTS packets' times, which differ from the
/// camera's by up to 5 ms (6 cm at 12 m/s); resampling it at the image times removes that error
/// from the evaluation. Eigen only.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/se3.hpp>

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// The pose `fraction` of the way from `a` (0) to `b` (1): translation a.t + f (b.t - a.t),
/// rotation a.R exp(f log(a.R^T b.R)). Fractions outside [0, 1] extrapolate along the same path.
[[nodiscard]] inline RigidMotion interpolate_pose(const RigidMotion& a, const RigidMotion& b, double fraction) {
    RigidMotion out;
    out.translation = a.translation + fraction * (b.translation - a.translation);
    out.rotation = a.rotation * so3_exp(fraction * so3_log(a.rotation.transpose() * b.rotation));
    return out;
}

/// `poses` sampled at `times_s` (strictly increasing), resampled at `query_s`: each query between
/// two samples is interpolated between them (interpolate_pose); a query before the first or after
/// the last sample is extrapolated from the first or last pair, by at most `max_extrapolation_s`.
/// @throws InvalidArgument for sizes that differ, fewer than 2 samples, times that are not finite
/// and strictly increasing, or a query farther than max_extrapolation_s outside the samples.
[[nodiscard]] inline std::vector<RigidMotion> resample_poses(std::span<const double> times_s,
                                                            std::span<const RigidMotion> poses,
                                                            std::span<const double> query_s,
                                                            double max_extrapolation_s = 0.05) {
    if (times_s.size() != poses.size())
        throw InvalidArgument("resample_poses: " + std::to_string(times_s.size()) + " times for " +
                              std::to_string(poses.size()) + " poses");
    if (poses.size() < 2) throw InvalidArgument("resample_poses: needs at least 2 poses");
    for (std::size_t i = 0; i < times_s.size(); ++i)
        if (!std::isfinite(times_s[i]) || (i > 0 && !(times_s[i] > times_s[i - 1])))
            throw InvalidArgument("resample_poses: time " + std::to_string(i) + " (" + std::to_string(times_s[i]) +
                                  " s) is not finite and after the one before");
    std::vector<RigidMotion> out;
    out.reserve(query_s.size());
    std::size_t k = 0;  // segment [k, k + 1]
    for (std::size_t q = 0; q < query_s.size(); ++q) {
        const double t = query_s[q];
        if (!std::isfinite(t) || t < times_s.front() - max_extrapolation_s || t > times_s.back() + max_extrapolation_s)
            throw InvalidArgument("resample_poses: query " + std::to_string(q) + " (" + std::to_string(t) +
                                  " s) is outside the samples' times by more than " +
                                  std::to_string(max_extrapolation_s) + " s");
        while (k + 2 < times_s.size() && t > times_s[k + 1]) ++k;
        while (k > 0 && t < times_s[k]) --k;
        const double fraction = (t - times_s[k]) / (times_s[k + 1] - times_s[k]);
        out.push_back(interpolate_pose(poses[k], poses[k + 1], fraction));
    }
    return out;
}

}  // namespace mlpslam
