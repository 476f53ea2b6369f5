#pragma once
/// @file pose/robust_solver.hpp
/// RobustPoseSolver: PoseOptimizer from the caller's prior, with P3pRansac as the fallback when
/// the prior fails or keeps too few inliers. The default solver of the pipeline. Given the
/// measured motion model, it refuses a pose that moves the camera further from it than a vehicle
/// can in one frame: when a large mover covers most of the view, the biggest consensus is the
/// mover's (docs/local_map.md, "A mover taken for the world").

#include <mlpslam/camera.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/pose/ransac.hpp>
#include <mlpslam/pose/solver.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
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
    /// With a motion model (the 5-argument solve), a pose whose translation lies further than
    /// this from the model's, metres, contradicts it (kMaxMotionModelDeviationM: why 0.15).
    /// Infinity: nothing contradicts.
    double max_motion_model_deviation_m = kMaxMotionModelDeviationM;
};

/// What the last RobustPoseSolver::solve did, beyond the returned estimate.
struct RobustPoseReport {
    PoseEstimate prior;          ///< the solve from the caller's initial motion
    bool ransac_ran = false;     ///< the prior failed or kept too few inliers, and RANSAC was tried
    P3pRansacResult ransac;      ///< RANSAC's outcome (when ransac_ran)
    PoseEstimate from_ransac;    ///< the refinement of RANSAC's model (when ransac.ok)
    /// The pose of the paths above contradicted the motion model (5-argument solve) ...
    bool contradicted_motion_model = false;
    /// ... and this is the solve from the model's own consensus (when contradicted_motion_model)
    PoseEstimate from_motion_model;
};

/// Solves from the prior; when that fails or keeps fewer inliers than min_prior_inliers or
/// min_prior_inlier_fraction of the used points, runs P3pRansac and refines its best model
/// (starting from its consensus set). Returns the better of the two ok solves (more inliers; the
/// prior's on a tie), with `start` saying which; when both fail, the failure of the RANSAC path
/// (PoseFailure::NoConsensus when RANSAC found no model) and the caller's initial motion.
/// Span-size, camera and too-few-points failures are returned at once: RANSAC cannot help.
///
/// With a measured `motion_model` (the 5-argument solve), a pose so found whose translation lies
/// more than max_motion_model_deviation_m from the model's contradicts it: two motions are in
/// view and the larger is not the camera's. The points consistent with the model (chi2 under
/// the thresholds at the model) are then solved alone, from the model (the others cannot come
/// back: they would pull the pose a little further each frame); when it keeps at least
/// min_prior_inliers inliers and does not contradict the model itself, it is returned (the
/// world the model predicts is there), else PoseFailure::ContradictsMotionModel. Either way the
/// estimate says refused_contradicting_consensus.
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
        return solve(camera, points, use, initial, nullptr);
    }

    /// As above, then checked against `motion_model` (T_{t<-t-1} of a measured velocity; nullptr:
    /// no model, nothing checked). `initial` may differ from it (the pipeline's fine pose starts
    /// from the coarse one).
    PoseEstimate solve(const StereoCamera& camera, std::span<const Correspondence> points,
                       std::span<const std::uint8_t> use, const RigidMotion& initial, const RigidMotion* motion_model) {
        report_ = {};
        PoseEstimate e = solve_consensus(camera, points, use, initial);
        if (motion_model == nullptr || !e.ok || agrees(e.motion, *motion_model)) return e;
        report_.contradicted_motion_model = true;
        PoseEstimate& m = report_.from_motion_model;
        m = optimizer_.solve_explained_by(camera, points, use, *motion_model);
        m.refused_contradicting_consensus = true;
        if (m.ok && m.inliers >= config_.min_prior_inliers && agrees(m.motion, *motion_model)) {
            keep_optimizer_outputs();
            return m;
        }
        std::fill(inlier_flags_.begin(), inlier_flags_.end(), std::uint8_t{0});
        std::fill(point_chi2_.begin(), point_chi2_.end(), std::numeric_limits<double>::quiet_NaN());
        PoseEstimate failed;
        failed.motion = initial;
        failed.failure = PoseFailure::ContradictsMotionModel;
        failed.refused_contradicting_consensus = true;
        return failed;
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
    // The prior's solve, or RANSAC's when the prior's fails or keeps too few inliers (above).
    PoseEstimate solve_consensus(const StereoCamera& camera, std::span<const Correspondence> points,
                                 std::span<const std::uint8_t> use, const RigidMotion& initial) {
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

    [[nodiscard]] bool agrees(const RigidMotion& motion, const RigidMotion& model) const noexcept {
        return (motion.translation - model.translation).norm() <= config_.max_motion_model_deviation_m;
    }

    static RobustPoseSolverConfig validated(const RobustPoseSolverConfig& c) {
        if (!(c.min_prior_inlier_fraction >= 0.0 && c.min_prior_inlier_fraction <= 1.0))
            throw InvalidArgument("RobustPoseSolverConfig: min_prior_inlier_fraction must be in [0, 1]");
        if (!(c.max_motion_model_deviation_m > 0.0))
            throw InvalidArgument("RobustPoseSolverConfig: max_motion_model_deviation_m must be positive (infinity: no check)");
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
