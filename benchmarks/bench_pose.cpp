// Latency of the pose solver on synthetic scenes (tests/pose_scene.hpp) with a KITTI camera.
//
// BM_PoseOptimizer_1000Stereo_Forced40: PoseOptimizer, 1,000 stereo points, 1 px noise, prior
//   0.2 m / 1 deg off, convergence_step = 0 so every round runs all 10 iterations (4 x 10).
// BM_PoseOptimizer_1000Stereo_Default: the same with the default early stop of a converged round.
// BM_Baseline_DenseEigenGaussNewton40: the baseline the optimiser is compared with, a
//   straightforward Gauss-Newton over the same points: per point the 3x6 analytic Jacobian of
//   residuals.hpp, H += J^T Omega J with Eigen dense products, LDLT, 40 iterations, no kernel.
// BM_P3pRansac_1000_30pctOutliers: P3pRansac::run alone (sampling, Lambda Twist, scoring).
// BM_RobustPoseSolver_Ransac_1000_30pctOutliers: the whole fallback path (prior solve from
//   identity, RANSAC, refinement), RANSAC forced by min_prior_inlier_fraction = 1.
// BM_Baseline_ResidualPass_1000: one pass of residual evaluation (stereo/mono_residual without
//   Jacobian) over the same 1,000 points: RANSAC costs are also reported in these passes.
// BM_RobustPoseSolver_RefusedMover_400: a bus crossing ahead with 250 of the 400 points
//   (tests/pose_scene.hpp two_motion_street, the test's street): the solve given the measured
//   motion model, which refuses the bus's consensus and solves the model's points again, against
//   the same solve without the model (the 4-argument solve, which takes the bus): what a refused
//   frame costs beyond an ordinary one.
// Each benchmark's counter `x_baseline` is its time divided by its baseline's, both measured in
// this program (the baseline is timed again inside the benchmark, median of 5).

#include "../tests/pose_scene.hpp"

#include <benchmark/benchmark.h>
#include <mlpslam/pose.hpp>
#include <mlpslam/statistics.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

namespace {

using namespace mlpslam;
using mlpslam::test::make_pose_scene;
using mlpslam::test::PoseScene;

struct Setup {
    PoseScene scene;
    std::vector<std::uint8_t> use;
    RigidMotion prior;
};

Setup make_setup(double stereo_fraction, double outlier_fraction) {
    Rng rng(42);
    Setup s{make_pose_scene(rng, {.points = 1000, .stereo_fraction = stereo_fraction, .noise_px = 1.0,
                                  .outlier_fraction = outlier_fraction}),
            {}, {}};
    s.use.assign(s.scene.points.size(), 1);
    Twist d;
    d << 0.2, 0.0, 0.0, 0.0, 1.0 * 3.14159265358979 / 180.0, 0.0;
    s.prior = left_perturbed(d, s.scene.truth);
    return s;
}

// Straightforward dense Gauss-Newton: the baseline of the optimiser.
RigidMotion dense_gauss_newton(const Setup& s, int iterations) {
    const StereoCamera& cam = s.scene.camera;
    const OctaveInformation info(1.2);
    RigidMotion t = s.prior;
    for (int it = 0; it < iterations; ++it) {
        Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
        for (const Correspondence& c : s.scene.points) {
            Eigen::Vector3d r;
            StereoJacobian j;
            if (!stereo_residual(cam, t, c, r, &j)) continue;
            const double w = info(c.octave);
            h.noalias() += w * j.transpose() * j;
            g.noalias() += w * j.transpose() * r;
        }
        const Twist delta = -h.ldlt().solve(g);
        t = left_perturbed(delta, t);
    }
    return t;
}

// One pass of residual evaluation: the baseline of RANSAC.
double residual_pass(const Setup& s) {
    const StereoCamera& cam = s.scene.camera;
    double sum = 0.0;
    for (const Correspondence& c : s.scene.points) {
        if (is_stereo_for_pose(c)) {
            Eigen::Vector3d r;
            if (stereo_residual(cam, s.scene.truth, c, r)) sum += r.squaredNorm();
        } else {
            Eigen::Vector2d r;
            if (mono_residual(cam, s.scene.truth, c, r)) sum += r.squaredNorm();
        }
    }
    return sum;
}

template <class F>
double median_seconds(F&& f, int repeats) {
    std::vector<double> t;
    for (int k = 0; k < 5; ++k) {
        const auto a = std::chrono::steady_clock::now();
        for (int r = 0; r < repeats; ++r) f();
        const auto b = std::chrono::steady_clock::now();
        t.push_back(std::chrono::duration<double>(b - a).count() / repeats);
    }
    return mlpslam::upper_median_in_place(std::span<double>(t));
}

template <class F>
double timed_loop(benchmark::State& state, F&& f) {
    const auto a = std::chrono::steady_clock::now();
    for (auto _ : state) f();
    const auto b = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(b - a).count() / static_cast<double>(state.iterations());
}

void optimizer_bench(benchmark::State& state, double convergence_step) {
    const Setup s = make_setup(1.0, 0.0);
    PoseOptimizerConfig config;
    config.convergence_step = convergence_step;
    PoseOptimizer solver(config);
    const double seconds = timed_loop(state, [&] {
        PoseEstimate e = solver.solve(s.scene.camera, s.scene.points, s.use, s.prior);
        benchmark::DoNotOptimize(e);
    });
    const double baseline = median_seconds([&] { benchmark::DoNotOptimize(dense_gauss_newton(s, 40)); }, 5);
    state.counters["passes"] = solver.last_stats().passes;
    state.counters["iterations"] = solver.last_stats().iterations;
    state.counters["ns_per_point_pass"] = seconds * 1e9 / (1000.0 * solver.last_stats().passes);
    state.counters["x_baseline"] = seconds / baseline;
    state.SetLabel("x_baseline = time / dense Eigen Gauss-Newton (40 it, analytic J)");
}

void BM_PoseOptimizer_1000Stereo_Forced40(benchmark::State& state) { optimizer_bench(state, 0.0); }
void BM_PoseOptimizer_1000Stereo_Default(benchmark::State& state) { optimizer_bench(state, 1e-10); }

void BM_Baseline_DenseEigenGaussNewton40(benchmark::State& state) {
    const Setup s = make_setup(1.0, 0.0);
    for (auto _ : state) benchmark::DoNotOptimize(dense_gauss_newton(s, 40));
}

void BM_P3pRansac_1000_30pctOutliers(benchmark::State& state) {
    const Setup s = make_setup(0.7, 0.3);
    P3pRansac ransac;
    P3pRansacResult last;
    const double seconds = timed_loop(state, [&] {
        last = ransac.run(s.scene.camera, s.scene.points, s.use);
        benchmark::DoNotOptimize(last);
    });
    const double pass = median_seconds([&] { benchmark::DoNotOptimize(residual_pass(s)); }, 50);
    state.counters["iterations"] = static_cast<double>(last.iterations);
    state.counters["inliers"] = static_cast<double>(last.inliers);
    state.counters["x_baseline"] = seconds / pass;
    state.SetLabel("x_baseline = time / one residual pass over the 1000 points");
}

void BM_RobustPoseSolver_Ransac_1000_30pctOutliers(benchmark::State& state) {
    const Setup s = make_setup(0.7, 0.3);
    RobustPoseSolverConfig config;
    config.min_prior_inlier_fraction = 1.0;
    RobustPoseSolver solver(config);
    const double seconds = timed_loop(state, [&] {
        PoseEstimate e = solver.solve(s.scene.camera, s.scene.points, s.use, RigidMotion::identity());
        benchmark::DoNotOptimize(e);
    });
    const double pass = median_seconds([&] { benchmark::DoNotOptimize(residual_pass(s)); }, 50);
    state.counters["x_baseline"] = seconds / pass;
    state.SetLabel("x_baseline = time / one residual pass over the 1000 points");
}

void BM_RobustPoseSolver_RefusedMover_400(benchmark::State& state) {
    Rng rng(2024);
    const StereoCamera cam = PoseScene{}.camera;
    const RigidMotion ego{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, -1.0)};
    const std::vector<Correspondence> points = mlpslam::test::two_motion_street(rng, cam, ego, 150, 250, {0.4, 0.0, 0.0});
    const std::vector<std::uint8_t> use(points.size(), 1);
    RobustPoseSolver solver;
    const double seconds = timed_loop(state, [&] {
        PoseEstimate e = solver.solve(cam, points, use, ego, &ego);
        benchmark::DoNotOptimize(e);
    });
    state.counters["refused"] = solver.last_report().contradicted_motion_model ? 1 : 0;
    const double without = median_seconds([&] { benchmark::DoNotOptimize(solver.solve(cam, points, use, ego)); }, 50);
    state.counters["x_baseline"] = seconds / without;
    state.SetLabel("x_baseline = time / the same solve without the motion model (which takes the bus)");
}

void BM_Baseline_ResidualPass_1000(benchmark::State& state) {
    const Setup s = make_setup(0.7, 0.3);
    for (auto _ : state) benchmark::DoNotOptimize(residual_pass(s));
}

}  // namespace

BENCHMARK(BM_PoseOptimizer_1000Stereo_Forced40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PoseOptimizer_1000Stereo_Default)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Baseline_DenseEigenGaussNewton40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_P3pRansac_1000_30pctOutliers)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustPoseSolver_Ransac_1000_30pctOutliers)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustPoseSolver_RefusedMover_400)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Baseline_ResidualPass_1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
