#pragma once
/// @file ceres/local_ba.hpp
/// Over 300 lines: the two Ceres passes, their problem building and the write-back are one adjuster.
/// CeresLocalBundleAdjuster: windowed local bundle adjustment of a BundleProblem on Ceres Solver,
/// with ORB-SLAM2's LocalBundleAdjustment behaviour: stereo and mono reprojection residuals with
/// the pose solver's information and Huber widths, a first pass with Huber, observations with
/// chi2 above threshold or the point not in front of the camera dropped, a second pass without
/// Huber, the outlier flags from the final estimate. Needs the optional mlpslam::ceres target.
/// @note ORB-SLAM2 Optimizer::LocalBundleAdjustment (residuals, Huber, two passes); docs/local_ba.md.

#include <mlpslam/camera.hpp>
#include <mlpslam/ceres/bundle_check.hpp>
#include <mlpslam/ceres/local_ba_config.hpp>
#include <mlpslam/ceres/reprojection_cost.hpp>
#include <mlpslam/ceres/se3_manifold.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/map/bundle.hpp>
#include <mlpslam/pose/point_model.hpp>
#include <mlpslam/pose/residuals.hpp>

#include <ceres/loss_function.h>
#include <ceres/iteration_callback.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/types.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stop_token>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam {
namespace detail {

/// Ends a Ceres solve after the iteration in which a stop is requested (the estimate stays usable).
class StopRequestedCallback final : public ceres::IterationCallback {
public:
    explicit StopRequestedCallback(std::stop_token stop) : stop_(std::move(stop)) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
        return stop_.stop_requested() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
    }

private:
    std::stop_token stop_;
};

}  // namespace detail

/// Local bundle adjustment on Ceres (satisfies LocalBundleAdjuster). Poses are 12-double blocks
/// on LeftSe3Manifold (the pose solver's left twist), points 3-double blocks; keyframes with
/// keyframe_fixed != 0 are constant blocks; points are eliminated first (ParameterBlockOrdering
/// groups: points 0, poses 1). Deterministic: the blocks live in two contiguous arrays in index
/// order, so the same problem gives the same bytes. Reusable: the cost objects and blocks are
/// scratch members (Ceres itself allocates per call).
/// @note ORB-SLAM2 Optimizer.cc, LocalBundleAdjustment (5 + 10 iterations, chi2 7.815 / 5.991).
class CeresLocalBundleAdjuster {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit CeresLocalBundleAdjuster(CeresLocalBaConfig config = {})
        : config_(config),
          manifold_(std::make_unique<LeftSe3Manifold>()),
          huber_stereo_(std::make_unique<ceres::HuberLoss>(config.huber_delta_stereo)),
          huber_mono_(std::make_unique<ceres::HuberLoss>(config.huber_delta_mono)) {
        config_.validate();
    }

    [[nodiscard]] const CeresLocalBaConfig& config() const noexcept { return config_; }
    /// Diagnostics of the last adjust().
    [[nodiscard]] const CeresLocalBaReport& last_report() const noexcept { return report_; }

    /// Adjusts the free keyframes' poses and every observed point in place. ok = false, with
    /// nothing changed, for a problem without observations or without a free keyframe, when no
    /// observation has its point in front of its camera, when the first pass leaves no inlier, or
    /// when Ceres fails (NO_CONVERGENCE is a success: the iteration cap is ORB-SLAM2's).
    /// observation_inlier: from the final estimate; all 1 when !ok.
    /// @throws InvalidArgument for malformed input (check_bundle_problem), naming the entry.
    BundleResult adjust(BundleProblem& problem) { return adjust(problem, std::stop_token{}); }
    /// As adjust(problem), ending early once `stop` is requested (InterruptibleBundleAdjuster):
    /// the pass that runs ends after its current iteration and the second pass is skipped, as
    /// ORB-SLAM2's LocalBundleAdjustment does on mbAbortBA; the outlier flags and the write-back
    /// come from the estimate reached. BundleResult::interrupted says so.
    BundleResult adjust(BundleProblem& problem, std::stop_token stop);

private:
    using Clock = std::chrono::steady_clock;

    struct Check {
        double chi2 = 0;
        bool in_front = false;
    };

    double* pose_block(std::size_t k) noexcept { return pose_blocks_.data() + detail::kPoseBlockSize * k; }
    double* point_block(std::size_t p) noexcept { return point_blocks_.data() + detail::kPointBlockSize * p; }

    [[nodiscard]] double threshold(const BundleObservation& o) const noexcept {
        return o.is_stereo() ? config_.chi2_stereo : config_.chi2_mono;
    }
    [[nodiscard]] double huber(const BundleObservation& o, double chi2) const noexcept {
        const double d = o.is_stereo() ? config_.huber_delta_stereo : config_.huber_delta_mono;
        return chi2 <= d * d ? chi2 : 2.0 * d * std::sqrt(chi2) - d * d;
    }

    Check check(const BundleProblem& problem, std::size_t i) noexcept;
    double robust_cost(const BundleProblem& problem, std::span<const std::uint8_t> use) noexcept;
    bool run_pass(const BundleProblem& problem, std::span<const std::uint8_t> use, bool huber, int iterations,
                  const std::stop_token& stop, CeresBaPassReport& report);

    CeresLocalBaConfig config_;
    std::unique_ptr<LeftSe3Manifold> manifold_;
    std::unique_ptr<ceres::HuberLoss> huber_stereo_;
    std::unique_ptr<ceres::HuberLoss> huber_mono_;
    CeresLocalBaReport report_;
    std::vector<double> pose_blocks_;
    std::vector<double> point_blocks_;
    std::vector<double> information_;       // per observation
    std::vector<std::uint32_t> cost_index_;  // observation -> index into the stereo or mono costs
    std::vector<StereoReprojectionCost> stereo_costs_;
    std::vector<StereoHalfCost<0>> stereo_uv_costs_;
    std::vector<StereoHalfCost<1>> stereo_right_costs_;
    std::vector<JointHuberLoss> stereo_half_losses_;  // 2 per stereo observation: (u, v), then (u_R, 0)
    std::vector<MonoReprojectionCost> mono_costs_;
    std::vector<std::uint8_t> first_pass_;   // per observation
    std::vector<std::uint8_t> second_pass_;  // per observation
    std::vector<std::uint8_t> keyframe_used_;
    std::vector<std::uint8_t> point_used_;
};

static_assert(InterruptibleBundleAdjuster<CeresLocalBundleAdjuster>);

inline CeresLocalBundleAdjuster::Check CeresLocalBundleAdjuster::check(const BundleProblem& problem,
                                                                       std::size_t i) noexcept {
    const BundleObservation& o = problem.observations[i];
    const RigidMotion pose = pose_from_block(pose_block(o.keyframe));
    const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(point_block(o.point));
    Check c;
    if (!((pose * x).z() >= config_.min_depth_m)) return c;
    bool ok;
    if (o.is_stereo()) {
        Eigen::Vector3d r;
        ok = stereo_residual(problem.camera, pose, x, o.u, o.v, o.right_u, r);
        if (ok) c.chi2 = information_[i] * r.squaredNorm();
    } else {
        Eigen::Vector2d r;
        ok = mono_residual(problem.camera, pose, x, o.u, o.v, r);
        if (ok) c.chi2 = information_[i] * r.squaredNorm();
    }
    c.in_front = ok && std::isfinite(c.chi2);
    return c;
}

inline double CeresLocalBundleAdjuster::robust_cost(const BundleProblem& problem,
                                                    std::span<const std::uint8_t> use) noexcept {
    double sum = 0;
    for (std::size_t i = 0; i < use.size(); ++i) {
        if (use[i] == 0) continue;
        const Check c = check(problem, i);
        if (c.in_front) sum += huber(problem.observations[i], c.chi2);
    }
    return 0.5 * sum;
}

inline bool CeresLocalBundleAdjuster::run_pass(const BundleProblem& problem, std::span<const std::uint8_t> use,
                                               bool huber, int iterations, const std::stop_token& stop,
                                               CeresBaPassReport& report) {
    const auto start = Clock::now();
    report.ran = true;
    const std::size_t keyframes = problem.keyframe_poses.size();
    const std::size_t points = problem.points_world.size();
    keyframe_used_.assign(keyframes, 0);
    point_used_.assign(points, 0);
    for (std::size_t i = 0; i < use.size(); ++i) {
        if (use[i] == 0) continue;
        keyframe_used_[problem.observations[i].keyframe] = 1;
        point_used_[problem.observations[i].point] = 1;
        ++report.observations;
    }

    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem solver_problem(problem_options);
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (std::size_t p = 0; p < points; ++p) {
        if (point_used_[p] == 0) continue;
        solver_problem.AddParameterBlock(point_block(p), detail::kPointBlockSize);
        ordering->AddElementToGroup(point_block(p), 0);
    }
    for (std::size_t k = 0; k < keyframes; ++k) {
        if (keyframe_used_[k] == 0) continue;
        solver_problem.AddParameterBlock(pose_block(k), detail::kPoseBlockSize, manifold_.get());
        if (problem.keyframe_fixed[k] != 0) solver_problem.SetParameterBlockConstant(pose_block(k));
        ordering->AddElementToGroup(pose_block(k), 1);
    }
    for (std::size_t i = 0; i < use.size(); ++i) {
        if (use[i] == 0) continue;
        const BundleObservation& o = problem.observations[i];
        const std::size_t c = cost_index_[i];
        if (o.is_stereo() && config_.split_stereo_residuals) {
            solver_problem.AddResidualBlock(&stereo_uv_costs_[c], huber ? &stereo_half_losses_[2 * c] : nullptr,
                                            pose_block(o.keyframe), point_block(o.point));
            solver_problem.AddResidualBlock(&stereo_right_costs_[c], huber ? &stereo_half_losses_[2 * c + 1] : nullptr,
                                            pose_block(o.keyframe), point_block(o.point));
        } else if (o.is_stereo())
            solver_problem.AddResidualBlock(&stereo_costs_[c], huber ? huber_stereo_.get() : nullptr,
                                            pose_block(o.keyframe), point_block(o.point));
        else
            solver_problem.AddResidualBlock(&mono_costs_[cost_index_[i]], huber ? huber_mono_.get() : nullptr,
                                            pose_block(o.keyframe), point_block(o.point));
    }

    ceres::Solver::Options options;
    options.linear_solver_type = config_.linear_solver;
    if (config_.linear_solver == ceres::ITERATIVE_SCHUR) options.preconditioner_type = ceres::SCHUR_JACOBI;
    options.linear_solver_ordering = ordering;
    options.max_num_iterations = iterations;
    options.initial_trust_region_radius = config_.initial_trust_region_radius;
    options.num_threads = config_.num_threads;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    detail::StopRequestedCallback stop_callback(stop);
    if (stop.stop_possible()) options.callbacks.push_back(&stop_callback);
    ceres::Solver::Summary summary;
    ceres::Solve(options, &solver_problem, &summary);

    report.termination = summary.termination_type;
    report.iterations = static_cast<std::size_t>(summary.num_successful_steps + summary.num_unsuccessful_steps);
    report.initial_cost = summary.initial_cost;
    report.final_cost = summary.final_cost;
    report.message = summary.message;
    report.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!summary.IsSolutionUsable()) return false;
    return std::all_of(pose_blocks_.begin(), pose_blocks_.end(), [](double v) { return std::isfinite(v); }) &&
           std::all_of(point_blocks_.begin(), point_blocks_.end(), [](double v) { return std::isfinite(v); });
}

inline BundleResult CeresLocalBundleAdjuster::adjust(BundleProblem& problem, std::stop_token stop) {
    const auto start = Clock::now();
    report_ = {};
    BundleResult result;
    const std::size_t n = problem.observations.size();
    const auto finish = [&](const char* failure) {
        result.ok = failure == nullptr;
        if (failure != nullptr) {
            result.failure = failure;
            result.observation_inlier.assign(n, 1);
        }
        result.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
        return result;
    };
    if (n == 0) return finish("bundle adjustment: the problem has no observations");
    check_bundle_problem(problem);
    if (std::all_of(problem.keyframe_fixed.begin(), problem.keyframe_fixed.end(), [](std::uint8_t f) { return f != 0; }))
        return finish("bundle adjustment: every keyframe is fixed (no free keyframe)");

    // Blocks, information and the cost objects (grown only: Ceres' cost functions cannot move).
    const std::size_t keyframes = problem.keyframe_poses.size();
    const std::size_t points = problem.points_world.size();
    pose_blocks_.resize(detail::kPoseBlockSize * keyframes);
    point_blocks_.resize(detail::kPointBlockSize * points);
    for (std::size_t k = 0; k < keyframes; ++k) pose_to_block(problem.keyframe_poses[k], pose_block(k));
    for (std::size_t p = 0; p < points; ++p) std::copy_n(problem.points_world[p].data(), 3, point_block(p));
    const OctaveInformation octave_information(problem.scale_factor);
    information_.resize(n);
    cost_index_.resize(n);
    std::size_t stereo = 0, mono = 0;
    for (std::size_t i = 0; i < n; ++i) cost_index_[i] = static_cast<std::uint32_t>(
                                            problem.observations[i].is_stereo() ? stereo++ : mono++);
    if (config_.split_stereo_residuals && stereo_uv_costs_.size() < stereo) {
        stereo_uv_costs_ = std::vector<StereoHalfCost<0>>(stereo);
        stereo_right_costs_ = std::vector<StereoHalfCost<1>>(stereo);
        stereo_half_losses_ = std::vector<JointHuberLoss>(2 * stereo);
    }
    if (!config_.split_stereo_residuals && stereo_costs_.size() < stereo)
        stereo_costs_ = std::vector<StereoReprojectionCost>(stereo);
    if (mono_costs_.size() < mono) mono_costs_ = std::vector<MonoReprojectionCost>(mono);
    for (std::size_t i = 0; i < n; ++i) {
        const BundleObservation& o = problem.observations[i];
        information_[i] = octave_information(o.octave);
        const double sqrt_information = std::sqrt(information_[i]);
        const std::size_t c = cost_index_[i];
        if (o.is_stereo() && config_.split_stereo_residuals) {
            stereo_uv_costs_[c].set(problem.camera, o.u, o.v, o.right_u, sqrt_information);
            stereo_right_costs_[c].set(problem.camera, o.u, o.v, o.right_u, sqrt_information);
            stereo_half_losses_[2 * c].set(stereo_uv_costs_[c].chi2_slot(), config_.huber_delta_stereo);
            stereo_half_losses_[2 * c + 1].set(stereo_right_costs_[c].chi2_slot(), config_.huber_delta_stereo);
        } else if (o.is_stereo())
            stereo_costs_[c].set(problem.camera, o.u, o.v, o.right_u, sqrt_information);
        else
            mono_costs_[c].set(problem.camera, o.u, o.v, 0.0, sqrt_information);
    }

    // Pass 1: every observation whose point is in front of its camera, with Huber.
    first_pass_.assign(n, 0);
    std::size_t first = 0;
    for (std::size_t i = 0; i < n; ++i) {
        first_pass_[i] = check(problem, i).in_front ? 1 : 0;
        first += first_pass_[i];
    }
    report_.behind_at_start = n - first;
    if (first == 0) return finish("bundle adjustment: no observation has its point in front of its camera");
    result.initial_cost = robust_cost(problem, first_pass_);
    if (!run_pass(problem, first_pass_, true, config_.first_pass_iterations, stop, report_.passes[0]))
        return finish("bundle adjustment: Ceres failed in the first pass");

    // Pass 2: without the observations above the chi2 threshold or behind the camera.
    second_pass_.assign(n, 0);
    std::size_t second = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (first_pass_[i] == 0) continue;
        const Check c = check(problem, i);
        second_pass_[i] = c.in_front && c.chi2 <= threshold(problem.observations[i]) ? 1 : 0;
        second += second_pass_[i];
    }
    report_.outliers_after_first_pass = first - second;
    result.interrupted = stop.stop_requested();
    if (config_.second_pass_iterations > 0 && !result.interrupted) {
        if (second == 0) return finish("bundle adjustment: every observation is an outlier after the first pass");
        if (!run_pass(problem, second_pass_, config_.huber_in_second_pass, config_.second_pass_iterations, stop,
                      report_.passes[1]))
            return finish("bundle adjustment: Ceres failed in the second pass");
    }

    // The outlier flags of every observation at the final estimate, then the write-back.
    result.observation_inlier.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Check c = check(problem, i);
        result.observation_inlier[i] = c.in_front && c.chi2 <= threshold(problem.observations[i]) ? 1 : 0;
        report_.final_outliers += result.observation_inlier[i] == 0;
    }
    result.final_cost = robust_cost(problem, first_pass_);
    result.iterations = report_.passes[0].iterations + report_.passes[1].iterations;
    if (report_.passes[1].ran && report_.passes[1].termination == ceres::USER_SUCCESS) result.interrupted = true;
    for (std::size_t k = 0; k < keyframes; ++k)
        if (problem.keyframe_fixed[k] == 0) problem.keyframe_poses[k] = pose_from_block(pose_block(k));
    for (std::size_t p = 0; p < points; ++p)
        problem.points_world[p] = Eigen::Map<const Eigen::Vector3d>(point_block(p));
    return finish(nullptr);
}

}  // namespace mlpslam
