#pragma once
/// @file io/trajectory_files.hpp
/// Trajectory files: KITTI and TUM pose files (read with line and column in every error, written
/// atomically) and TUM's timestamp association. Poses are camera-to-world, T_{world<-camera}.
/// The errors computed on trajectories are in eval/trajectory.hpp, the alignment in pose/umeyama.hpp.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/limits.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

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

}  // namespace mlpslam
