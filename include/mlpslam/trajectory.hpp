#pragma once
/// @file trajectory.hpp
/// Trajectory files and trajectory accuracy: KITTI and TUM pose files, Umeyama alignment (SE(3)
/// and Sim(3)), absolute trajectory error, relative pose error, and the KITTI odometry
/// benchmark's t_err / r_err. Poses are camera-to-world, T_{world<-camera}.

#include <mlpslam/atomic_file.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/text_reader.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <istream>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam {

/// A pose with its timestamp (TUM files).
struct TimedPose {
    double timestamp_s = 0.0;
    RigidMotion pose;  ///< T_{world<-camera}
};

namespace detail {

/// The numbers of a pose line (blanks or commas between them) into `out`.
/// @throws DataError naming `name`, the line and the token's column for a token that is not a
/// finite number.
inline void pose_line_numbers(std::string_view line, const std::string& name, std::size_t line_no,
                              std::vector<std::string_view>& tokens, std::vector<double>& out) {
    split_fields(line, ",", true, tokens);
    out.resize(tokens.size());
    for (std::size_t i = 0; i < tokens.size(); ++i)
        if (!parse_finite(tokens[i], out[i]))
            throw DataError(name, line_no, i + 1,
                            "pose line: value " + std::to_string(i + 1) + " is not a finite number: '" +
                                std::string(tokens[i].substr(0, 40)) + "'");
}

/// Throws unless the position is within limits::kMaxCoordinateM and the file within limits::kMaxFrames.
inline void check_pose_line(const Eigen::Vector3d& t, std::size_t poses_so_far, const std::string& name,
                            std::size_t line_no) {
    if (!(t.cwiseAbs().maxCoeff() <= limits::kMaxCoordinateM))
        throw DataError(name, line_no, "position (" + number_text(t.x()) + ", " + number_text(t.y()) + ", " +
                                           number_text(t.z()) + ") m is beyond limits::kMaxCoordinateM = " +
                                           number_text(limits::kMaxCoordinateM) + " m");
    if (poses_so_far >= limits::kMaxFrames)
        throw DataError(name, line_no, "more than " + std::to_string(limits::kMaxFrames) + " poses (limits::kMaxFrames)");
}

/// True for a line with nothing but blanks, or a '#' comment.
[[nodiscard]] inline bool is_blank_or_comment(std::string_view line) noexcept {
    for (char c : line) {
        if (c == '#') return true;
        if (c != ' ' && c != '\t' && c != '\r') return false;
    }
    return true;
}

/// Rotation angle of a rotation matrix in radians, clamped like the KITTI devkit (robust to
/// slightly non-orthonormal matrices read from files).
[[nodiscard]] inline double rotation_angle_rad(const Eigen::Matrix3d& r) noexcept {
    const double d = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
    return std::acos(d);
}

}  // namespace detail

/// Parses KITTI poses: one pose per non-blank line, 12 numbers, the 3x4 matrix [R | t] row-major.
/// `name` is used in messages. Lines come from LineReader (any line end, capped length).
/// @throws DataError naming `name` and the line for a line without exactly 12 finite numbers, a
/// rotation that is not one, a position beyond limits::kMaxCoordinateM, or more than
/// limits::kMaxFrames poses.
[[nodiscard]] inline std::vector<RigidMotion> parse_kitti_poses(std::istream& in, const std::string& name) {
    std::vector<RigidMotion> poses;
    LineReader reader(in, name);
    std::string_view line;
    std::vector<std::string_view> tokens;
    std::vector<double> v;
    while (reader.next(line)) {
        const std::size_t line_no = reader.line_number();
        if (detail::is_blank_or_comment(line)) continue;
        detail::pose_line_numbers(line, name, line_no, tokens, v);
        if (v.size() != 12)
            throw DataError(name, line_no,
                            "KITTI pose line has " + std::to_string(v.size()) + " numbers, expected 12 (3x4 row-major)");
        Eigen::Matrix<double, 3, 4> m;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(r * 4 + c)];
        const RigidMotion pose = RigidMotion::from_matrix3x4(m);
        if (!pose.is_valid(1e-4))
            throw DataError(name, line_no, "KITTI pose's rotation is not orthonormal with determinant +1");
        detail::check_pose_line(pose.translation, poses.size(), name, line_no);
        poses.push_back(pose);
    }
    return poses;
}

/// Reads a KITTI pose file (see parse_kitti_poses).
/// @throws DataError naming the file when it cannot be opened or is malformed.
[[nodiscard]] inline std::vector<RigidMotion> read_kitti_poses(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "KITTI pose file");
    return parse_kitti_poses(in, path.string());
}

/// Writes poses in KITTI's format (12 numbers per line, 9 significant digits) atomically.
inline void write_kitti_poses(const std::filesystem::path& path, std::span<const RigidMotion> poses) {
    write_file_atomically(path, [&](std::ostream& out) {
        out << std::setprecision(9);
        for (const auto& p : poses) {
            const Eigen::Matrix<double, 3, 4> m = p.matrix3x4();
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 4; ++c) out << m(r, c) << (r == 2 && c == 3 ? '\n' : ' ');
        }
    });
}

/// Parses a TUM trajectory: "timestamp tx ty tz qx qy qz qw" per line, '#' comments allowed. The
/// quaternion is normalised.
/// @throws DataError naming `name` and the line for a line without exactly 8 finite numbers, a
/// zero quaternion, a timestamp that does not increase, a position beyond
/// limits::kMaxCoordinateM, or more than limits::kMaxFrames poses.
[[nodiscard]] inline std::vector<TimedPose> parse_tum_trajectory(std::istream& in, const std::string& name) {
    std::vector<TimedPose> poses;
    LineReader reader(in, name);
    std::string_view line;
    std::vector<std::string_view> tokens;
    std::vector<double> v;
    while (reader.next(line)) {
        const std::size_t line_no = reader.line_number();
        if (detail::is_blank_or_comment(line)) continue;
        detail::pose_line_numbers(line, name, line_no, tokens, v);
        if (v.size() != 8)
            throw DataError(name, line_no,
                            "TUM pose line has " + std::to_string(v.size()) + " numbers, expected 8 (t tx ty tz qx qy qz qw)");
        Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
        if (!(q.norm() > 1e-12) || !std::isfinite(q.norm()))
            throw DataError(name, line_no, "TUM pose line has a zero quaternion (or one too large to normalise)");
        q.normalize();
        if (!poses.empty() && !(v[0] > poses.back().timestamp_s))
            throw DataError(name, line_no, "TUM timestamps must increase line by line (" + detail::number_text(v[0]) +
                                               " follows " + detail::number_text(poses.back().timestamp_s) + ")");
        TimedPose p;
        p.timestamp_s = v[0];
        p.pose.rotation = q.toRotationMatrix();
        p.pose.translation = {v[1], v[2], v[3]};
        detail::check_pose_line(p.pose.translation, poses.size(), name, line_no);
        poses.push_back(p);
    }
    return poses;
}

/// Reads a TUM trajectory file (see parse_tum_trajectory).
[[nodiscard]] inline std::vector<TimedPose> read_tum_trajectory(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "TUM trajectory file");
    return parse_tum_trajectory(in, path.string());
}

/// Writes a TUM trajectory atomically (timestamps with 6 decimals, the rest 9 significant digits).
inline void write_tum_trajectory(const std::filesystem::path& path, std::span<const TimedPose> poses) {
    write_file_atomically(path, [&](std::ostream& out) {
        for (const auto& p : poses) {
            const Eigen::Quaterniond q(p.pose.rotation);
            out << std::fixed << std::setprecision(6) << p.timestamp_s << std::defaultfloat << std::setprecision(9) << ' '
                << p.pose.translation.x() << ' ' << p.pose.translation.y() << ' ' << p.pose.translation.z() << ' '
                << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
        }
    });
}

/// Pairs of indices (ground truth, estimate) whose timestamps are nearest to each other and at most
/// `max_difference_s` apart, each pose used once, in time order (TUM's associate.py behaviour).
[[nodiscard]] inline std::vector<std::pair<std::size_t, std::size_t>> associate_by_timestamp(
    std::span<const TimedPose> ground_truth, std::span<const TimedPose> estimate, double max_difference_s = 0.02) {
    std::vector<std::array<double, 3>> candidates;  // (|dt|, gt, est)
    for (std::size_t e = 0; e < estimate.size(); ++e) {
        const double t = estimate[e].timestamp_s;
        auto it = std::lower_bound(ground_truth.begin(), ground_truth.end(), t,
                                   [](const TimedPose& p, double x) { return p.timestamp_s < x; });
        for (auto jt : {it, it == ground_truth.begin() ? it : it - 1}) {
            if (jt == ground_truth.end()) continue;
            const double dt = std::abs(jt->timestamp_s - t);
            if (dt <= max_difference_s)
                candidates.push_back({dt, static_cast<double>(jt - ground_truth.begin()), static_cast<double>(e)});
        }
    }
    std::sort(candidates.begin(), candidates.end());
    std::vector<bool> used_gt(ground_truth.size()), used_est(estimate.size());
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (const auto& c : candidates) {
        const auto g = static_cast<std::size_t>(c[1]), e = static_cast<std::size_t>(c[2]);
        if (used_gt[g] || used_est[e]) continue;
        used_gt[g] = used_est[e] = true;
        pairs.emplace_back(g, e);
    }
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

/// A similarity transform x' = scale * rotation * x + translation (scale 1: rigid).
struct Similarity {
    RigidMotion motion;  ///< rotation and translation
    double scale = 1.0;

    /// Applies the transform to a point.
    [[nodiscard]] Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
        return scale * (motion.rotation * x) + motion.translation;
    }
    /// Applies the transform to a camera-to-world pose: position transformed, orientation rotated.
    [[nodiscard]] RigidMotion apply(const RigidMotion& pose) const {
        return {motion.rotation * pose.rotation, (*this) * pose.translation};
    }
};

/// Least-squares alignment of `source` onto `target` (Umeyama 1991): the SE(3) (or, with
/// `with_scale`, Sim(3)) transform minimising sum ||target_i - (s R source_i + t)||^2.
/// @throws InvalidArgument for different sizes or fewer than 2 points (3 non-collinear for a
/// unique rotation; with collinear points one minimiser is returned).
[[nodiscard]] inline Similarity umeyama_alignment(std::span<const Eigen::Vector3d> source,
                                                  std::span<const Eigen::Vector3d> target, bool with_scale) {
    if (source.size() != target.size())
        throw InvalidArgument("umeyama_alignment: " + std::to_string(source.size()) + " source and " +
                              std::to_string(target.size()) + " target points");
    if (source.size() < 2) throw InvalidArgument("umeyama_alignment: needs at least 2 points");
    const double n = static_cast<double>(source.size());
    Eigen::Vector3d mu_s = Eigen::Vector3d::Zero(), mu_t = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < source.size(); ++i) {
        mu_s += source[i];
        mu_t += target[i];
    }
    mu_s /= n;
    mu_t /= n;
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
    double var_s = 0.0;
    for (std::size_t i = 0; i < source.size(); ++i) {
        const Eigen::Vector3d ds = source[i] - mu_s;
        sigma += (target[i] - mu_t) * ds.transpose();
        var_s += ds.squaredNorm();
    }
    sigma /= n;
    var_s /= n;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;
    Similarity out;
    out.motion.rotation = svd.matrixU() * s * svd.matrixV().transpose();
    out.scale = with_scale && var_s > 0.0 ? (svd.singularValues().asDiagonal() * s).trace() / var_s : 1.0;
    out.motion.translation = mu_t - out.scale * out.motion.rotation * mu_s;
    return out;
}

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
