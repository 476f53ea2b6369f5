#pragma once
/// @file kitti/tracking_labels.hpp
/// Per-frame object boxes in the KITTI tracking label format, one file per sequence, one object
/// per line, blank-separated:
///
///   frame track_id type truncated occluded alpha x1 y1 x2 y2 h w l x y z rotation_y moving [rotation_x rotation_z]
///
/// The first 17 columns are KITTI's: frame index, track id, class ("Car", "Pedestrian", ...),
/// truncation (0..1, fraction of the box outside the image), occlusion (0 visible, 1 partly,
/// 2 largely, 3 unknown), observation angle alpha = rotation_y - atan2(x, z) (rad), the 2-D box
/// in the left image (pixels), the 3-D size (m), the bottom-face centre in the left camera (m)
/// and the yaw about the camera's y axis (rad). mlpslam adds `moving` (1 when the object moves
/// in the world at that frame) and, optionally, `rotation_x rotation_z`, so that a box seen from
/// a pitching and rolling camera is exact: the object's rotation in the camera is
/// Ry(rotation_y) Rx(rotation_x) Rz(rotation_z) in KITTI's object axes (x length, y down, z width).
/// Needs no OpenCV.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <istream>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace mlpslam::kitti {

/// One line of a tracking label file.
struct TrackingLabel {
    int frame = 0;
    int track_id = 0;
    ObjectClass object_class = ObjectClass::Car;
    double truncated = 0;
    int occluded = 0;
    double alpha_rad = 0;
    BoundingBox box;
    double height_m = 0, width_m = 0, length_m = 0;
    Eigen::Vector3d location_m = Eigen::Vector3d::Zero();  ///< bottom-face centre, left camera
    double rotation_y_rad = 0, rotation_x_rad = 0, rotation_z_rad = 0;
    bool moving = false;

    /// T_{camera<-object} in label::FrameObject's object axes (x length, y width, z up, origin
    /// at the bottom-face centre).
    [[nodiscard]] RigidMotion camera_from_object() const {
        const Eigen::Matrix3d r = (Eigen::AngleAxisd(rotation_y_rad, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(rotation_x_rad, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(rotation_z_rad, Eigen::Vector3d::UnitZ()))
                                      .toRotationMatrix();
        return {r * kitti_from_object_axes(), location_m};
    }
    /// Sets the pose columns (location, rotation_y/x/z, alpha) from T_{camera<-object} in
    /// FrameObject axes.
    void set_pose(const RigidMotion& camera_from_object) {
        const Eigen::Matrix3d r = camera_from_object.rotation * kitti_from_object_axes().transpose();
        rotation_x_rad = std::asin(std::clamp(-r(1, 2), -1.0, 1.0));
        rotation_y_rad = std::atan2(r(0, 2), r(2, 2));
        rotation_z_rad = std::atan2(r(1, 0), r(1, 1));
        location_m = camera_from_object.translation;
        alpha_rad = std::remainder(rotation_y_rad - std::atan2(location_m.x(), location_m.z()), 2.0 * std::numbers::pi);
    }
    /// The detection this label stands for (score 1).
    [[nodiscard]] ObjectBox object_box() const noexcept { return {object_class, track_id, 1.0f, box}; }

    /// FrameObject axes -> KITTI object axes: x -> x, y (width) -> z, z (up) -> -y.
    [[nodiscard]] static Eigen::Matrix3d kitti_from_object_axes() {
        Eigen::Matrix3d m;
        m << 1, 0, 0, 0, 0, -1, 0, 1, 0;
        return m;
    }
};

/// One line of the file for `label` (20 columns, 6 decimals; no newline).
[[nodiscard]] inline std::string format_tracking_label(const TrackingLabel& l) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%d %d %s %.6f %d %.6f %.4f %.4f %.4f %.4f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %d %.6f %.6f", l.frame,
                  l.track_id, std::string(to_string(l.object_class)).c_str(), l.truncated, l.occluded, l.alpha_rad,
                  l.box.x_min, l.box.y_min, l.box.x_max, l.box.y_max, l.height_m, l.width_m, l.length_m, l.location_m.x(),
                  l.location_m.y(), l.location_m.z(), l.rotation_y_rad, l.moving ? 1 : 0, l.rotation_x_rad, l.rotation_z_rad);
    return buf;
}

/// The labels of a sequence, in file order (frames non-decreasing).
struct TrackingLabels {
    std::string path;
    std::vector<TrackingLabel> labels;

    /// The labels of `frame` (a contiguous range, found by binary search).
    [[nodiscard]] std::span<const TrackingLabel> of_frame(int frame) const noexcept {
        const auto lo = std::lower_bound(labels.begin(), labels.end(), frame,
                                         [](const TrackingLabel& l, int f) { return l.frame < f; });
        auto hi = lo;
        while (hi != labels.end() && hi->frame == frame) ++hi;
        return {lo, hi};
    }
    /// The boxes of `frame` as detections for the pipeline.
    [[nodiscard]] std::vector<ObjectBox> boxes_of_frame(int frame) const {
        std::vector<ObjectBox> out;
        for (const auto& l : of_frame(frame)) out.push_back(l.object_box());
        return out;
    }
};

/// Parses a tracking label file's text (18 or 20 columns per line; empty lines skipped); `name`
/// is used in messages and kept as TrackingLabels::path.
/// @throws DataError naming `name` and the line for a wrong column count, a non-number, an
/// unknown class, a non-positive size, an invalid box, pixel coordinates beyond
/// +-limits::kMaxImageSidePx x 4, sizes or positions beyond limits::kMaxCoordinateM, or frames
/// out of order.
[[nodiscard]] inline TrackingLabels parse_tracking_labels(std::istream& in, const std::string& name) {
    TrackingLabels out;
    out.path = name;
    LineReader reader(in, out.path);
    std::string_view line;
    std::vector<std::string_view> tok;
    while (reader.next(line)) {
        const std::size_t line_no = reader.line_number();
        split_fields(line, "", true, tok);
        if (tok.empty()) continue;
        if (tok.size() != 18 && tok.size() != 20)
            throw DataError(out.path, line_no, "expected 18 or 20 columns (frame track_id type truncated occluded alpha "
                                               "x1 y1 x2 y2 h w l x y z rotation_y moving [rotation_x rotation_z]), got " +
                                                   std::to_string(tok.size()));
        double v[20] = {};
        for (std::size_t i = 0; i < tok.size(); ++i) {
            if (i == 2) continue;
            if (!parse_finite(tok[i], v[i]))
                throw DataError(out.path, line_no, "column " + std::to_string(i + 1) + " is not a finite number: '" +
                                                       std::string(tok[i]) + "'");
        }
        auto integer = [&](std::size_t i, double lo, double hi) {
            if (v[i] != std::floor(v[i]) || v[i] < lo || v[i] > hi)
                throw DataError(out.path, line_no, "column " + std::to_string(i + 1) + " must be an integer in [" +
                                                       std::to_string(static_cast<long long>(lo)) + ", " +
                                                       std::to_string(static_cast<long long>(hi)) + "]");
            return static_cast<int>(v[i]);
        };
        TrackingLabel l;
        l.frame = integer(0, 0, static_cast<double>(limits::kMaxFrames));
        l.track_id = integer(1, 0, 1e9);
        const auto cls = parse_object_class(tok[2]);
        if (!cls) throw DataError(out.path, line_no, "unknown object type '" + std::string(tok[2]) + "'");
        l.object_class = *cls;
        l.truncated = v[3];
        l.occluded = integer(4, 0, 3);
        l.alpha_rad = v[5];
        constexpr double max_px = 4.0 * limits::kMaxImageSidePx;
        for (std::size_t i = 6; i <= 9; ++i)
            if (std::abs(v[i]) > max_px)
                throw DataError(out.path, line_no, "column " + std::to_string(i + 1) + " (a box corner, px) is beyond +-" +
                                                       std::to_string(static_cast<long long>(max_px)));
        for (std::size_t i = 10; i <= 15; ++i)
            if (std::abs(v[i]) > limits::kMaxCoordinateM)
                throw DataError(out.path, line_no, "column " + std::to_string(i + 1) + " (a size or position, m) is beyond +-" +
                                                       std::to_string(limits::kMaxCoordinateM));
        l.box = {static_cast<float>(v[6]), static_cast<float>(v[7]), static_cast<float>(v[8]), static_cast<float>(v[9])};
        if (!l.box.is_valid()) throw DataError(out.path, line_no, "2-D box needs x1 < x2 and y1 < y2");
        l.height_m = v[10], l.width_m = v[11], l.length_m = v[12];
        if (!(l.height_m > 0 && l.width_m > 0 && l.length_m > 0))
            throw DataError(out.path, line_no, "3-D size h, w, l must be positive");
        l.location_m = {v[13], v[14], v[15]};
        l.rotation_y_rad = v[16];
        l.moving = integer(17, 0, 1) == 1;
        if (tok.size() == 20) l.rotation_x_rad = v[18], l.rotation_z_rad = v[19];
        if (!out.labels.empty() && l.frame < out.labels.back().frame)
            throw DataError(out.path, line_no, "frame " + std::to_string(l.frame) + " after frame " +
                                                   std::to_string(out.labels.back().frame) + ": frames must not decrease");
        out.labels.push_back(l);
    }
    return out;
}

/// Reads a tracking label file (see parse_tracking_labels).
/// @throws DataError naming the file for a missing file, and as parse_tracking_labels.
[[nodiscard]] inline TrackingLabels read_tracking_labels(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "tracking label file");
    return parse_tracking_labels(in, path.string());
}

}  // namespace mlpslam::kitti
