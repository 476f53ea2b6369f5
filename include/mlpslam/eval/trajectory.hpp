#pragma once
/// @file eval/trajectory.hpp
/// Trajectory accuracy: absolute trajectory error after Umeyama alignment (SE(3) or Sim(3)),
/// relative pose error, and the KITTI odometry benchmark's t_err / r_err. Poses are
/// camera-to-world, T_{world<-camera}.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/umeyama.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

namespace mlpslam {

namespace detail {

/// Rotation angle of a rotation matrix in radians, clamped like the KITTI devkit (robust to
/// slightly non-orthonormal matrices read from files).
[[nodiscard]] inline double rotation_angle_rad(const Eigen::Matrix3d& r) noexcept {
    const double d = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
    return std::acos(d);
}

}  // namespace detail

/// How the estimate is aligned to the ground truth before the errors are computed.
enum class TrajectoryAlignment {
    None,  ///< compare as given (both in the same world frame)
    SE3,   ///< rigid Umeyama alignment of the positions (no scale): stereo and RGB-D
    Sim3,  ///< Umeyama with scale: monocular
};

/// Options of evaluate_trajectory.
struct TrajectoryEvaluationOptions {
    TrajectoryAlignment alignment = TrajectoryAlignment::SE3;
    std::size_t rpe_step = 1;  ///< frame step of the relative pose error
};

/// Relative pose error over a frame step.
struct RelativePoseError {
    double translation_rmse_m = 0.0;  ///< RMSE of || trans(E_i) ||
    double rotation_rmse_deg = 0.0;   ///< RMSE of angle(E_i)
    std::size_t pairs = 0;            ///< number of (i, i + step) pairs
};

/// KITTI odometry benchmark errors.
struct KittiOdometryError {
    double translation_pct = 0.0;          ///< t_err: mean translation error per length, percent
    double rotation_deg_per_100m = 0.0;    ///< r_err: mean rotation error per length, degrees per 100 m
    std::size_t segments = 0;              ///< number of (first frame, length) segments averaged
};

/// Everything `mlpslam eval` reports.
struct TrajectoryEvaluation {
    double ate_rmse_m = 0.0;          ///< RMSE of the position differences after alignment
    RelativePoseError rpe;            ///< after alignment (only the Sim(3) scale changes it)
    std::optional<KittiOdometryError> kitti;  ///< nullopt when the path is shorter than 100 m
    Similarity alignment;             ///< estimate -> ground truth (identity for None)
    std::size_t frames = 0;
};

/// Absolute trajectory error: RMSE of || p_gt,i - p_est,i || (positions as given).
/// @throws InvalidArgument for different lengths or empty trajectories.
[[nodiscard]] inline double absolute_trajectory_rmse_m(std::span<const RigidMotion> ground_truth,
                                                       std::span<const RigidMotion> estimate) {
    if (ground_truth.size() != estimate.size())
        throw InvalidArgument("trajectories differ in length: " + std::to_string(ground_truth.size()) +
                              " ground-truth poses and " + std::to_string(estimate.size()) + " estimated poses");
    if (ground_truth.empty()) throw InvalidArgument("absolute_trajectory_rmse_m: empty trajectories");
    double sum = 0.0;
    for (std::size_t i = 0; i < ground_truth.size(); ++i)
        sum += (ground_truth[i].translation - estimate[i].translation).squaredNorm();
    return std::sqrt(sum / static_cast<double>(ground_truth.size()));
}

/// Relative pose error E_i = (G_i^-1 G_{i+step})^-1 (P_i^-1 P_{i+step}) over all i (TUM's RPE on
/// frame pairs).
/// @throws InvalidArgument for different lengths or step 0.
[[nodiscard]] inline RelativePoseError relative_pose_error(std::span<const RigidMotion> ground_truth,
                                                           std::span<const RigidMotion> estimate, std::size_t step) {
    if (ground_truth.size() != estimate.size())
        throw InvalidArgument("trajectories differ in length: " + std::to_string(ground_truth.size()) +
                              " ground-truth poses and " + std::to_string(estimate.size()) + " estimated poses");
    if (step == 0) throw InvalidArgument("relative_pose_error: the frame step must be at least 1");
    RelativePoseError out;
    double st = 0.0, sr = 0.0;
    for (std::size_t i = 0; i + step < ground_truth.size(); ++i) {
        const RigidMotion dg = ground_truth[i].inverse() * ground_truth[i + step];
        const RigidMotion de = estimate[i].inverse() * estimate[i + step];
        const RigidMotion e = dg.inverse() * de;
        st += e.translation.squaredNorm();
        const double deg = detail::rotation_angle_rad(e.rotation) * 180.0 / std::numbers::pi;
        sr += deg * deg;
        ++out.pairs;
    }
    if (out.pairs > 0) {
        out.translation_rmse_m = std::sqrt(st / static_cast<double>(out.pairs));
        out.rotation_rmse_deg = std::sqrt(sr / static_cast<double>(out.pairs));
    }
    return out;
}

/// KITTI odometry errors as the devkit's evaluate_odometry computes them: for every first frame
/// in steps of 10 and every length L in 100, 200, ..., 800 m, the last frame is the first one
/// whose ground-truth path distance from the first exceeds L; the error pose is
/// (P_first^-1 P_last)^-1 (G_first^-1 G_last), contributing ||t|| / L and angle(R) / L. t_err is the
/// mean over all segments in percent, r_err the mean in degrees per 100 m (the devkit prints
/// deg/m; the benchmark table shows deg/100 m). nullopt when no segment fits (path < 100 m).
/// @throws InvalidArgument for different lengths.
[[nodiscard]] inline std::optional<KittiOdometryError> kitti_odometry_error(std::span<const RigidMotion> ground_truth,
                                                                            std::span<const RigidMotion> estimate) {
    if (ground_truth.size() != estimate.size())
        throw InvalidArgument("trajectories differ in length: " + std::to_string(ground_truth.size()) +
                              " ground-truth poses and " + std::to_string(estimate.size()) + " estimated poses");
    constexpr std::array<double, 8> kLengths{100, 200, 300, 400, 500, 600, 700, 800};
    constexpr std::size_t kStep = 10;
    const std::size_t n = ground_truth.size();
    std::vector<double> dist(n, 0.0);
    for (std::size_t i = 1; i < n; ++i)
        dist[i] = dist[i - 1] + (ground_truth[i].translation - ground_truth[i - 1].translation).norm();
    double t_sum = 0.0, r_sum = 0.0;
    std::size_t segments = 0;
    for (std::size_t first = 0; first < n; first += kStep) {
        for (double len : kLengths) {
            std::size_t last = first;
            while (last < n && !(dist[last] > dist[first] + len)) ++last;
            if (last >= n) continue;
            const RigidMotion dg = ground_truth[first].inverse() * ground_truth[last];
            const RigidMotion de = estimate[first].inverse() * estimate[last];
            const RigidMotion e = de.inverse() * dg;
            t_sum += e.translation.norm() / len;
            r_sum += detail::rotation_angle_rad(e.rotation) / len;
            ++segments;
        }
    }
    if (segments == 0) return std::nullopt;
    KittiOdometryError out;
    out.segments = segments;
    out.translation_pct = 100.0 * t_sum / static_cast<double>(segments);
    out.rotation_deg_per_100m = 100.0 * (180.0 / std::numbers::pi) * r_sum / static_cast<double>(segments);
    return out;
}

/// Aligns `estimate` to `ground_truth` (pose i with pose i) and computes ATE, RPE and the KITTI
/// errors. The alignment is fitted on the positions and applied to the whole estimate, so the
/// Sim(3) scale also scales the relative errors; SE(3) leaves them unchanged.
/// @throws InvalidArgument for different lengths, fewer than 2 poses, or an rpe_step of 0 or one
/// that leaves no pair of poses (rpe_step >= the number of poses).
[[nodiscard]] inline TrajectoryEvaluation evaluate_trajectory(std::span<const RigidMotion> ground_truth,
                                                              std::span<const RigidMotion> estimate,
                                                              const TrajectoryEvaluationOptions& options = {}) {
    if (ground_truth.size() != estimate.size())
        throw InvalidArgument("trajectories differ in length: " + std::to_string(ground_truth.size()) +
                              " ground-truth poses and " + std::to_string(estimate.size()) + " estimated poses");
    if (ground_truth.size() < 2) throw InvalidArgument("evaluate_trajectory: needs at least 2 poses");
    if (options.rpe_step == 0) throw InvalidArgument("evaluate_trajectory: rpe_step must be at least 1");
    if (options.rpe_step >= ground_truth.size())
        throw InvalidArgument("RPE step " + std::to_string(options.rpe_step) + ": no pair of poses is that many frames apart in a trajectory of " +
                              std::to_string(ground_truth.size()) + " poses");
    TrajectoryEvaluation out;
    out.frames = ground_truth.size();
    if (options.alignment != TrajectoryAlignment::None) {
        std::vector<Eigen::Vector3d> src(estimate.size()), dst(ground_truth.size());
        for (std::size_t i = 0; i < estimate.size(); ++i) {
            src[i] = estimate[i].translation;
            dst[i] = ground_truth[i].translation;
        }
        out.alignment = umeyama_alignment(src, dst, options.alignment == TrajectoryAlignment::Sim3);
    }
    std::vector<RigidMotion> aligned(estimate.size());
    for (std::size_t i = 0; i < estimate.size(); ++i) aligned[i] = out.alignment.apply(estimate[i]);
    out.ate_rmse_m = absolute_trajectory_rmse_m(ground_truth, aligned);
    out.rpe = relative_pose_error(ground_truth, aligned, options.rpe_step);
    out.kitti = kitti_odometry_error(ground_truth, aligned);
    return out;
}

}  // namespace mlpslam
