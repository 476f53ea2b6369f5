#pragma once
/// @file geometry.hpp
/// Rigid motions and two-view geometry on Eigen: [t]x, essential and fundamental matrices.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace mlpslam {

/// A rigid motion X' = R X + t. As a relative motion T_{t<-t-1} it maps points in the previous
/// camera frame to the current one; as a pose T_{world<-camera} it maps camera to world.
struct RigidMotion {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();

    /// The identity motion.
    [[nodiscard]] static RigidMotion identity() noexcept { return {}; }

    /// From a 3x4 [R | t] matrix (KITTI's pose rows).
    [[nodiscard]] static RigidMotion from_matrix3x4(const Eigen::Matrix<double, 3, 4>& m) {
        return {m.leftCols<3>(), m.col(3)};
    }
    /// The 3x4 [R | t] matrix.
    [[nodiscard]] Eigen::Matrix<double, 3, 4> matrix3x4() const {
        Eigen::Matrix<double, 3, 4> m;
        m << rotation, translation;
        return m;
    }
    /// The 4x4 homogeneous matrix.
    [[nodiscard]] Eigen::Matrix4d matrix4() const {
        Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
        m.topLeftCorner<3, 3>() = rotation;
        m.topRightCorner<3, 1>() = translation;
        return m;
    }

    /// Applies the motion to a point.
    [[nodiscard]] Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
    /// Composition: (a * b)(x) = a(b(x)).
    [[nodiscard]] RigidMotion operator*(const RigidMotion& b) const {
        return {rotation * b.rotation, rotation * b.translation + translation};
    }
    /// The inverse motion (R^T, -R^T t).
    [[nodiscard]] RigidMotion inverse() const {
        const Eigen::Matrix3d rt = rotation.transpose();
        return {rt, -rt * translation};
    }
    /// Rotation angle in radians (0..pi).
    [[nodiscard]] double rotation_angle_rad() const {
        const double c = std::clamp((rotation.trace() - 1.0) * 0.5, -1.0, 1.0);
        return std::acos(c);
    }
    /// True when every entry is finite and the rotation is orthonormal with det +1 within `tol`.
    [[nodiscard]] bool is_valid(double tol = 1e-6) const {
        if (!rotation.allFinite() || !translation.allFinite()) return false;
        const double orth = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
        return orth < tol && std::abs(rotation.determinant() - 1.0) < tol;
    }
};

/// The cross-product matrix [t]x, so that [t]x v = t x v.
template <class Derived>
[[nodiscard]] Eigen::Matrix<typename Derived::Scalar, 3, 3> skew(const Eigen::MatrixBase<Derived>& t) {
    Eigen::Matrix<typename Derived::Scalar, 3, 3> m;
    m << 0, -t(2), t(1), t(2), 0, -t(0), -t(1), t(0), 0;
    return m;
}

/// Essential matrix E = [t]x R of the relative motion x2 = R x1 + t, so that x2^T E x1 = 0 for
/// normalised image points.
[[nodiscard]] inline Eigen::Matrix3d essential_matrix(const RigidMotion& motion) {
    return skew(motion.translation) * motion.rotation;
}

/// Fundamental matrix F = K2^-T E K1^-1, so that q^T F p = 0 for pixels p (image 1) and q (image 2).
[[nodiscard]] inline Eigen::Matrix3d fundamental_matrix(const RigidMotion& motion, const Eigen::Matrix3d& k1,
                                                        const Eigen::Matrix3d& k2) {
    return k2.inverse().transpose() * essential_matrix(motion) * k1.inverse();
}

}  // namespace mlpslam
