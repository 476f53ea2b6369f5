// Latency of CeresLocalBundleAdjuster on a local-BA window the size of ORB-SLAM2's on KITTI:
// 10 keyframes along a street (3 fixed anchors), 1,500 points, 6,279 stereo and mono
// observations with 1 px noise (times 1.2^octave) and 5 % gross outliers, free poses 10 cm /
// 0.01 rad and points 10 cm off (tests/bundle_scene.hpp, seed 2026). One adjust = both passes
// (5 + 10 iterations at most), one thread.
//
// BM_LocalBa/SPARSE_SCHUR, /DENSE_SCHUR, /ITERATIVE_SCHUR: the three Schur solvers (points
// eliminated first), stereo residuals split into 2-row blocks (the default).
// BM_LocalBa/SPARSE_SCHUR_3row: SPARSE_SCHUR with split_stereo_residuals = false (one 3-row block
// per stereo observation, ceres::HuberLoss; Ceres' dynamic-size Schur eliminator). Counters: ms_per_adjust (median thread CPU time of one adjust), the problem's
// size, the iterations and outliers of the last adjust, and x_sparse_schur = this row's median /
// SPARSE_SCHUR's median, the latter timed again inside the same benchmark (median of 5), so the
// ratio is measured in this run even when the rows are run alone.
//
// BM_LocalBaDrive/5+10 and /5+5: SPARSE_SCHUR on a window the size of the local map's on the
// shared drive (16 keyframes, 6 of them fixed, 2,850 points; 9,132 observations here against
// the drive's 7,900 on average), with ORB-SLAM2's 5 + 10 iterations and with 5 + 5.
// x_5_10 = this row's median / the 5 + 10 median timed again in the same benchmark;
// translation_mm = the worst free keyframe's centre error after the adjust.

#include "../tests/bundle_scene.hpp"

// Ceres' headers bring glog; nothing here uses its macros.
#include <mlpslam/ceres/local_ba.hpp>
#include <mlpslam/statistics.hpp>

#include <benchmark/benchmark.h>

#include <ctime>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

using namespace mlpslam;

namespace {

test::BundleScene seeded_scene(std::uint64_t seed, const test::BundleSceneOptions& options) {
    Rng rng(seed);
    return test::make_bundle_scene(rng, options);
}

const test::BundleScene& scene() {
    static const test::BundleScene s = seeded_scene(
        2026, {.keyframes = 10, .fixed_keyframes = 3, .points = 1500, .observe_probability = 0.42, .outlier_fraction = 0.05});
    return s;
}

double thread_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Median thread CPU ms of one adjust of a fresh copy of `scene` with `config`, and its last result.
double median_adjust_ms(const test::BundleScene& scene, const CeresLocalBaConfig& config, int repeats,
                        BundleProblem* last = nullptr) {
    CeresLocalBundleAdjuster adjuster(config);
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
        BundleProblem p = scene.problem;
        const double a = thread_cpu_ms();
        BundleResult result = adjuster.adjust(p);
        t.push_back(thread_cpu_ms() - a);
        benchmark::DoNotOptimize(result);
        if (last != nullptr) *last = std::move(p);
    }
    return upper_median_in_place(std::span<double>(t));
}

void BM_LocalBa(benchmark::State& state, ceres::LinearSolverType solver, bool split = true) {
    CeresLocalBaConfig config;
    config.linear_solver = solver;
    config.split_stereo_residuals = split;
    CeresLocalBundleAdjuster adjuster(config);
    std::vector<double> ms;
    BundleResult last;
    for (auto _ : state) {
        state.PauseTiming();
        BundleProblem p = scene().problem;
        state.ResumeTiming();
        const double a = thread_cpu_ms();
        last = adjuster.adjust(p);
        ms.push_back(thread_cpu_ms() - a);
        benchmark::DoNotOptimize(p.points_world.data());
    }
    if (!last.ok) state.SkipWithError(last.failure.c_str());
    std::sort(ms.begin(), ms.end());
    const double median_ms = ms[ms.size() / 2];
    const double sparse_ms = median_adjust_ms(scene(), CeresLocalBaConfig{}, 5);  // the baseline row, timed again
    const test::BundleScene& s = scene();
    state.counters["ms_per_adjust"] = median_ms;
    state.counters["x_sparse_schur"] = median_ms / sparse_ms;
    state.counters["keyframes"] = static_cast<double>(s.problem.keyframe_poses.size());
    state.counters["points"] = static_cast<double>(s.problem.points_world.size());
    state.counters["observations"] = static_cast<double>(s.problem.observations.size());
    state.counters["iterations"] = static_cast<double>(last.iterations);
    state.counters["outliers"] = static_cast<double>(adjuster.last_report().final_outliers);
    state.SetLabel("ms_per_adjust: median thread CPU; x_sparse_schur: / SPARSE_SCHUR median in this run");
}

const test::BundleScene& drive_scene() {
    static const test::BundleScene s = seeded_scene(2027, {.keyframes = 16,
                                                            .fixed_keyframes = 6,
                                                            .points = 2850,
                                                            .keyframe_spacing_m = 2.0,
                                                            .observe_probability = 0.2,
                                                            .outlier_fraction = 0.05});
    return s;
}

void BM_LocalBaDrive(benchmark::State& state, int second_pass_iterations) {
    const test::BundleScene& s = drive_scene();
    CeresLocalBaConfig config;
    config.second_pass_iterations = second_pass_iterations;
    std::vector<double> ms;
    BundleProblem adjusted;  // the last iteration's result
    for (auto _ : state) ms.push_back(median_adjust_ms(s, config, 1, &adjusted));
    std::sort(ms.begin(), ms.end());
    const double median_ms = ms[ms.size() / 2];
    const double orb_slam2_ms = median_adjust_ms(s, CeresLocalBaConfig{}, 5);
    std::vector<RigidMotion> free_estimate, free_truth;
    for (std::size_t k = 0; k < s.true_poses.size(); ++k)
        if (s.problem.keyframe_fixed[k] == 0) free_estimate.push_back(adjusted.keyframe_poses[k]), free_truth.push_back(s.true_poses[k]);
    state.counters["ms_per_adjust"] = median_ms;
    state.counters["x_5_10"] = median_ms / orb_slam2_ms;
    state.counters["translation_mm"] = 1e3 * test::pose_errors(free_estimate, free_truth).translation_m;
    state.counters["keyframes"] = static_cast<double>(s.problem.keyframe_poses.size());
    state.counters["points"] = static_cast<double>(s.problem.points_world.size());
    state.counters["observations"] = static_cast<double>(s.problem.observations.size());
    state.SetLabel("ms_per_adjust: median thread CPU; x_5_10: / 5 + 10 iterations' median in this run");
}

}  // namespace

BENCHMARK_CAPTURE(BM_LocalBaDrive, 5+10, 10)->Unit(benchmark::kMillisecond)->Iterations(9);
BENCHMARK_CAPTURE(BM_LocalBaDrive, 5+5, 5)->Unit(benchmark::kMillisecond)->Iterations(9);
BENCHMARK_CAPTURE(BM_LocalBa, SPARSE_SCHUR, ceres::SPARSE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LocalBa, DENSE_SCHUR, ceres::DENSE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LocalBa, ITERATIVE_SCHUR, ceres::ITERATIVE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LocalBa, SPARSE_SCHUR_3row, ceres::SPARSE_SCHUR, false)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
