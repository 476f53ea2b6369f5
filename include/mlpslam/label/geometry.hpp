#pragma once
/// @file label/geometry.hpp
/// Ground-truth labels of one correspondence from the 3-D boxes of a KITTI raw drive: which
/// object's box the stereo-triangulated point lies in (with a depth-dependent margin), whether
/// that object moves, whether the label is ambiguous, and how far the object's own motion moves
/// the point's projection (motion_px). Eigen only.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/label/objects.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

namespace mlpslam::label {

/// The label margin around a moving object's 3-D box.
///
/// Stereo depth error lies along the viewing ray and grows with depth:
/// sigma_z = z^2 / bf * sigma_d. The point's depth interval is [z - m(z), z + m(z)] with
/// m(z) = max(min_margin_m, sigma_count * z^2 / bf * sigma_disparity_px); across the ray the
/// triangulation error is only z / f * sigma_d (a few cm), so there the box grows by
/// min_margin_m alone, which also absorbs the annotation error of the boxes.
/// Defaults: sigma_d = 0.5 px (ORB with SAD and parabola sub-pixel refinement), k = 2 (two
/// sigma: about 95 % of the object's own surface points, whose triangulation scatters along the
/// ray, stay within the grown box), m0 = 0.15 m (box annotation error). On the shared drive
/// (bf = 387.6 m px) m(z) is 0.15 m up to 7.6 m, 1.0 m at 20 m (the cyclists), 16.5 m at 80 m
/// (the tram). Measured on the shared drive (K = 1, 10000 features): with k = 1 instead of 2 the
/// cyclists' dynamic rows fall from 1,437 to 1,165 and the tram's from 3,998 to 3,202, the rest
/// becoming "background" although they sit on the movers' surfaces: the mislabelling of thin
/// movers the margin exists to prevent. The rows inside the nominal boxes (the non-ambiguous
/// ones) do not depend on k.
struct LabelMarginConfig {
    double min_margin_m = 0.15;        ///< m0: margin on every face, and the least depth margin
    double sigma_disparity_px = 0.5;   ///< sigma_d: disparity noise
    double sigma_count = 2.0;          ///< k: how many sigma_z the depth interval spans each way

    /// m(z) along the viewing ray, metres.
    [[nodiscard]] double depth_margin_m(double depth_m, double bf) const noexcept {
        return std::max(min_margin_m, sigma_count * depth_m * depth_m / bf * sigma_disparity_px);
    }
    /// @throws InvalidArgument for a negative or non-finite value.
    void validate() const {
        if (!(min_margin_m >= 0) || !std::isfinite(min_margin_m) || !(sigma_disparity_px >= 0) ||
            !std::isfinite(sigma_disparity_px) || !(sigma_count >= 0) || !std::isfinite(sigma_count))
            throw InvalidArgument("LabelMarginConfig: margins must be finite and >= 0");
    }
};

/// Where a point lies relative to one 3-D box.
struct BoxContainment {
    bool inside = false;       ///< the triangulated point lies inside the nominal box
    bool with_margin = false;  ///< its depth interval meets the box grown by min_margin_m
};

/// Tests a camera-frame point against `box` (both in the same camera frame): `inside` with the
/// nominal box in object coordinates, `with_margin` by intersecting the segment
/// X * (z +- depth_margin_m) / z with the box grown by `face_margin_m` (slab method).
[[nodiscard]] inline BoxContainment box_containment(const FrameObject& box, const Eigen::Vector3d& point_camera,
                                                    double depth_margin_m, double face_margin_m) noexcept {
    BoxContainment r;
    const RigidMotion object_from_camera = box.camera_from_object.inverse();
    const Eigen::Vector3d p = object_from_camera * point_camera;
    const Eigen::Vector3d lo(-0.5 * box.length_m, -0.5 * box.width_m, 0.0);
    const Eigen::Vector3d hi(0.5 * box.length_m, 0.5 * box.width_m, box.height_m);
    r.inside = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    const double z = point_camera.z();
    if (!(z > 0)) return r;
    const Eigen::Vector3d a = object_from_camera * (point_camera * ((z - depth_margin_m) / z));
    const Eigen::Vector3d b = object_from_camera * (point_camera * ((z + depth_margin_m) / z));
    const Eigen::Vector3d lo_m = lo.array() - face_margin_m, hi_m = hi.array() + face_margin_m;
    double t0 = 0.0, t1 = 1.0;
    const Eigen::Vector3d d = b - a;
    for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-12) {
            if (a[i] < lo_m[i] || a[i] > hi_m[i]) return r;
            continue;
        }
        double ta = (lo_m[i] - a[i]) / d[i], tb = (hi_m[i] - a[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return r;
    }
    r.with_margin = true;
    return r;
}

/// Pixel distance between where the object's own motion takes a point and where a static point
/// would land: X1 in camera t-K on the object `previous` (its box at t-K) is carried with the
/// object to `current` (its box at t), X_t = C_t C_{t-K}^-1 X1 with the jitter-smoothed poses
/// (FrameObject::camera_from_object_smoothed), and compared with the static
/// prediction T_{t<-t-K} X1. NaN when either lands behind the camera (z < 0.1 m).
[[nodiscard]] inline double object_motion_px(const StereoCamera& camera, const RigidMotion& current_from_previous,
                                             const FrameObject& previous, const FrameObject& current,
                                             const Eigen::Vector3d& point_previous) noexcept {
    const Eigen::Vector3d moved =
        current.camera_from_object_smoothed * (previous.camera_from_object_smoothed.inverse() * point_previous);
    const Eigen::Vector3d still = current_from_previous * point_previous;
    if (!(moved.z() > 0.1) || !(still.z() > 0.1)) return std::numeric_limits<double>::quiet_NaN();
    return (camera.project(moved) - camera.project(still)).norm();
}

/// Why a correspondence got no label.
enum class LabelOutcome : std::uint8_t {
    Labelled,        ///< a row for the dataset
    OutsideBoxes,    ///< the current pixel is in no 2-D box of frame t
    NoDepth,         ///< no stereo depth in frame t-K: cannot be placed in 3-D
    NoPreviousBox,   ///< a candidate moving object has no box in frame t-K: cannot be decided
    BehindCamera,    ///< motion_px undefined (the moved point is behind a camera)
};

/// The label of one correspondence.
struct GeometricLabel {
    LabelOutcome outcome = LabelOutcome::OutsideBoxes;
    std::uint8_t label = kStaticClass;  ///< kStaticClass / kDynamicClass
    int track_id = -1;                  ///< the box the point was assigned to
    ObjectClass object_class = ObjectClass::Unknown;
    bool in_object = false;   ///< inside that object's 3-D box (with the margin for a moving one); false: background
    bool ambiguous = false;   ///< dynamic only through the margin: outside the nominal box of a moving object
    double motion_px = 0.0;   ///< object_motion_px for a dynamic point, 0 otherwise
    double depth_margin_m = 0.0;  ///< m(z1) used
};

/// What every labeller does first: the nearest object whose 2-D box holds the current pixel
/// (nearest_box_at); for a point in no box nullptr with out.outcome OutsideBoxes, for a point
/// without a usable depth nullptr with NoDepth; otherwise the object, with `x1` the previous point
/// back-projected and out.depth_margin_m its margin.
[[nodiscard]] inline const FrameObject* begin_label(const StereoCamera& camera, std::span<const FrameObject> current,
                                                    const Correspondence& c, const LabelMarginConfig& margin,
                                                    GeometricLabel& out, Eigen::Vector3d& x1) {
    const FrameObject* nearest_2d = nearest_box_at(current, c.u2, c.v2);
    if (!nearest_2d) return nullptr;  // OutsideBoxes
    if (!c.has_depth1()) {
        out.outcome = LabelOutcome::NoDepth;
        return nullptr;
    }
    x1 = camera.back_project(c.u1, c.v1, c.depth1_m);
    out.depth_margin_m = margin.depth_margin_m(x1.z(), camera.bf());
    return nearest_2d;
}

/// Labels one correspondence from the boxes of frame t-K (`previous`) and t (`current`).
///
/// The point is triangulated from the previous frame, X1 = z1 K^-1 (u1, v1, 1), and tested
/// against the t-K box of every object whose 2-D box in frame t contains (u2, v2). In order:
/// inside a moving object's nominal box -> dynamic; inside a parked object's box -> static
/// (in_object); within the margin of a moving object's box -> dynamic and ambiguous; otherwise
/// background -> static, assigned to the nearest of the 2-D boxes. motion_px is measured for
/// dynamic points only; a parked object's measured motion (0.3-0.4 m/s on the shared drive) is
/// annotation jitter, so its points get 0.
/// @note Labels from geometry, the depth-dependent margin and observability: data/README.md and docs/results.md.
[[nodiscard]] inline GeometricLabel label_correspondence(const StereoCamera& camera,
                                                         const RigidMotion& current_from_previous,
                                                         std::span<const FrameObject> previous,
                                                         std::span<const FrameObject> current,
                                                         const Correspondence& c, const LabelMarginConfig& margin) {
    GeometricLabel out;
    Eigen::Vector3d x1;
    const FrameObject* nearest_2d = begin_label(camera, current, c, margin, out, x1);
    if (!nearest_2d) return out;
    const FrameObject* moving_inside = nullptr;
    const FrameObject* parked_inside = nullptr;
    const FrameObject* moving_margin = nullptr;
    const FrameObject* moving_margin_cur = nullptr;
    const FrameObject* moving_inside_cur = nullptr;
    double best_inside = std::numeric_limits<double>::infinity(), best_margin = best_inside;
    bool undecidable = false;
    for (const auto& o : current) {
        if (!o.in_image || !o.box_2d.contains(c.u2, c.v2)) continue;
        const FrameObject* prev = find_track(previous, o.track_id);
        if (!prev) {
            undecidable |= o.moving;
            continue;
        }
        const BoxContainment b = box_containment(*prev, x1, out.depth_margin_m, margin.min_margin_m);
        const double dist = (prev->camera_from_object * prev->centre_object() - x1).norm();
        if (o.moving && b.inside && dist < best_inside) best_inside = dist, moving_inside = prev, moving_inside_cur = &o;
        if (!o.moving && b.inside && !parked_inside) parked_inside = prev;
        if (o.moving && b.with_margin && !b.inside && dist < best_margin)
            best_margin = dist, moving_margin = prev, moving_margin_cur = &o;
    }
    const FrameObject* chosen = nullptr;
    const FrameObject* chosen_cur = nullptr;
    if (moving_inside) {
        chosen = moving_inside, chosen_cur = moving_inside_cur;
    } else if (parked_inside) {
        out.outcome = LabelOutcome::Labelled;
        out.label = kStaticClass;
        out.track_id = parked_inside->track_id;
        out.object_class = parked_inside->object_class;
        out.in_object = true;
        return out;
    } else if (moving_margin) {
        chosen = moving_margin, chosen_cur = moving_margin_cur;
        out.ambiguous = true;
    } else if (undecidable) {
        out.outcome = LabelOutcome::NoPreviousBox;
        return out;
    } else {
        out.outcome = LabelOutcome::Labelled;
        out.label = kStaticClass;
        out.track_id = nearest_2d->track_id;
        out.object_class = nearest_2d->object_class;
        return out;
    }
    out.motion_px = object_motion_px(camera, current_from_previous, *chosen, *chosen_cur, x1);
    if (!std::isfinite(out.motion_px)) {
        out.outcome = LabelOutcome::BehindCamera;
        out.motion_px = 0;
        return out;
    }
    out.outcome = LabelOutcome::Labelled;
    out.label = kDynamicClass;
    out.track_id = chosen->track_id;
    out.object_class = chosen->object_class;
    out.in_object = true;
    return out;
}

}  // namespace mlpslam::label
