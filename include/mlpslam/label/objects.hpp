#pragma once
/// @file label/objects.hpp
/// The objects a labeller reasons about: each track's 3-D box per frame in the rectified left
/// camera, its 2-D box in the left image, and its motion summary. Eigen only; read from KITTI
/// tracklets by label/tracklet_objects.hpp and from the simulator by label/sim_labeller.hpp.

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace mlpslam::label {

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
    [[nodiscard]] const FrameObject* find(std::size_t frame, int track_id) const noexcept;
};

/// The boxes a detector would report for the tracklets of one frame: every object of a
/// potentially dynamic class whose projected box is in the image.
inline void boxes_from_objects(const std::vector<FrameObject>& objects, std::vector<ObjectBox>& boxes,
                               std::vector<std::uint8_t>& moving) {
    boxes.clear();
    moving.clear();
    for (const auto& o : objects) {
        if (!o.in_image || !is_potentially_dynamic(o.object_class)) continue;
        boxes.push_back(ObjectBox{o.object_class, o.track_id, 1.0f, o.box_2d});
        moving.push_back(o.moving ? 1 : 0);
    }
}

/// The object of track `track_id` among `objects`, or nullptr.
[[nodiscard]] inline const FrameObject* find_track(std::span<const FrameObject> objects, int track_id) noexcept {
    for (const auto& o : objects)
        if (o.track_id == track_id) return &o;
    return nullptr;
}

inline const FrameObject* DriveObjects::find(std::size_t frame, int track_id) const noexcept {
    return frame < by_frame.size() ? find_track(by_frame[frame], track_id) : nullptr;
}

/// Of the objects whose 2-D box holds (u, v), the one whose box centre is nearest the camera;
/// nullptr when no box holds it.
[[nodiscard]] inline const FrameObject* nearest_box_at(std::span<const FrameObject> objects, float u, float v) noexcept {
    const FrameObject* nearest = nullptr;
    double nearest_depth = std::numeric_limits<double>::infinity();
    for (const auto& o : objects) {
        if (!o.in_image || !o.box_2d.contains(u, v)) continue;
        const double z = (o.camera_from_object * o.centre_object()).z();
        if (z < nearest_depth) nearest_depth = z, nearest = &o;
    }
    return nearest;
}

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

}  // namespace mlpslam::label
