#pragma once
/// @file ceres/se3_manifold.hpp
/// A keyframe pose T_{camera<-world} as a Ceres parameter block: 12 doubles (the rotation
/// column-major, then the translation, RigidMotion's own layout) on the manifold SE(3), with the
/// pose solver's tangent: a twist delta = (rho, phi) multiplied on the left, T' = exp(delta) T
/// (pose/se3.hpp). Storing R and t rather than a twist means no residual ever evaluates exp.

#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/se3.hpp>

#include <ceres/manifold.h>

#include <Eigen/Core>

namespace mlpslam {

namespace detail {
inline constexpr int kPoseBlockSize = 12;  ///< doubles of a pose parameter block
inline constexpr int kPointBlockSize = 3;  ///< doubles of a point parameter block
}  // namespace detail

/// Reads a pose parameter block (R column-major, t).
[[nodiscard]] inline RigidMotion pose_from_block(const double* block) noexcept {
    RigidMotion m;
    m.rotation = Eigen::Map<const Eigen::Matrix3d>(block);
    m.translation = Eigen::Map<const Eigen::Vector3d>(block + 9);
    return m;
}

/// Writes a pose into a parameter block (R column-major, t).
inline void pose_to_block(const RigidMotion& pose, double* block) noexcept {
    Eigen::Map<Eigen::Matrix3d> rotation(block);
    Eigen::Map<Eigen::Vector3d> translation(block + 9);
    rotation = pose.rotation;
    translation = pose.translation;
}

/// SE(3) on the 12-double pose block with left perturbation: Plus(T, delta) = exp(delta) T,
/// Minus(Y, X) = log(Y X^-1), both through pose/se3.hpp; the Jacobians are exact, so Ceres'
/// own checks (GradientChecker, Problem::Evaluate in the tangent space) hold.
/// @note The tangent is the pose solver's (docs/pose.md); the residual Jacobians w.r.t. the
/// ambient block times PlusJacobian give exactly pose/residuals.hpp's 3x6 / 2x6 Jacobians.
class LeftSe3Manifold final : public ceres::Manifold {
public:
    [[nodiscard]] int AmbientSize() const override { return detail::kPoseBlockSize; }
    [[nodiscard]] int TangentSize() const override { return 6; }

    bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
        pose_to_block(left_perturbed(Eigen::Map<const Twist>(delta), pose_from_block(x)), x_plus_delta);
        return true;
    }

    /// d exp(delta) T / d delta at 0: column j of R moves by -[R_j]x phi, t by rho - [t]x phi.
    bool PlusJacobian(const double* x, double* jacobian) const override {
        const RigidMotion pose = pose_from_block(x);
        Eigen::Map<Eigen::Matrix<double, 12, 6, Eigen::RowMajor>> j(jacobian);
        j.setZero();
        for (int c = 0; c < 3; ++c) j.block<3, 3>(3 * c, 3) = -skew(pose.rotation.col(c));
        j.block<3, 3>(9, 0).setIdentity();
        j.block<3, 3>(9, 3) = -skew(pose.translation);
        return true;
    }

    bool Minus(const double* y, const double* x, double* y_minus_x) const override {
        Eigen::Map<Twist> out(y_minus_x);
        out = se3_log(pose_from_block(y) * pose_from_block(x).inverse());
        return true;
    }

    /// d log(Y X^-1) / d Y at Y = X: with A = dR R^T, phi = vee of A's skew part and
    /// rho = dt - A t (first order of so3_log and of J^-1 at the identity).
    bool MinusJacobian(const double* x, double* jacobian) const override {
        const RigidMotion pose = pose_from_block(x);
        Eigen::Map<Eigen::Matrix<double, 6, 12, Eigen::RowMajor>> j(jacobian);
        j.setZero();
        for (int k = 0; k < 9; ++k) {
            const int row = k % 3, col = k / 3;  // column-major element (row, col) of R
            Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
            a.row(row) = pose.rotation.col(col).transpose();  // e_row e_col^T R^T
            j.block<3, 1>(0, k) = -a * pose.translation;
            j(3, k) = 0.5 * (a(2, 1) - a(1, 2));
            j(4, k) = 0.5 * (a(0, 2) - a(2, 0));
            j(5, k) = 0.5 * (a(1, 0) - a(0, 1));
        }
        j.block<3, 3>(0, 9).setIdentity();
        return true;
    }
};

}  // namespace mlpslam
