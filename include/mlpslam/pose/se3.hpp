#pragma once
/// @file pose/se3.hpp
/// SO(3) and SE(3) exponential and logarithm maps on RigidMotion.
///
/// Twist order: xi = (rho, phi), translation part first (as Sophus), 6-vector `Twist`.
/// exp(xi) = (exp(phi), J(phi) rho) with J the left Jacobian of SO(3). Perturbations in pose/
/// multiply on the left: T' = exp(delta) * T.

#include <mlpslam/geometry.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace mlpslam {

/// A twist (rho, phi): translation part rho (metres), rotation vector phi (radians).
using Twist = Eigen::Matrix<double, 6, 1>;

namespace detail {
// Below this angle the maps use Taylor series (the closed forms lose digits as 1 - cos(theta)).
inline constexpr double kSmallAngleRad = 1e-5;
}  // namespace detail

/// exp: rotation vector (axis * angle, radians) -> rotation matrix (Rodrigues; Taylor near 0).
[[nodiscard]] inline Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) noexcept {
    const double theta2 = phi.squaredNorm();
    const double theta = std::sqrt(theta2);
    const Eigen::Matrix3d w = skew(phi);
    double a, b;  // R = I + a [phi]x + b [phi]x^2
    if (theta < detail::kSmallAngleRad) {
        a = 1.0 - theta2 / 6.0;
        b = 0.5 - theta2 / 24.0;
    } else {
        a = std::sin(theta) / theta;
        b = (1.0 - std::cos(theta)) / theta2;
    }
    return Eigen::Matrix3d::Identity() + a * w + b * (w * w);
}

/// log: rotation matrix -> rotation vector with angle in [0, pi]. Goes through the unit
/// quaternion (Eigen's Shepperd-style conversion) and atan2, so it stays accurate near 0 and pi.
/// At exactly pi the sign of the axis is one of the two equivalent choices.
[[nodiscard]] inline Eigen::Vector3d so3_log(const Eigen::Matrix3d& rotation) noexcept {
    Eigen::Quaterniond q(rotation);
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    const double vn = q.vec().norm();
    if (vn < detail::kSmallAngleRad) {
        // theta = 2 atan(vn / w) ~ 2 vn / w (1 - vn^2 / (3 w^2)).
        const double w = q.w();
        return (2.0 / w - 2.0 * vn * vn / (3.0 * w * w * w)) * q.vec();
    }
    const double theta = 2.0 * std::atan2(vn, q.w());
    return (theta / vn) * q.vec();
}

/// Left Jacobian of SO(3): J(phi) = I + (1 - cos t)/t^2 [phi]x + (t - sin t)/t^3 [phi]x^2.
[[nodiscard]] inline Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& phi) noexcept {
    const double theta2 = phi.squaredNorm();
    const double theta = std::sqrt(theta2);
    const Eigen::Matrix3d w = skew(phi);
    double a, b;
    if (theta < detail::kSmallAngleRad) {
        a = 0.5 - theta2 / 24.0;
        b = 1.0 / 6.0 - theta2 / 120.0;
    } else {
        a = (1.0 - std::cos(theta)) / theta2;
        b = (theta - std::sin(theta)) / (theta2 * theta);
    }
    return Eigen::Matrix3d::Identity() + a * w + b * (w * w);
}

/// Inverse of the left Jacobian: I - [phi]x / 2 + (1/t^2 - cot(t/2) / (2t)) [phi]x^2, written with
/// the half angle so it stays finite up to and at t = pi.
[[nodiscard]] inline Eigen::Matrix3d so3_left_jacobian_inverse(const Eigen::Vector3d& phi) noexcept {
    const double theta2 = phi.squaredNorm();
    const double theta = std::sqrt(theta2);
    const Eigen::Matrix3d w = skew(phi);
    double b;
    if (theta < detail::kSmallAngleRad) {
        b = 1.0 / 12.0 + theta2 / 720.0;
    } else {
        const double half = 0.5 * theta;
        b = 1.0 / theta2 - std::cos(half) / (std::sin(half) * 2.0 * theta);
    }
    return Eigen::Matrix3d::Identity() - 0.5 * w + b * (w * w);
}

/// exp: twist (rho, phi) -> rigid motion (R = exp(phi), t = J(phi) rho).
[[nodiscard]] inline RigidMotion se3_exp(const Twist& xi) noexcept {
    const Eigen::Vector3d rho = xi.head<3>();
    const Eigen::Vector3d phi = xi.tail<3>();
    return {so3_exp(phi), so3_left_jacobian(phi) * rho};
}

/// log: rigid motion -> twist (rho, phi), the inverse of se3_exp for rotation angles below pi
/// (at pi one of the two equivalent twists).
[[nodiscard]] inline Twist se3_log(const RigidMotion& motion) noexcept {
    const Eigen::Vector3d phi = so3_log(motion.rotation);
    Twist xi;
    xi.head<3>() = so3_left_jacobian_inverse(phi) * motion.translation;
    xi.tail<3>() = phi;
    return xi;
}

/// The left-perturbed motion exp(delta) * T (the update every solver in pose/ applies).
[[nodiscard]] inline RigidMotion left_perturbed(const Twist& delta, const RigidMotion& motion) noexcept {
    return se3_exp(delta) * motion;
}

}  // namespace mlpslam
