#pragma once
/// @file pose/robust_solver.hpp
/// RobustPoseSolver: PoseOptimizer from the caller's prior, with P3pRansac as the fallback when
/// the prior fails or keeps too few inliers. The default solver of the pipeline.

#include <mlpslam/camera.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/pose/ransac.hpp>
#include <mlpslam/pose/solver.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mlpslam {

/// Settings of RobustPoseSolver.
struct RobustPoseSolverConfig {
    PoseOptimizerConfig optimizer;  ///< the refinement (both paths)
    P3pRansacConfig ransac;         ///< the fallback initialiser (its chi2 and scale settings should match `optimizer`'s)
    /// The prior's solve is kept without RANSAC when it is ok and has at least this many inliers...
    std::size_t min_prior_inliers = 20;
    /// ...and at least this fraction of the used points as inliers.
    double min_prior_inlier_fraction = 0.5;
    bool use_ransac = true;  ///< false: only the prior path (PoseOptimizer alone)
};

/// What the last RobustPoseSolver::solve did, beyond the returned estimate.
struct RobustPoseReport {
    PoseEstimate prior;          ///< the solve from the caller's initial motion
    bool ransac_ran = false;     ///< the prior failed or kept too few inliers, and RANSAC was tried
    P3pRansacResult ransac;      ///< RANSAC's outcome (when ransac_ran)
    PoseEstimate from_ransac;    ///< the refinement of RANSAC's model (when ransac.ok)
};

/// Solves from the prior; when that fails or keeps fewer inliers than min_prior_inliers or
/// min_prior_inlier_fraction of the used points, runs P3pRansac and refines its best model
/// (starting from its consensus set). Returns the better of the two ok solves (more inliers; the
/// prior's on a tie), with `start` saying which; when both fail, the failure of the RANSAC path
/// (PoseFailure::NoConsensus when RANSAC found no model) and the caller's initial motion.
/// Span-size, camera and too-few-points failures are returned at once: RANSAC cannot help.
class RobustPoseSolver {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit RobustPoseSolver(RobustPoseSolverConfig config = {})
        : config_(validated(config)), optimizer_(config.optimizer), ransac_(config.ransac) {}

    [[nodiscard]] const RobustPoseSolverConfig& config() const noexcept { return config_; }
    /// Restarts RANSAC's random stream.
    void reseed(std::uint64_t seed) noexcept { ransac_.reseed(seed); }

    /// PoseSolver: T_{t<-t-1} from the points with use[i] != 0, starting at `initial`.
    PoseEstimate solve(const StereoCamera& camera, std::span<const Correspondence> points,
                       std::span<const std::uint8_t> use, const RigidMotion& initial) {
        report_ = {};
        report_.prior = optimizer_.solve(camera, points, use, initial);
        keep_optimizer_outputs();
        const PoseEstimate& prior = report_.prior;
        if (prior.failure == PoseFailure::InvalidInput || prior.failure == PoseFailure::TooFewPoints) return prior;
        const double used = static_cast<double>(optimizer_.last_stats().used_points);
        const bool enough = prior.ok && prior.inliers >= config_.min_prior_inliers &&
                            static_cast<double>(prior.inliers) >= config_.min_prior_inlier_fraction * used;
        if (enough || !config_.use_ransac) return prior;

        report_.ransac_ran = true;
        report_.ransac = ransac_.run(camera, points, use);
        if (!report_.ransac.ok) {
            if (prior.ok) return prior;
            PoseEstimate e;
            e.motion = initial;
            e.failure = PoseFailure::NoConsensus;
            e.start = PoseStart::Ransac;
            return e;
        }
        report_.from_ransac = optimizer_.solve(camera, points, use, report_.ransac.motion, ransac_.inliers());
        report_.from_ransac.start = PoseStart::Ransac;
        const PoseEstimate& refined = report_.from_ransac;
        if (refined.ok && (!prior.ok || refined.inliers > prior.inliers)) {
            keep_optimizer_outputs();
            return refined;
        }
        if (prior.ok) return prior;  // its outputs are still the kept ones
        PoseEstimate e = refined;
        e.motion = initial;          // the optimiser left RANSAC's model there
        return e;
    }

    /// Inlier flag of every input point for the returned estimate (all 0 when it failed).
    [[nodiscard]] std::span<const std::uint8_t> inliers() const noexcept { return inlier_flags_; }
    /// chi2 of every input point at the returned pose (NaN for unused points and after a failure
    /// before the rounds).
    [[nodiscard]] std::span<const double> chi2() const noexcept { return point_chi2_; }
    /// Both paths of the last solve.
    [[nodiscard]] const RobustPoseReport& last_report() const noexcept { return report_; }
    /// The optimiser (its last_stats() describe the last refinement run).
    [[nodiscard]] const PoseOptimizer& optimizer() const noexcept { return optimizer_; }

private:
    static RobustPoseSolverConfig validated(const RobustPoseSolverConfig& c) {
        if (!(c.min_prior_inlier_fraction >= 0.0 && c.min_prior_inlier_fraction <= 1.0))
            throw InvalidArgument("RobustPoseSolverConfig: min_prior_inlier_fraction must be in [0, 1]");
        return c;
    }
    void keep_optimizer_outputs() {
        const auto flags = optimizer_.inliers();
        const auto chi2 = optimizer_.chi2();
        inlier_flags_.assign(flags.begin(), flags.end());
        point_chi2_.assign(chi2.begin(), chi2.end());
    }

    RobustPoseSolverConfig config_;
    PoseOptimizer optimizer_;
    P3pRansac ransac_;
    RobustPoseReport report_;
    std::vector<std::uint8_t> inlier_flags_;
    std::vector<double> point_chi2_;
};

static_assert(PoseSolver<PoseOptimizer>);
static_assert(PoseSolver<RobustPoseSolver>);

}  // namespace mlpslam
