// The local-map VO with two threads against one, in the same program (issue 21's ratios): the
// shared KITTI raw drive in mode full (the shipped model, Ceres local BA), run with threads = 1
// (extraction of the two images one after the other, local BA inline) and threads = 2 (the right
// image on a second thread, local BA on a BundleThread), the two alternating run by run.
//   BM_ThreadsLive   frames handed over at the camera's 10 Hz (RunOptions::rate_hz), as a live
//                    system gets them: the latency a user sees.
//   BM_ThreadsBatch  as fast as it goes: the wall time of an offline run.
// Counters (each iteration = one run of each, medians over the iterations):
//   x_sync_latency   threads-2 latency median / threads-1 tracking-step median (the target: <= 0.6)
//   p90_over_median  threads-2 latency p90 / its median (<= 1.35: no local BA in the tracking path)
//   x_sync_wall      threads-2 wall time / threads-1 wall time (<= 0.75, batch)
//   x_sync_ate       threads-2 ATE / threads-1 ATE (the threads-1 ATE is the same every run)
//   sync_latency_p90_ms, latency_ms, sync_step_ms, ba_ms (threads-2 solve per keyframe),
//   interrupted (threads-2 local BAs cut short by a new keyframe, per run)
// The manual time is the threads-2 run's wall time. A missing drive makes the benchmark report an
// error naming the path.

#include <mlpslam/ceres/local_ba.hpp>
#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/vo/run.hpp>
#include <mlpslam/vo/sequence.hpp>
#include <mlpslam/vo/vo_run.hpp>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace mlpslam;
constexpr std::size_t kFrames = 60;

struct Setup {
    std::optional<vo::StereoSequence> sequence;
    MlpModel model;
    std::string error;
};

const Setup& setup() {
    static const Setup s = [] {
        Setup out;
        const fs::path date = fs::path(MLPSLAM_SHARED_DATA_DIR) / "kitti_raw" / "2011_09_26";
        try {
            out.sequence = vo::raw_sequence(date, "2011_09_26_drive_0001_sync", true);
            out.sequence->restrict_frames(0, kFrames);
            out.model = load_mlp(fs::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / "default.txt");
        } catch (const Error& e) {
            out.error = std::string("shared drive or model missing: ") + e.what();
        }
        return out;
    }();
    return s;
}

struct Measured {
    double latency_median = 0, latency_p90 = 0, step_median = 0, wall_s = 0, ate_m = 0, ba_ms = 0;
    std::size_t interrupted = 0;
};

Measured run(int threads, double rate_hz) {
    const Setup& s = setup();
    vo::VoRunConfig config;
    config.mode = FilterMode::Full;
    config.weights = s.model;
    config.threads = threads;
    vo::RunOptions options;
    options.rate_hz = rate_hz;
    const vo::VoRun r = vo::run_vo(*s.sequence, config, options, CeresLocalBundleAdjuster{});
    const auto times = r.run.module_times();
    Measured m;
    m.latency_median = times[static_cast<std::size_t>(vo::RunModule::Latency)].median_ms;
    m.latency_p90 = times[static_cast<std::size_t>(vo::RunModule::Latency)].p90_ms;
    m.step_median = times[static_cast<std::size_t>(vo::RunModule::Tracking)].median_ms;
    m.wall_s = r.run.wall_s;
    m.ate_m = evaluate_trajectory(s.sequence->ground_truth, r.run.poses, TrajectoryEvaluationOptions{}).ate_rmse_m;
    m.ba_ms = r.run.local_ba_per_keyframe().median_ms;
    m.interrupted = r.run.local_ba_interrupted();
    return m;
}

void compare(benchmark::State& state, double rate_hz) {
    if (!setup().error.empty()) {
        state.SkipWithError(setup().error.c_str());
        return;
    }
    std::vector<double> x_latency, p90_ratio, x_wall, x_ate, sync_p90, latency, step, ba, interrupted;
    bool threaded_first = false;
    for (auto _ : state) {
        Measured one, two;
        if (threaded_first) {
            two = run(2, rate_hz);
            one = run(1, rate_hz);
        } else {
            one = run(1, rate_hz);
            two = run(2, rate_hz);
        }
        threaded_first = !threaded_first;
        state.SetIterationTime(two.wall_s);
        x_latency.push_back(two.latency_median / one.step_median);
        p90_ratio.push_back(two.latency_p90 / two.latency_median);
        x_wall.push_back(two.wall_s / one.wall_s);
        x_ate.push_back(two.ate_m / one.ate_m);
        sync_p90.push_back(one.latency_p90);
        latency.push_back(two.latency_median);
        step.push_back(one.step_median);
        ba.push_back(two.ba_ms);
        interrupted.push_back(static_cast<double>(two.interrupted));
    }
    state.counters["x_sync_latency"] = median_of(x_latency);
    state.counters["p90_over_median"] = median_of(p90_ratio);
    state.counters["x_sync_wall"] = median_of(x_wall);
    state.counters["x_sync_ate"] = median_of(x_ate);
    state.counters["sync_latency_p90_ms"] = median_of(sync_p90);
    state.counters["latency_ms"] = median_of(latency);
    state.counters["sync_step_ms"] = median_of(step);
    state.counters["ba_ms"] = median_of(ba);
    state.counters["interrupted"] = median_of(interrupted);
    state.SetLabel("threads 2 against threads 1, alternating; counters: medians over the iterations");
}

void BM_ThreadsLive(benchmark::State& state) { compare(state, 10.0); }
void BM_ThreadsBatch(benchmark::State& state) { compare(state, 0.0); }

}  // namespace

BENCHMARK(BM_ThreadsLive)->UseManualTime()->Unit(benchmark::kSecond)->Iterations(4);
BENCHMARK(BM_ThreadsBatch)->UseManualTime()->Unit(benchmark::kSecond)->Iterations(4);

BENCHMARK_MAIN();
