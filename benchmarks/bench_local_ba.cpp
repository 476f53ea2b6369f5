// Latency of CeresLocalBundleAdjuster on a local-BA window the size of ORB-SLAM2's on KITTI:
// 10 keyframes along a street (3 fixed anchors), 1,500 points, about 6,000 stereo and mono
// observations with 1 px noise (times 1.2^octave) and 5 % gross outliers, free poses 10 cm /
// 0.01 rad and points 10 cm off (tests/bundle_scene.hpp, seed 2026). One adjust = both passes
// (5 + 10 iterations at most), one thread.
//
// BM_LocalBa/SPARSE_SCHUR, /DENSE_SCHUR, /ITERATIVE_SCHUR: the three Schur solvers (points
// eliminated first). Counters: ms_per_adjust (median thread CPU time of one adjust), the problem's
// size, the iterations and outliers of the last adjust, and x_sparse_schur = this row's median /
// SPARSE_SCHUR's median, the latter timed again inside the same benchmark (median of 5), so the
// ratio is measured in this run even when the rows are run alone.

#include "../tests/bundle_scene.hpp"

// Ceres' headers bring glog; nothing here uses its macros.
#include <mlpslam/ceres/local_ba.hpp>

#include <benchmark/benchmark.h>

#include <ctime>
#include <algorithm>
#include <cstdint>
#include <vector>

using namespace mlpslam;

namespace {

const test::BundleScene& scene() {
    static const test::BundleScene s = [] {
        Rng rng(2026);
        test::BundleSceneOptions o;
        o.keyframes = 10;
        o.fixed_keyframes = 3;
        o.points = 1500;
        o.observe_probability = 0.5;
        o.outlier_fraction = 0.05;
        return test::make_bundle_scene(rng, o);
    }();
    return s;
}

double thread_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

// Median thread CPU ms of one adjust of a fresh copy of the scene, over `repeats` runs.
double median_adjust_ms(CeresLocalBundleAdjuster& adjuster, int repeats) {
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
        BundleProblem p = scene().problem;
        const double a = thread_cpu_ms();
        BundleResult result = adjuster.adjust(p);
        t.push_back(thread_cpu_ms() - a);
        benchmark::DoNotOptimize(result);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

void BM_LocalBa(benchmark::State& state, ceres::LinearSolverType solver) {
    CeresLocalBaConfig config;
    config.linear_solver = solver;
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
    CeresLocalBundleAdjuster sparse;  // the baseline row's solver, timed here again
    const double sparse_ms = median_adjust_ms(sparse, 5);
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

}  // namespace

BENCHMARK_CAPTURE(BM_LocalBa, SPARSE_SCHUR, ceres::SPARSE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LocalBa, DENSE_SCHUR, ceres::DENSE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LocalBa, ITERATIVE_SCHUR, ceres::ITERATIVE_SCHUR)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
