#pragma once
/// @file label/tracklet_objects.hpp
/// KITTI raw tracklets turned into the labeller's objects (label/objects.hpp): boxes moved into
/// the rectified left camera, 2-D boxes, each track's world-frame speed and moving flag. Needs
/// pugixml (through kitti/tracklets.hpp, the XML reader).

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/kitti/tracklets.hpp>
#include <mlpslam/label/objects.hpp>
#include <mlpslam/statistics.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

namespace mlpslam::label {

/// Smooths a track's world poses (one per consecutive frame, times in seconds): at each frame,
/// the position is the value at that time of a straight line fitted by least squares to the
/// positions within +-`half_window` frames, and the rotation the normalised mean of the window's
/// quaternions (sign-aligned to the centre's). Tracklet boxes are hand-placed on Velodyne points
/// and jitter by decimetres and a degree or so from frame to frame; at the tram's 70-86 m that
/// jitter alone moves its points' projections by 1-3 px between consecutive frames, far more than
/// its real motion does (docs/results.md, the tram). motion_px must measure the motion, not the jitter.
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
[[nodiscard]] inline DriveObjects build_drive_objects(const std::vector<kitti::Tracklet>& tracklets, const kitti::RawDrive& drive,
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
        const kitti::Tracklet& t = tracklets[id];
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
        info.median_speed_mps = median_of(info.speeds_mps);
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
[[nodiscard]] inline DriveObjects load_drive_objects(const kitti::RawDrive& drive, double moving_speed_mps = 2.0) {
    const auto path = drive.drive_dir / "tracklet_labels.xml";
    return build_drive_objects(kitti::read_tracklets(path), drive, moving_speed_mps, path.string());
}

}  // namespace mlpslam::label
