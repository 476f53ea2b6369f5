#pragma once
/// @file ceres/reprojection_cost.hpp
/// Stereo (u, v, u_R) and mono (u, v) reprojection residuals of a world point seen by a keyframe,
/// as Ceres cost functions with analytic Jacobians: pose/residuals.hpp's residual (predicted -
/// observed, pixels) times sqrt(information), information 1/scale_factor^(2 octave).
/// @note Design section 3 (pose solver residuals); ORB-SLAM2's EdgeStereoSE3ProjectXYZ and
/// EdgeSE3ProjectXYZ (Optimizer.cc, LocalBundleAdjustment).

#include <mlpslam/camera.hpp>
#include <mlpslam/ceres/se3_manifold.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/residuals.hpp>

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace mlpslam {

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
        camera_ = &camera;
        u_ = u;
        v_ = v;
        right_u_ = right_u;
        sqrt_information_ = sqrt_information;
    }

    /// Returns false (Ceres rejects the step) when the point is not in front of the camera.
    bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
        const RigidMotion pose = pose_from_block(parameters[0]);
        const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(parameters[1]);
        const bool want_jacobian = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
        Eigen::Matrix<double, Rows, 1> r;
        Eigen::Matrix<double, Rows, 6> j;
        bool ok;
        if constexpr (Rows == 3)
            ok = stereo_residual(*camera_, pose, x, u_, v_, right_u_, r, want_jacobian ? &j : nullptr);
        else
            ok = mono_residual(*camera_, pose, x, u_, v_, r, want_jacobian ? &j : nullptr);
        if (!ok) return false;
        Eigen::Map<Eigen::Matrix<double, Rows, 1>> weighted(residuals);
        weighted = sqrt_information_ * r;
        if (!want_jacobian) return true;
        // The translation columns of the left-twist Jacobian are d residual / d y, y = R x + t.
        const Eigen::Matrix<double, Rows, 3> dr_dy = sqrt_information_ * j.template leftCols<3>();
        if (jacobians[0] != nullptr) {
            // Ambient block (R column-major, t): d y / d R(:, c) = x_c I, d y / d t = I.
            Eigen::Map<Eigen::Matrix<double, Rows, detail::kPoseBlockSize, Eigen::RowMajor>> jp(jacobians[0]);
            for (int c = 0; c < 3; ++c) jp.template block<Rows, 3>(0, 3 * c) = dr_dy * x(c);
            jp.template rightCols<3>() = dr_dy;
        }
        if (jacobians[1] != nullptr) {
            Eigen::Map<Eigen::Matrix<double, Rows, 3, Eigen::RowMajor>> jx(jacobians[1]);
            jx = dr_dy * pose.rotation;
        }
        return true;
    }

private:
    const StereoCamera* camera_ = nullptr;
    double u_ = 0, v_ = 0, right_u_ = 0;
    double sqrt_information_ = 1;
};

/// The 3-row stereo residual (u, v, u_R).
using StereoReprojectionCost = ReprojectionCost<3>;
/// The 2-row mono residual (u, v).
using MonoReprojectionCost = ReprojectionCost<2>;

}  // namespace mlpslam
