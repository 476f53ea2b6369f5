#pragma once
/// @file ceres/reprojection_cost.hpp
/// Stereo (u, v, u_R) and mono (u, v) reprojection residuals of a world point seen by a keyframe,
/// as Ceres cost functions with analytic Jacobians: pose/residuals.hpp's residual (predicted -
/// observed, pixels) times sqrt(information), information 1/scale_factor^(2 octave).
/// @note The paper's Eq. (2) (pose/residuals.hpp); ORB-SLAM2's EdgeStereoSE3ProjectXYZ and
/// EdgeSE3ProjectXYZ (Optimizer.cc, LocalBundleAdjustment).

#include <mlpslam/camera.hpp>
#include <mlpslam/ceres/se3_manifold.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/residuals.hpp>

#include <ceres/loss_function.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include <cmath>

namespace mlpslam {

namespace detail {
// Writes the ambient pose Jacobian (Rows x 12, R column-major then t: d y / d R(:, c) = x_c I,
// d y / d t = I) and the point Jacobian (Rows x 3, d y / d x = R) from d residual / d y.
template <int Rows>
inline void write_reprojection_jacobians(const Eigen::Matrix<double, Rows, 3>& dr_dy, const Eigen::Vector3d& x,
                                         const Eigen::Matrix3d& rotation, double** jacobians) noexcept {
    if (jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Rows, kPoseBlockSize, Eigen::RowMajor>> jp(jacobians[0]);
        for (int c = 0; c < 3; ++c) jp.template block<Rows, 3>(0, 3 * c) = dr_dy * x(c);
        jp.template rightCols<3>() = dr_dy;
    }
    if (jacobians[1] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Rows, 3, Eigen::RowMajor>> jx(jacobians[1]);
        jx = dr_dy * rotation;
    }
}

[[nodiscard]] inline bool wants_jacobian(double** jacobians) noexcept {
    return jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
}

// One observation as the cost functions hold it: the camera (not owned), left pixel, right
// column (stereo only) and sqrt(information).
struct Observation {
    const StereoCamera* camera = nullptr;
    double u = 0, v = 0, right_u = 0;
    double sqrt_information = 1;
};
}  // namespace detail

/// A reprojection residual of `Rows` rows (3 stereo, 2 mono) over the parameter blocks
/// (pose: 12 doubles of LeftSe3Manifold, point: 3 doubles, world frame). Holds a pointer to the
/// camera, which must outlive every solve using the cost. Default-constructible and set in place,
/// so an adjuster keeps them as reusable scratch.
template <int Rows>
class ReprojectionCost final
    : public ceres::SizedCostFunction<Rows, detail::kPoseBlockSize, detail::kPointBlockSize> {
    static_assert(Rows == 2 || Rows == 3, "2 rows (mono) or 3 rows (stereo)");

public:
    /// Sets the observation: left pixel (u, v), right column (stereo only) and sqrt(information).
    void set(const StereoCamera& camera, double u, double v, double right_u, double sqrt_information) noexcept {
        o_ = {&camera, u, v, right_u, sqrt_information};
    }

    /// Returns false (Ceres rejects the step) when the point is not in front of the camera.
    bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
        const RigidMotion pose = pose_from_block(parameters[0]);
        const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(parameters[1]);
        const bool want_jacobian = detail::wants_jacobian(jacobians);
        Eigen::Matrix<double, Rows, 1> r;
        Eigen::Matrix<double, Rows, 6> j;
        bool ok;
        if constexpr (Rows == 3)
            ok = stereo_residual(*o_.camera, pose, x, o_.u, o_.v, o_.right_u, r, want_jacobian ? &j : nullptr);
        else
            ok = mono_residual(*o_.camera, pose, x, o_.u, o_.v, r, want_jacobian ? &j : nullptr);
        if (!ok) return false;
        Eigen::Map<Eigen::Matrix<double, Rows, 1>> weighted(residuals);
        weighted = o_.sqrt_information * r;
        // The translation columns of the left-twist Jacobian are d residual / d y, y = R x + t.
        if (want_jacobian)
            detail::write_reprojection_jacobians<Rows>(o_.sqrt_information * j.template leftCols<3>(), x, pose.rotation,
                                                       jacobians);
        return true;
    }

private:
    detail::Observation o_;
};

/// The 3-row stereo residual (u, v, u_R).
using StereoReprojectionCost = ReprojectionCost<3>;
/// The 2-row mono residual (u, v).
using MonoReprojectionCost = ReprojectionCost<2>;

/// One half of a stereo residual as a 2-row block: Half 0 is (u, v), Half 1 is (u_R, 0). The
/// pair carries exactly the 3-row residual (the zero row adds nothing) in blocks of 2 rows, so
/// that with the mono (u, v) blocks every row block of the problem has 2 rows and Ceres uses its
/// compiled <2, 3, 6> Schur eliminator instead of the dynamic-size one. Each half evaluates the
/// whole residual and keeps its chi2 for JointHuberLoss, which applies the stereo Huber kernel to
/// the pair as one 3-row residual.
template <int Half>
class StereoHalfCost final : public ceres::SizedCostFunction<2, detail::kPoseBlockSize, detail::kPointBlockSize> {
    static_assert(Half == 0 || Half == 1, "half 0 is (u, v), half 1 is (u_R, 0)");

public:
    /// Sets the observation: left pixel (u, v), right column and sqrt(information).
    void set(const StereoCamera& camera, double u, double v, double right_u, double sqrt_information) noexcept {
        o_ = {&camera, u, v, right_u, sqrt_information};
    }

    /// chi2 of the whole 3-row residual at the last evaluation (read by JointHuberLoss).
    [[nodiscard]] const double* chi2_slot() const noexcept { return &chi2_; }

    bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
        const RigidMotion pose = pose_from_block(parameters[0]);
        const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(parameters[1]);
        const bool want_jacobian = detail::wants_jacobian(jacobians);
        Eigen::Vector3d r;
        StereoJacobian j;
        if (!stereo_residual(*o_.camera, pose, x, o_.u, o_.v, o_.right_u, r, want_jacobian ? &j : nullptr)) return false;
        r *= o_.sqrt_information;
        chi2_ = r.squaredNorm();
        Eigen::Map<Eigen::Vector2d> out(residuals);
        if constexpr (Half == 0)
            out = r.head<2>();
        else
            out << r(2), 0.0;
        if (want_jacobian) {
            Eigen::Matrix<double, 2, 3> dr_dy;
            if constexpr (Half == 0)
                dr_dy = o_.sqrt_information * j.topLeftCorner<2, 3>();
            else
                dr_dy << o_.sqrt_information * j.block<1, 3>(2, 0), Eigen::RowVector3d::Zero();
            detail::write_reprojection_jacobians<2>(dr_dy, x, pose.rotation, jacobians);
        }
        return true;
    }

private:
    detail::Observation o_;
    mutable double chi2_ = 0;  // written by Evaluate, read by the block's own loss right after
};

/// The Huber kernel of a whole stereo residual applied to one of its StereoHalfCost blocks.
/// With s the 3-row chi2 (from the half's chi2_slot) and s_half this block's share, it returns
/// rho = (huber(s) s_half / s, huber'(s), 0): the two halves' costs add up to the 3-row block's
/// 1/2 huber(s), and both are scaled by sqrt(huber'(s)), which is what Ceres' Corrector does to a
/// 3-row block under ceres::HuberLoss (whose second derivative is <= 0, so Ceres' curvature
/// correction is off). Ceres applies a block's loss right after evaluating that block's cost.
class JointHuberLoss final : public ceres::LossFunction {
public:
    /// Reads the chi2 of `slot` (a StereoHalfCost's chi2_slot) with Huber width `delta`.
    void set(const double* slot, double delta) noexcept {
        slot_ = slot;
        delta_ = delta;
    }

    void Evaluate(double s_half, double rho[3]) const override {
        const double s = *slot_;
        const double d2 = delta_ * delta_;
        if (s <= d2) {
            rho[0] = s_half;
            rho[1] = 1.0;
        } else {
            const double root = std::sqrt(s);
            rho[0] = (2.0 * delta_ * root - d2) * (s_half / s);
            rho[1] = delta_ / root;
        }
        rho[2] = 0.0;
    }

private:
    const double* slot_ = nullptr;
    double delta_ = 1.0;
};

}  // namespace mlpslam
