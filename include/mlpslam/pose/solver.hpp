#pragma once
/// @file pose/solver.hpp
/// PoseOptimizer: motion-only pose refinement with ORB-SLAM2's Optimizer::PoseOptimization
/// behaviour (the paper's Eq. (1)-(2); docs/pose.md), satisfying the PoseSolver concept.
/// Over 300 lines: the optimiser's rounds, its LM iterations and its final checks are one solve.

#include <mlpslam/camera.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/normal_equations.hpp>
#include <mlpslam/pose/point_model.hpp>
#include <mlpslam/pose/residuals.hpp>
#include <mlpslam/pose/se3.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// The default bound on how far a pose may lie from a measured constant-velocity motion model,
/// metres (RobustPoseSolverConfig and LocalMapTrackerConfig::max_motion_model_deviation_m). The
/// model is the last frame's velocity, so this bounds the change of velocity in one frame:
/// 0.15 m is 1.5 g at 10 Hz (KITTI), more than a car brakes or accelerates; on the shared KITTI
/// drive the tracked velocity changes by at most 0.059 m a frame (median 0.013), while a bus
/// crossing 10 m ahead at 4 m/s moves the consensus by 0.4 m a frame. Scale it with the frame
/// interval squared for another rate.
inline constexpr double kMaxMotionModelDeviationM = 0.15;

/// Settings of PoseOptimizer. Defaults are ORB-SLAM2's PoseOptimization.
struct PoseOptimizerConfig {
    double scale_factor = 1.2;              ///< sigma^2 = scale_factor^(2 * octave)
    double chi2_stereo = kChi2Stereo95;     ///< stereo outlier threshold (3 dof, 95 %)
    double chi2_mono = kChi2Mono95;         ///< mono outlier threshold (2 dof, 95 %)
    double huber_delta_stereo = std::sqrt(kChi2Stereo95);  ///< Huber width on sqrt(chi2), stereo
    double huber_delta_mono = std::sqrt(kChi2Mono95);      ///< Huber width on sqrt(chi2), mono
    int rounds = 4;                         ///< outlier-marking rounds
    int iterations_per_round = 10;          ///< Levenberg-Marquardt iterations per round (at most)
    bool huber_in_last_round = false;       ///< ORB-SLAM2 drops the robust kernel in the last round
    /// Every round starts again from `initial` (ORB-SLAM2 resets the vertex to the frame's pose
    /// each round); false starts each round from the previous round's result.
    bool restart_each_round = true;
    /// After a round, stop when fewer inliers remain (ORB-SLAM2 writes `edges().size() < 10`,
    /// which counts every edge, outliers too, so it never fires there; this counts inliers).
    std::size_t min_inliers_to_continue = 10;
    std::size_t min_inliers = 3;            ///< fewer final inliers: PoseFailure::TooFewInliers
    /// A round stops when the step's norm (metres and radians together) falls below this;
    /// 0 always runs `iterations_per_round` iterations.
    double convergence_step = 1e-10;
    int max_damping_trials = 10;            ///< LM retries with a larger damping per iteration (g2o: 10)
    double initial_damping_tau = 1e-5;      ///< lambda_0 = tau * max diag(H) (g2o's default tau)
    /// Smallest eigenvalue / largest of the Jacobi-scaled final H below which the geometry is
    /// degenerate (all points identical or collinear): PoseFailure::SingularSystem.
    double min_reciprocal_condition = 1e-10;
    /// Bounds on one solve's result: ||t|| and the rotation angle. The defaults allow 30 m/s at
    /// 10 Hz over a frame gap of 10 (30 m) with margin, and 90 degrees of rotation.
    double max_translation_m = 50.0;
    double max_rotation_rad = 0.5 * std::numbers::pi;
    /// Largest PoseEstimate::translation_sigma_m (metres, the weakest direction at 1 px of noise)
    /// a solve may return: above it the points do not pin the translation down and the solve fails
    /// with PoseFailure::TranslationUnobservable, so the caller goes on from its motion model and
    /// reports the frame instead of trusting a guess. On the shared KITTI drive and the simulated
    /// junction, parked, highway and static streets no frame exceeds 0.011 m (docs/pose.md); 0.05
    /// leaves a factor of 4.5. Infinity: never.
    double max_translation_sigma_m = 0.05;
    double min_moved_depth_m = 1e-3;        ///< a point moved closer than this (or behind) is an outlier

    /// @throws InvalidArgument naming the first bad setting.
    void validate() const {
        auto require = [](bool ok, const char* what) {
            if (!ok) throw InvalidArgument(std::string("PoseOptimizerConfig: ") + what);
        };
        require(chi2_stereo > 0 && chi2_mono > 0, "chi2 thresholds must be positive");
        require(huber_delta_stereo > 0 && huber_delta_mono > 0, "Huber widths must be positive");
        require(rounds >= 1 && iterations_per_round >= 1, "rounds and iterations_per_round must be >= 1");
        require(convergence_step >= 0 && max_damping_trials >= 1 && initial_damping_tau > 0,
                "convergence_step >= 0, max_damping_trials >= 1, initial_damping_tau > 0");
        require(min_reciprocal_condition >= 0 && min_reciprocal_condition < 1, "min_reciprocal_condition in [0, 1)");
        require(max_translation_m > 0 && max_rotation_rad > 0, "motion bounds must be positive");
        require(min_moved_depth_m >= 0 && std::isfinite(min_moved_depth_m), "min_moved_depth_m must be finite, >= 0");
        require(max_translation_sigma_m > 0, "max_translation_sigma_m must be positive (infinity: no bound)");
    }
};

/// What the last PoseOptimizer::solve did (diagnostics; not needed to use the result).
struct PoseOptimizerStats {
    std::size_t used_points = 0;       ///< points that entered the solve
    int rounds = 0;                    ///< rounds run
    int iterations = 0;                ///< LM iterations over all rounds
    int passes = 0;                    ///< passes over the points that built normal equations
    double reciprocal_condition = 0.0; ///< of the Jacobi-scaled final H (1 = perfectly conditioned)
    double translation_sigma_m = std::numeric_limits<double>::quiet_NaN();  ///< PoseEstimate::translation_sigma_m
};

/// Motion-only pose optimiser, ORB-SLAM2's PoseOptimization: stereo (u, v, u_R) residuals for
/// points with a finite right_u2, mono (u, v) otherwise, information 1/sigma^2 by octave, Huber
/// kernel, `rounds` rounds of at most `iterations_per_round` Levenberg-Marquardt iterations on the
/// 6x6 normal equations (LDLT); after every round the chi2 of every used point (outliers too) is
/// recomputed and points above the threshold are outliers for the next round; no Huber in the
/// last round. Reusable: scratch lives in the object, so a warmed-up solve allocates nothing.
/// @note The paper's Eq. (1)-(2); ORB-SLAM2 Optimizer::PoseOptimization; docs/pose.md.
class PoseOptimizer {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit PoseOptimizer(PoseOptimizerConfig config = {}) : config_(config), information_(config.scale_factor) {
        config_.validate();
    }

    [[nodiscard]] const PoseOptimizerConfig& config() const noexcept { return config_; }

    /// Estimates T_{t<-t-1} from the points with use[i] != 0, starting at `initial`. Points that
    /// are not usable (is_usable_for_pose) are skipped. On failure the estimate carries `initial`,
    /// ok = false and the reason. Allocates only while its scratch grows (std::bad_alloc).
    PoseEstimate solve(const StereoCamera& camera, std::span<const Correspondence> points,
                       std::span<const std::uint8_t> use, const RigidMotion& initial) {
        return solve(camera, points, use, initial, {});
    }

    /// As solve() above; when `start_inliers` is not empty (same size as `points`), only the used
    /// points with start_inliers[i] != 0 enter the first round (a RANSAC consensus set, say); the
    /// others come back once their chi2 falls below the threshold.
    PoseEstimate solve(const StereoCamera& camera, std::span<const Correspondence> points,
                       std::span<const std::uint8_t> use, const RigidMotion& initial,
                       std::span<const std::uint8_t> start_inliers);

    /// Solves, from `model`, only the used points `model` already explains (is_inlier_of with this
    /// optimiser's octave information and chi2 thresholds): the others cannot come back. The pose
    /// of one of two motions in view: RobustPoseSolver and LocalMapTracker solve the motion
    /// model's points so when the largest consensus contradicts the model.
    PoseEstimate solve_explained_by(const StereoCamera& camera, std::span<const Correspondence> points,
                                    std::span<const std::uint8_t> use, const RigidMotion& model) {
        if (use.size() != points.size()) return solve(camera, points, use, model);  // InvalidInput
        explained_.assign(points.size(), 0);
        for (std::size_t i = 0; i < points.size(); ++i)
            explained_[i] = use[i] != 0 &&
                            is_inlier_of(camera, model, points[i], information_, config_.chi2_stereo, config_.chi2_mono);
        return solve(camera, points, explained_, model);
    }

    /// Inlier flag of every input point of the last solve (1 inlier, 0 outlier or unused; all 0
    /// after a failure).
    [[nodiscard]] std::span<const std::uint8_t> inliers() const noexcept { return inlier_flags_; }
    /// chi2 of every input point at the returned pose of the last solve (NaN for unused points).
    [[nodiscard]] std::span<const double> chi2() const noexcept { return point_chi2_; }
    /// Diagnostics of the last solve.
    [[nodiscard]] const PoseOptimizerStats& last_stats() const noexcept { return stats_; }

private:
    enum class RoundResult { Ok, NonFinite, NoActivePoints };

    PoseEstimate fail(PoseFailure reason, const RigidMotion& initial) noexcept {
        std::fill(inlier_flags_.begin(), inlier_flags_.end(), std::uint8_t{0});
        PoseEstimate e;
        e.motion = initial;
        e.failure = reason;
        return e;
    }

    detail::PoseNormalEquations accumulate(const StereoCamera& camera, const RigidMotion& motion, bool huber) noexcept {
        ++stats_.passes;
        return huber ? detail::accumulate_pose_normal_equations<true>(points_, camera, motion, config_.min_moved_depth_m)
                     : detail::accumulate_pose_normal_equations<false>(points_, camera, motion,
                                                                       config_.min_moved_depth_m);
    }

    RoundResult run_round(const StereoCamera& camera, RigidMotion& motion, bool huber) noexcept;

    PoseOptimizerConfig config_;
    OctaveInformation information_;
    detail::PosePoints points_;
    std::vector<std::uint32_t> source_index_;  // used point -> input index
    std::vector<double> round_chi2_;           // per used point
    std::vector<std::uint8_t> inlier_flags_;   // per input point
    std::vector<double> point_chi2_;           // per input point
    std::vector<std::uint8_t> explained_;      // per input point: solve_explained_by's mask
    Eigen::Matrix<double, 6, 6> final_h_ = Eigen::Matrix<double, 6, 6>::Zero();
    PoseOptimizerStats stats_;
};

inline PoseOptimizer::RoundResult PoseOptimizer::run_round(const StereoCamera& camera, RigidMotion& motion,
                                                           bool huber) noexcept {
    detail::PoseNormalEquations current = accumulate(camera, motion, huber);
    final_h_ = current.h;
    if (!std::isfinite(current.cost) || !current.h.allFinite() || !current.g.allFinite()) return RoundResult::NonFinite;
    const double max_diag = current.h.diagonal().maxCoeff();
    if (!(max_diag > 0.0)) return RoundResult::NoActivePoints;
    double lambda = config_.initial_damping_tau * max_diag;
    double nu = 2.0;
    using Matrix6 = Eigen::Matrix<double, 6, 6>;
    for (int iteration = 0; iteration < config_.iterations_per_round; ++iteration) {
        ++stats_.iterations;
        bool accepted = false;
        for (int trial = 0; trial < config_.max_damping_trials; ++trial) {
            Matrix6 damped = current.h;
            damped.diagonal().array() += lambda;
            const Eigen::LDLT<Matrix6> ldlt(damped);
            const Twist delta = -ldlt.solve(current.g);
            if (ldlt.info() != Eigen::Success || !delta.allFinite()) {
                lambda *= nu;
                nu *= 2.0;
                continue;
            }
            if (delta.norm() < config_.convergence_step) return RoundResult::Ok;  // converged
            const RigidMotion candidate = left_perturbed(delta, motion);
            const detail::PoseNormalEquations next = accumulate(camera, candidate, huber);
            const double actual = current.cost - next.cost;
            // Allow a rise at the level of rounding, so a converged solve does not spin on retries.
            const bool better = std::isfinite(next.cost) && next.h.allFinite() && next.g.allFinite() &&
                                actual >= -1e-12 * std::max(current.cost, 1e-300);
            if (better) {
                const double predicted = delta.dot(lambda * delta - current.g);
                const double ratio = predicted > 0.0 ? actual / predicted : 0.0;
                lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3));
                nu = 2.0;
                motion = candidate;
                current = next;
                final_h_ = current.h;
                accepted = true;
                break;
            }
            lambda *= nu;
            nu *= 2.0;
        }
        if (!accepted) break;  // no damping lowers the cost: converged as far as LM can tell (g2o stops too)
    }
    return RoundResult::Ok;
}

inline PoseEstimate PoseOptimizer::solve(const StereoCamera& camera, std::span<const Correspondence> points,
                                         std::span<const std::uint8_t> use, const RigidMotion& initial,
                                         std::span<const std::uint8_t> start_inliers) {
    stats_ = {};
    inlier_flags_.assign(points.size(), 0);
    point_chi2_.assign(points.size(), std::numeric_limits<double>::quiet_NaN());
    if (use.size() != points.size() || (!start_inliers.empty() && start_inliers.size() != points.size()) ||
        !camera.is_valid() || !initial.is_valid(1e-5))
        return fail(PoseFailure::InvalidInput, initial);

    // Gather the used points, structure-of-arrays.
    std::size_t n = 0;
    for (std::size_t i = 0; i < points.size(); ++i) n += use[i] != 0 && is_usable_for_pose(points[i]);
    if (n < 3) return fail(PoseFailure::TooFewPoints, initial);
    points_.resize(n);
    source_index_.resize(n);
    round_chi2_.resize(n);
    std::size_t k = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Correspondence& c = points[i];
        if (use[i] == 0 || !is_usable_for_pose(c)) continue;
        const bool stereo = points_.set(k, camera, c, information_(c.octave), config_.chi2_stereo, config_.chi2_mono);
        points_.huber_delta[k] = stereo ? config_.huber_delta_stereo : config_.huber_delta_mono;
        points_.active[k] = start_inliers.empty() || start_inliers[i] != 0 ? 1.0 : 0.0;
        source_index_[k] = static_cast<std::uint32_t>(i);
        ++k;
    }
    stats_.used_points = n;

    RigidMotion motion = initial;
    std::size_t inliers = 0;
    for (int round = 0; round < config_.rounds; ++round) {
        std::size_t active = 0;
        for (std::size_t j = 0; j < n; ++j) active += points_.active[j] != 0.0;
        if (active < 3) break;  // only reachable with a small start set or min_inliers_to_continue < 3
        if (config_.restart_each_round) motion = initial;
        const bool huber = round + 1 < config_.rounds || config_.huber_in_last_round;
        const RoundResult result = run_round(camera, motion, huber);
        ++stats_.rounds;
        if (result == RoundResult::NonFinite || !motion.rotation.allFinite() || !motion.translation.allFinite())
            return fail(PoseFailure::NonFinite, initial);
        if (result == RoundResult::NoActivePoints) return fail(PoseFailure::SingularSystem, initial);
        detail::pose_point_chi2(points_, camera, motion, config_.min_moved_depth_m, round_chi2_.data());
        inliers = 0;
        for (std::size_t j = 0; j < n; ++j) {
            const bool inlier = round_chi2_[j] <= points_.chi2_threshold[j];
            points_.active[j] = inlier ? 1.0 : 0.0;
            inliers += inlier;
        }
        if (inliers < config_.min_inliers_to_continue) break;
    }
    if (stats_.rounds == 0) return fail(PoseFailure::TooFewInliers, initial);

    for (std::size_t j = 0; j < n; ++j) point_chi2_[source_index_[j]] = round_chi2_[j];
    if (inliers < config_.min_inliers) return fail(PoseFailure::TooFewInliers, initial);

    // Degenerate geometry: the final H (Jacobi-scaled so units do not matter) is near singular.
    const Eigen::Matrix<double, 6, 1> diag = final_h_.diagonal();
    if (!(diag.minCoeff() > 0.0)) return fail(PoseFailure::SingularSystem, initial);
    const Eigen::Matrix<double, 6, 1> scale = diag.cwiseSqrt().cwiseInverse();
    const Eigen::Matrix<double, 6, 6> scaled = scale.asDiagonal() * final_h_ * scale.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(scaled, Eigen::EigenvaluesOnly);
    const double rcond = eigen.info() == Eigen::Success ? eigen.eigenvalues()(0) / eigen.eigenvalues()(5) : 0.0;
    stats_.reciprocal_condition = std::isfinite(rcond) ? rcond : 0.0;
    if (!(stats_.reciprocal_condition >= config_.min_reciprocal_condition))
        return fail(PoseFailure::SingularSystem, initial);

    // How well the inliers constrain the translation: the weakest direction of the translation
    // block of H^-1 (twist order: translation first).
    {
        const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(final_h_);
        const Eigen::Matrix<double, 6, 6> covariance = ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> t(covariance.topLeftCorner<3, 3>(), Eigen::EigenvaluesOnly);
        const double largest = t.info() == Eigen::Success ? t.eigenvalues()(2) : std::numeric_limits<double>::infinity();
        stats_.translation_sigma_m = std::isfinite(largest) ? std::sqrt(std::max(largest, 0.0))
                                                            : std::numeric_limits<double>::infinity();
    }

    if (!(stats_.translation_sigma_m <= config_.max_translation_sigma_m)) {
        PoseEstimate e = fail(PoseFailure::TranslationUnobservable, initial);
        e.translation_sigma_m = stats_.translation_sigma_m;  // what the caller reports
        return e;
    }

    if (!motion.is_valid(1e-6)) return fail(PoseFailure::NonFinite, initial);
    if (motion.translation.norm() > config_.max_translation_m || motion.rotation_angle_rad() > config_.max_rotation_rad)
        return fail(PoseFailure::Implausible, initial);

    PoseEstimate e;
    e.motion = motion;
    e.ok = true;
    e.inliers = inliers;
    double sum = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
        if (points_.active[j] == 0.0) continue;
        inlier_flags_[source_index_[j]] = 1;
        sum += round_chi2_[j];
    }
    e.mean_chi2 = sum / static_cast<double>(inliers);
    e.translation_sigma_m = stats_.translation_sigma_m;
    return e;
}

}  // namespace mlpslam
