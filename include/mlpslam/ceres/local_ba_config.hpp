#pragma once
/// @file ceres/local_ba_config.hpp
/// Settings and diagnostics of CeresLocalBundleAdjuster (ceres/local_ba.hpp).

#include <mlpslam/error.hpp>
#include <mlpslam/pose/point_model.hpp>

#include <ceres/types.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <string>

namespace mlpslam {

/// Settings of CeresLocalBundleAdjuster. Defaults are ORB-SLAM2's LocalBundleAdjustment.
struct CeresLocalBaConfig {
    int first_pass_iterations = 5;    ///< Levenberg-Marquardt iterations with Huber (at most)
    int second_pass_iterations = 10;  ///< without the outliers, without Huber; 0 skips the pass
    double chi2_stereo = kChi2Stereo95;  ///< stereo outlier threshold (3 dof, 95 %)
    double chi2_mono = kChi2Mono95;      ///< mono outlier threshold (2 dof, 95 %)
    double huber_delta_stereo = std::sqrt(kChi2Stereo95);  ///< Huber width on sqrt(chi2), stereo
    double huber_delta_mono = std::sqrt(kChi2Mono95);      ///< Huber width on sqrt(chi2), mono
    bool huber_in_second_pass = false;  ///< ORB-SLAM2 removes the kernel for the second pass
    /// A point closer than this to a camera (or behind it) is an outlier there; observations
    /// already so at the start stay out of both passes. As PoseOptimizerConfig::min_moved_depth_m.
    double min_depth_m = 1e-3;
    /// SPARSE_SCHUR (default), DENSE_SCHUR or ITERATIVE_SCHUR (with the SCHUR_JACOBI
    /// preconditioner); every one eliminates the points first.
    ceres::LinearSolverType linear_solver = ceres::SPARSE_SCHUR;
    int num_threads = 1;  ///< Ceres' threads for evaluation and linear algebra
    /// Levenberg-Marquardt's first trust-region radius in each pass (Ceres' default is 1e4). A
    /// nearly undamped first step sends the points of outlier-ridden or two-view observations
    /// behind a camera, and Ceres rejects such a step: with 1e4 the first pass of bench_local_ba
    /// wasted 4 of its 5 iterations so, and ended 3.2 cm off (708 outliers flagged); with 1e2,
    /// 1.3 cm (521). docs/local_ba.md.
    double initial_trust_region_radius = 1e2;
    /// Each stereo residual as two 2-row blocks (u, v) and (u_R, 0) with its Huber kernel applied
    /// jointly (StereoHalfCost, JointHuberLoss): the same cost, gradient and normal equations as
    /// one 3-row block, but every row block then has 2 rows and Ceres runs its compiled <2, 3, 6>
    /// Schur eliminator (12 % fewer instructions per adjust; docs/local_ba.md). false: one 3-row
    /// block per stereo observation with ceres::HuberLoss.
    bool split_stereo_residuals = true;

    /// @throws InvalidArgument naming the first bad setting.
    void validate() const {
        auto require = [](bool ok, const char* what) {
            if (!ok) throw InvalidArgument(std::string("CeresLocalBaConfig: ") + what);
        };
        require(first_pass_iterations >= 1 && second_pass_iterations >= 0,
                "first_pass_iterations >= 1 and second_pass_iterations >= 0");
        require(chi2_stereo > 0 && chi2_mono > 0 && std::isfinite(chi2_stereo) && std::isfinite(chi2_mono),
                "chi2 thresholds must be finite and positive");
        require(huber_delta_stereo > 0 && huber_delta_mono > 0 && std::isfinite(huber_delta_stereo) &&
                    std::isfinite(huber_delta_mono),
                "Huber widths must be finite and positive");
        require(min_depth_m >= 0 && std::isfinite(min_depth_m), "min_depth_m must be finite and >= 0");
        require(linear_solver == ceres::SPARSE_SCHUR || linear_solver == ceres::DENSE_SCHUR ||
                    linear_solver == ceres::ITERATIVE_SCHUR,
                "linear_solver must be SPARSE_SCHUR, DENSE_SCHUR or ITERATIVE_SCHUR");
        require(num_threads >= 1, "num_threads must be >= 1");
        require(initial_trust_region_radius > 0 && std::isfinite(initial_trust_region_radius),
                "initial_trust_region_radius must be finite and positive");
    }
};

/// What one Ceres pass did.
struct CeresBaPassReport {
    bool ran = false;
    ceres::TerminationType termination = ceres::FAILURE;
    std::size_t observations = 0;  ///< residual blocks in the pass
    std::size_t iterations = 0;    ///< successful + unsuccessful LM steps
    double initial_cost = 0;       ///< Ceres' cost (1/2 sum of rho(chi2)) before and after the pass
    double final_cost = 0;
    double solve_ms = 0;           ///< building the Ceres problem and solving it
    std::string message;           ///< Ceres' own summary message
};

/// Diagnostics of the last CeresLocalBundleAdjuster::adjust (not needed to use the result).
struct CeresLocalBaReport {
    std::array<CeresBaPassReport, 2> passes{};
    std::size_t behind_at_start = 0;             ///< observations left out of both passes
    std::size_t outliers_after_first_pass = 0;   ///< observations left out of the second pass
    std::size_t final_outliers = 0;              ///< observation_inlier == 0 at the end
};

}  // namespace mlpslam
