#pragma once
/// @file pose/residuals.hpp
/// Stereo (u, v, u_R) and mono (u, v) reprojection residuals of a previous-frame point moved by
/// T = T_{t<-t-1}, with analytic Jacobians w.r.t. a left-multiplied se(3) perturbation
/// T' = exp(delta) T, delta = (rho, phi) (pose/se3.hpp).
///
/// Sign: residual = predicted - observed, in pixels. (ORB-SLAM2's g2o edges use observed -
/// predicted with the Jacobian of that; the normal equations are the same.)

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/point_model.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <cmath>

namespace mlpslam {

/// Jacobian of a stereo residual w.r.t. delta = (rho, phi).
using StereoJacobian = Eigen::Matrix<double, 3, 6>;
/// Jacobian of a mono residual w.r.t. delta = (rho, phi).
using MonoJacobian = Eigen::Matrix<double, 2, 6>;

/// The previous-frame 3-D point of a correspondence: depth1 * K^-1 [u1, v1, 1]^T (camera t-1).
/// @note Back-projection X = z1 K^-1 [u1, v1, 1]^T (docs/pose.md). The caller checks `c.has_depth1()`.
[[nodiscard]] inline Eigen::Vector3d previous_point(const StereoCamera& camera, const Correspondence& c) noexcept {
    return camera.back_project(c.u1, c.v1, c.depth1_m);
}

namespace detail {
// d(u, v)/d delta for the moved point y (camera t); inverse depth iz = 1 / y.z.
// With dy/d delta = [I, -[y]x] and x' = x/z, y' = y/z:
//   du/d delta = [fx/z, 0, -fx x'/z, -fx x'y', fx (1 + x'^2), -fx y']
//   dv/d delta = [0, fy/z, -fy y'/z, -fy (1 + y'^2), fy x'y', fy x'].
[[nodiscard]] inline MonoJacobian projection_jacobian(const StereoCamera& camera, const Eigen::Vector3d& y,
                                                      double iz) noexcept {
    const double xn = y.x() * iz, yn = y.y() * iz;
    MonoJacobian j;
    j << camera.fx * iz, 0.0, -camera.fx * xn * iz, -camera.fx * xn * yn, camera.fx * (1.0 + xn * xn), -camera.fx * yn,
        0.0, camera.fy * iz, -camera.fy * yn * iz, -camera.fy * (1.0 + yn * yn), camera.fy * xn * yn, camera.fy * xn;
    return j;
}
}  // namespace detail

/// Stereo residual (u - u2, v - v2, u_R - right_u2) with u_R = u - bf / z of the point
/// y = T x_prev. Writes `jacobian` (d residual / d delta) when non-null.
/// Returns false, writing nothing, when y is not in front of the camera (z <= 0) or not finite.
/// @note The paper's Eq. (2), the residual of the pose objective Eq. (1); ORB-SLAM2's EdgeStereoSE3ProjectXYZOnlyPose.
[[nodiscard]] inline bool stereo_residual(const StereoCamera& camera, const RigidMotion& motion,
                                          const Eigen::Vector3d& x_prev, double u2, double v2, double right_u2,
                                          Eigen::Vector3d& residual_px, StereoJacobian* jacobian = nullptr) noexcept {
    const Eigen::Vector3d y = motion * x_prev;
    if (!(y.z() > 0.0) || !y.allFinite()) return false;
    const double iz = 1.0 / y.z();
    const double u = camera.fx * y.x() * iz + camera.cx;
    const double v = camera.fy * y.y() * iz + camera.cy;
    const double bf_iz = camera.bf() * iz;
    residual_px << u - u2, v - v2, u - bf_iz - right_u2;
    if (jacobian != nullptr) {
        jacobian->topRows<2>() = detail::projection_jacobian(camera, y, iz);
        // d(-bf/z)/d delta = bf/z^2 dz/d delta = bf/z^2 [0, 0, 1, y, -x, 0].
        const double c = bf_iz * iz;
        jacobian->row(2) = jacobian->row(0);
        (*jacobian)(2, 2) += c;
        (*jacobian)(2, 3) += c * y.y();
        (*jacobian)(2, 4) -= c * y.x();
    }
    return true;
}

/// Mono residual (u - u2, v - v2) of y = T x_prev; as stereo_residual without the right image.
/// @note ORB-SLAM2's EdgeSE3ProjectXYZOnlyPose.
[[nodiscard]] inline bool mono_residual(const StereoCamera& camera, const RigidMotion& motion,
                                        const Eigen::Vector3d& x_prev, double u2, double v2,
                                        Eigen::Vector2d& residual_px, MonoJacobian* jacobian = nullptr) noexcept {
    const Eigen::Vector3d y = motion * x_prev;
    if (!(y.z() > 0.0) || !y.allFinite()) return false;
    const double iz = 1.0 / y.z();
    residual_px << camera.fx * y.x() * iz + camera.cx - u2, camera.fy * y.y() * iz + camera.cy - v2;
    if (jacobian != nullptr) *jacobian = detail::projection_jacobian(camera, y, iz);
    return true;
}

/// Stereo residual of a correspondence against its current observation (u2, v2, right_u2).
[[nodiscard]] inline bool stereo_residual(const StereoCamera& camera, const RigidMotion& motion,
                                          const Correspondence& c, Eigen::Vector3d& residual_px,
                                          StereoJacobian* jacobian = nullptr) noexcept {
    return stereo_residual(camera, motion, previous_point(camera, c), c.u2, c.v2, c.right_u2, residual_px, jacobian);
}

/// Mono residual of a correspondence against its current observation (u2, v2).
[[nodiscard]] inline bool mono_residual(const StereoCamera& camera, const RigidMotion& motion, const Correspondence& c,
                                        Eigen::Vector2d& residual_px, MonoJacobian* jacobian = nullptr) noexcept {
    return mono_residual(camera, motion, previous_point(camera, c), c.u2, c.v2, residual_px, jacobian);
}

/// True when `c` is usable for a pose (is_usable_for_pose) and `motion` explains it: its chi2
/// (information by octave) within `chi2_stereo` for a stereo point, `chi2_mono` for a mono one.
/// An inlier of that motion, as the pose optimiser and RANSAC count them.
[[nodiscard]] inline bool is_inlier_of(const StereoCamera& camera, const RigidMotion& motion, const Correspondence& c,
                                       const OctaveInformation& information, double chi2_stereo, double chi2_mono) noexcept {
    if (!is_usable_for_pose(c)) return false;
    if (is_stereo_for_pose(c)) {
        Eigen::Vector3d r;
        return stereo_residual(camera, motion, c, r) && information(c.octave) * r.squaredNorm() <= chi2_stereo;
    }
    Eigen::Vector2d r;
    return mono_residual(camera, motion, c, r) && information(c.octave) * r.squaredNorm() <= chi2_mono;
}

}  // namespace mlpslam
