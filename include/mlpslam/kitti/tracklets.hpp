#pragma once
/// @file kitti/tracklets.hpp
/// KITTI raw tracklet_labels.xml (boost-serialisation XML, read with pugixml) turned into per-frame
/// 3-D boxes in the rectified left camera, 2-D boxes in the left image, and each track's
/// world-frame speed and moving flag. Part of mlpslam::opencv (needs pugixml).

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Geometry>
#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <span>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::kitti {

/// One annotated pose of a tracklet (Velodyne frame).
struct TrackletPose {
    Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  ///< tx ty tz: centre of the box's BOTTOM face
    Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   ///< rx ry rz (KITTI sets only rz, the yaw)
    int state = 0;       ///< 0 unset, 1 interpolated, 2 labelled
    int occlusion = 0;   ///< 0 visible, 1 partly, 2 largely occluded, 3 unknown
    int truncation = 0;  ///< 0 in image, 1 truncated, 2 out of image, 99 ignore
};

/// One object track of tracklet_labels.xml.
struct Tracklet {
    std::string type_name;          ///< objectType as written ("Car", "Tram", ...)
    ObjectClass object_class = ObjectClass::Unknown;
    double height_m = 0, width_m = 0, length_m = 0;
    int first_frame = 0;            ///< frame index of poses[0]
    std::vector<TrackletPose> poses;  ///< one per frame from first_frame on

    /// Last frame index with a pose.
    [[nodiscard]] int last_frame() const noexcept { return first_frame + static_cast<int>(poses.size()) - 1; }
    /// T_{velo<-object}: object frame origin at the bottom-face centre, x along the length,
    /// y along the width, z up; R = Rz(rz) Ry(ry) Rx(rx).
    [[nodiscard]] RigidMotion velo_from_object(std::size_t pose) const {
        const auto& p = poses.at(pose);
        const Eigen::Matrix3d r = (Eigen::AngleAxisd(p.rotation_rad.z(), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(p.rotation_rad.y(), Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(p.rotation_rad.x(), Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
        return {r, p.translation_m};
    }
};

namespace detail {
inline pugi::xml_node child_of(const pugi::xml_node& node, const char* name, const std::string& file,
                                     const std::string& where) {
    const pugi::xml_node c = node.child(name);
    if (!c) throw DataError(file, 0, where + ": missing <" + name + ">");
    return c;
}
inline double number_of(const pugi::xml_node& node, const char* name, const std::string& file, const std::string& where) {
    const pugi::xml_node c = child_of(node, name, file, where);
    double v = 0;
    const std::string text = c.text().as_string();
    if (!parse_double(text, v)) throw DataError(file, 0, where + ": <" + name + "> is not a finite number: '" + text + "'");
    return v;
}
inline int int_of(const pugi::xml_node& node, const char* name, const std::string& file, const std::string& where) {
    const double v = number_of(node, name, file, where);
    if (v != std::floor(v) || std::abs(v) > 1e9) throw DataError(file, 0, where + ": <" + name + "> is not an integer");
    return static_cast<int>(v);
}
}  // namespace detail

/// Parses the text of tracklet_labels.xml; `file` is used in messages. Positions in messages are
/// tracklet and pose indices (XML has no useful line numbers after pugixml's parse; a parse error
/// gives the byte offset).
/// @throws DataError naming the file for invalid XML, a missing element, a non-number, a box size
/// that is not positive or beyond limits::kMaxCoordinateM, a position beyond it, a first frame or
/// pose count beyond limits::kMaxFrames, an unknown class, or a count that disagrees with the items.
[[nodiscard]] inline std::vector<Tracklet> parse_tracklets(std::string_view xml, const std::string& file) {
    pugi::xml_document doc;
    const pugi::xml_parse_result res = doc.load_buffer(xml.data(), xml.size());
    if (!res)
        throw DataError(file, 0, std::string("invalid XML at byte ") + std::to_string(res.offset) + ": " + res.description());
    const pugi::xml_node tracklets = doc.child("boost_serialization").child("tracklets");
    if (!tracklets) throw DataError(file, 0, "missing <boost_serialization><tracklets>");
    const int count = detail::int_of(tracklets, "count", file, "tracklets");
    std::vector<Tracklet> out;
    for (const pugi::xml_node item : tracklets.children("item")) {
        const std::string where = "tracklet " + std::to_string(out.size());
        Tracklet t;
        t.type_name = detail::child_of(item, "objectType", file, where).text().as_string();
        const auto cls = parse_object_class(t.type_name);
        if (!cls) throw DataError(file, 0, where + ": unknown objectType '" + t.type_name + "'");
        t.object_class = *cls;
        t.height_m = detail::number_of(item, "h", file, where);
        t.width_m = detail::number_of(item, "w", file, where);
        t.length_m = detail::number_of(item, "l", file, where);
        if (!(t.height_m > 0 && t.width_m > 0 && t.length_m > 0))
            throw DataError(file, 0, where + ": box size h, w, l must be positive");
        if (!(std::max({t.height_m, t.width_m, t.length_m}) <= limits::kMaxCoordinateM))
            throw DataError(file, 0, where + ": box size beyond limits::kMaxCoordinateM");
        t.first_frame = detail::int_of(item, "first_frame", file, where);
        if (t.first_frame < 0) throw DataError(file, 0, where + ": negative first_frame");
        if (static_cast<std::size_t>(t.first_frame) >= limits::kMaxFrames)
            throw DataError(file, 0, where + ": first_frame beyond limits::kMaxFrames");
        const pugi::xml_node poses = detail::child_of(item, "poses", file, where);
        const int pose_count = detail::int_of(poses, "count", file, where + " poses");
        for (const pugi::xml_node p : poses.children("item")) {
            const std::string pw = where + " pose " + std::to_string(t.poses.size());
            TrackletPose tp;
            if (t.poses.size() + static_cast<std::size_t>(t.first_frame) >= limits::kMaxFrames)
                throw DataError(file, 0, pw + ": the track reaches beyond limits::kMaxFrames frames");
            tp.translation_m = {detail::number_of(p, "tx", file, pw), detail::number_of(p, "ty", file, pw),
                                detail::number_of(p, "tz", file, pw)};
            if (!(tp.translation_m.cwiseAbs().maxCoeff() <= limits::kMaxCoordinateM))
                throw DataError(file, 0, pw + ": position beyond limits::kMaxCoordinateM");
            tp.rotation_rad = {detail::number_of(p, "rx", file, pw), detail::number_of(p, "ry", file, pw),
                               detail::number_of(p, "rz", file, pw)};
            tp.state = detail::int_of(p, "state", file, pw);
            tp.occlusion = detail::int_of(p, "occlusion", file, pw);
            tp.truncation = detail::int_of(p, "truncation", file, pw);
            t.poses.push_back(tp);
        }
        if (static_cast<int>(t.poses.size()) != pose_count)
            throw DataError(file, 0, where + ": <count> says " + std::to_string(pose_count) + " poses, found " +
                                         std::to_string(t.poses.size()));
        out.push_back(std::move(t));
    }
    if (static_cast<int>(out.size()) != count)
        throw DataError(file, 0, "<count> says " + std::to_string(count) + " tracklets, found " + std::to_string(out.size()));
    return out;
}

/// Reads tracklet_labels.xml (see parse_tracklets).
/// @throws DataError naming the file for a missing or unreadable file, and as parse_tracklets.
[[nodiscard]] inline std::vector<Tracklet> read_tracklets(const std::filesystem::path& path) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(file, 0, "missing tracklet file (no such file)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw DataError(file, 0, "cannot open tracklet file for reading");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw DataError(file, 0, "read error");
    return parse_tracklets(text, file);
}

/// One track's box in one frame, in the rectified left camera of that frame.
struct FrameObject {
    int track_id = -1;  ///< index of the tracklet in the file
    ObjectClass object_class = ObjectClass::Unknown;
    double length_m = 0, width_m = 0, height_m = 0;  ///< box size along object x, y, z
    /// T_{camera<-object}: object origin at the bottom-face centre, x length, y width, z up.
    RigidMotion camera_from_object;
    /// The same pose with the annotation jitter smoothed out (see smooth_world_track): what the
    /// object's own motion between two frames is measured with (motion_px). Equal to
    /// camera_from_object for a track of one pose.
    RigidMotion camera_from_object_smoothed;
    BoundingBox box_2d;  ///< the 8 corners (clipped at z = 0.1 m) projected, clipped to the image
    bool in_image = false;  ///< box_2d is valid (some part in front of the camera and inside the image)
    int occlusion = 0;
    int truncation = 0;
    double speed_mps = 0;  ///< world-frame speed of the box centre at this frame (central difference)
    bool moving = false;   ///< the track's moving flag (copied from TrackInfo)

    /// The box's point in object coordinates of its geometric centre.
    [[nodiscard]] Eigen::Vector3d centre_object() const noexcept { return {0.0, 0.0, 0.5 * height_m}; }
    /// The 8 corners in object coordinates (bottom face first, KITTI devkit order).
    [[nodiscard]] std::array<Eigen::Vector3d, 8> corners_object() const noexcept {
        const double l = 0.5 * length_m, w = 0.5 * width_m, h = height_m;
        return {Eigen::Vector3d(l, w, 0), Eigen::Vector3d(l, -w, 0), Eigen::Vector3d(-l, -w, 0), Eigen::Vector3d(-l, w, 0),
                Eigen::Vector3d(l, w, h), Eigen::Vector3d(l, -w, h), Eigen::Vector3d(-l, -w, h), Eigen::Vector3d(-l, w, h)};
    }
};

/// A track's motion summary.
struct TrackInfo {
    int track_id = -1;
    ObjectClass object_class = ObjectClass::Unknown;
    int first_frame = 0, last_frame = 0;
    std::vector<double> speeds_mps;  ///< per frame of the track (central differences; 0 for a single pose)
    double median_speed_mps = 0;
    bool moving = false;  ///< median_speed_mps > the threshold
};

/// Every track's boxes per frame and motion summary for one drive.
struct DriveObjects {
    std::vector<TrackInfo> tracks;                   ///< in file order; tracklets without poses are left out, so look up by TrackInfo::track_id
    std::vector<std::vector<FrameObject>> by_frame;  ///< by frame, the tracks annotated in it
    double moving_speed_mps = 2.0;                   ///< threshold the flags were computed with

    /// The box of `track_id` in `frame`, or nullptr.
    [[nodiscard]] const FrameObject* find(std::size_t frame, int track_id) const noexcept {
        if (frame >= by_frame.size()) return nullptr;
        for (const auto& o : by_frame[frame])
            if (o.track_id == track_id) return &o;
        return nullptr;
    }
};

/// Projects a box's corners into the image: edges crossing the plane z = `near_m` are clipped
/// there, corners behind it dropped; the result is clipped to the image. Invalid (empty) when no
/// part is in front of the camera or inside the image.
[[nodiscard]] inline BoundingBox project_box(const StereoCamera& camera, const RigidMotion& camera_from_object,
                                             const std::array<Eigen::Vector3d, 8>& corners_object, double near_m = 0.1) {
    std::array<Eigen::Vector3d, 8> c;
    for (std::size_t i = 0; i < 8; ++i) c[i] = camera_from_object * corners_object[i];
    static constexpr int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                         {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    bool any = false;
    auto add = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector2d q = camera.project(p);
        x0 = std::min(x0, q.x()), y0 = std::min(y0, q.y()), x1 = std::max(x1, q.x()), y1 = std::max(y1, q.y());
        any = true;
    };
    for (const auto& p : c)
        if (p.z() >= near_m) add(p);
    for (const auto& e : edges) {
        const Eigen::Vector3d& a = c[static_cast<std::size_t>(e[0])];
        const Eigen::Vector3d& b = c[static_cast<std::size_t>(e[1])];
        if ((a.z() < near_m) != (b.z() < near_m)) add(a + (b - a) * ((near_m - a.z()) / (b.z() - a.z())));
    }
    if (!any) return {0, 0, 0, 0};
    const BoundingBox raw{static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(x1), static_cast<float>(y1)};
    if (camera.width_px <= 0 || camera.height_px <= 0) return raw;
    if (raw.x_max < 0 || raw.y_max < 0 || raw.x_min > camera.width_px - 1 || raw.y_min > camera.height_px - 1) return {0, 0, 0, 0};
    return raw.clipped(static_cast<float>(camera.width_px), static_cast<float>(camera.height_px));
}

/// Smooths a track's world poses (one per consecutive frame, times in seconds): at each frame,
/// the position is the value at that time of a straight line fitted by least squares to the
/// positions within +-`half_window` frames, and the rotation the normalised mean of the window's
/// quaternions (sign-aligned to the centre's). Tracklet boxes are hand-placed on Velodyne points
/// and jitter by decimetres and a degree or so from frame to frame; at the tram's 70-86 m that
/// jitter alone moves its points' projections by 1-3 px between consecutive frames, far more than
/// its real motion does (design section 8). motion_px must measure the motion, not the jitter.
[[nodiscard]] inline std::vector<RigidMotion> smooth_world_track(std::span<const RigidMotion> world_from_object,
                                                                 std::span<const double> times_s, int half_window) {
    const std::size_t n = world_from_object.size();
    std::vector<RigidMotion> out(world_from_object.begin(), world_from_object.end());
    if (n < 2 || half_window <= 0) return out;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t a = k >= static_cast<std::size_t>(half_window) ? k - static_cast<std::size_t>(half_window) : 0;
        const std::size_t b = std::min(n - 1, k + static_cast<std::size_t>(half_window));
        // Line fit p(t) = p_k + v (t - t_k): centred sums.
        double st = 0, stt = 0, count = 0;
        Eigen::Vector3d sp = Eigen::Vector3d::Zero(), stp = Eigen::Vector3d::Zero();
        const Eigen::Quaterniond qk(world_from_object[k].rotation);
        Eigen::Vector4d qsum = Eigen::Vector4d::Zero();
        for (std::size_t j = a; j <= b; ++j) {
            const double t = times_s[j] - times_s[k];
            const Eigen::Vector3d& p = world_from_object[j].translation;
            st += t, stt += t * t, count += 1, sp += p, stp += t * p;
            Eigen::Quaterniond q(world_from_object[j].rotation);
            if (q.coeffs().dot(qk.coeffs()) < 0) q.coeffs() *= -1.0;
            qsum += q.coeffs();
        }
        const double det = count * stt - st * st;
        if (det > 1e-12) out[k].translation = (stt * sp - st * stp) / det;  // intercept at t_k
        else out[k].translation = sp / count;
        Eigen::Quaterniond qm;
        qm.coeffs() = qsum.normalized();
        out[k].rotation = qm.toRotationMatrix();
    }
    return out;
}

/// Builds the per-frame boxes of `tracklets` for `drive`: boxes moved into the rectified left
/// camera (R_rect_00 * T_cam0_velo), 2-D boxes by project_box, world speeds from the drive's
/// ground-truth poses composed with the box centre (central differences over the image
/// timestamps), and the moving flag median speed > `moving_speed_mps`.
/// @throws DataError naming `source` when a track reaches past the drive's last frame.
/// camera_from_object_smoothed comes from smooth_world_track with `smoothing_half_window` frames.
[[nodiscard]] inline DriveObjects build_drive_objects(const std::vector<Tracklet>& tracklets, const RawDrive& drive,
                                                      double moving_speed_mps = 2.0,
                                                      const std::string& source = "tracklet_labels.xml",
                                                      int smoothing_half_window = 5) {
    if (!(moving_speed_mps >= 0) || !std::isfinite(moving_speed_mps))
        throw InvalidArgument("build_drive_objects: moving speed threshold must be finite and >= 0");
    DriveObjects out;
    out.moving_speed_mps = moving_speed_mps;
    out.by_frame.resize(drive.size());
    const RigidMotion rect_from_velo = drive.calibration.rect_from_velo();
    for (std::size_t id = 0; id < tracklets.size(); ++id) {
        const Tracklet& t = tracklets[id];
        if (t.poses.empty()) continue;
        if (static_cast<std::size_t>(t.last_frame()) >= drive.size())
            throw DataError(source, 0, "tracklet " + std::to_string(id) + " reaches frame " + std::to_string(t.last_frame()) +
                                           " but the drive has " + std::to_string(drive.size()) + " frames");
        TrackInfo info;
        info.track_id = static_cast<int>(id);
        info.object_class = t.object_class;
        info.first_frame = t.first_frame;
        info.last_frame = t.last_frame();
        const std::size_t n = t.poses.size();
        std::vector<Eigen::Vector3d> world(n);
        std::vector<RigidMotion> cam_from_obj(n);
        const Eigen::Vector3d centre(0.0, 0.0, 0.5 * t.height_m);
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t frame = static_cast<std::size_t>(t.first_frame) + k;
            cam_from_obj[k] = rect_from_velo * t.velo_from_object(k);
            world[k] = drive.poses[frame] * (cam_from_obj[k] * centre);
        }
        info.speeds_mps.assign(n, 0.0);
        for (std::size_t k = 0; k < n && n > 1; ++k) {
            const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? k : k + 1;
            const double dt = drive.times_s[static_cast<std::size_t>(t.first_frame) + b] -
                              drive.times_s[static_cast<std::size_t>(t.first_frame) + a];
            info.speeds_mps[k] = dt > 0 ? (world[b] - world[a]).norm() / dt : 0.0;
        }
        std::vector<RigidMotion> world_from_obj(n);
        std::vector<double> times(n);
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t frame = static_cast<std::size_t>(t.first_frame) + k;
            world_from_obj[k] = drive.poses[frame] * cam_from_obj[k];
            times[k] = drive.times_s[frame];
        }
        const std::vector<RigidMotion> smoothed = smooth_world_track(world_from_obj, times, smoothing_half_window);
        std::vector<double> sorted = info.speeds_mps;
        std::sort(sorted.begin(), sorted.end());
        info.median_speed_mps = sorted.size() % 2 ? sorted[sorted.size() / 2]
                                                  : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
        info.moving = info.median_speed_mps > moving_speed_mps;
        for (std::size_t k = 0; k < n; ++k) {
            FrameObject o;
            o.track_id = info.track_id;
            o.object_class = t.object_class;
            o.length_m = t.length_m, o.width_m = t.width_m, o.height_m = t.height_m;
            o.camera_from_object = cam_from_obj[k];
            o.camera_from_object_smoothed =
                drive.poses[static_cast<std::size_t>(t.first_frame) + k].inverse() * smoothed[k];
            o.box_2d = project_box(drive.camera(), o.camera_from_object, o.corners_object());
            o.in_image = o.box_2d.is_valid();
            o.occlusion = t.poses[k].occlusion;
            o.truncation = t.poses[k].truncation;
            o.speed_mps = info.speeds_mps[k];
            o.moving = info.moving;
            out.by_frame[static_cast<std::size_t>(t.first_frame) + k].push_back(o);
        }
        out.tracks.push_back(std::move(info));
    }
    return out;
}

/// Reads DRIVE/tracklet_labels.xml of a loaded drive and builds its objects.
[[nodiscard]] inline DriveObjects load_drive_objects(const RawDrive& drive, double moving_speed_mps = 2.0) {
    const auto path = drive.drive_dir / "tracklet_labels.xml";
    return build_drive_objects(read_tracklets(path), drive, moving_speed_mps, path.string());
}

}  // namespace mlpslam::kitti
