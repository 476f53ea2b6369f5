// Stereo ORB frontend per-stage latency on the first 20 stereo frames of the shared KITTI raw
// drive: extraction (both images), stereo matching, temporal matching (descriptor and predicted).
// Each benchmark reports the manual time of its stage (mean per frame) and a median_ms counter
// (median over every processed frame). BM_FrontendExtractionParallel times the extraction with
// the right image on a second thread (the default) against one after the other, frame by frame
// in the same run (x_sequential: median parallel / median sequential, wall time), and checks that
// both give the same keypoints.

#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/statistics.hpp>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
constexpr int kFrames = 20;

struct Drive {
    mlpslam::StereoCamera camera;
    std::vector<cv::Mat> left, right;
    std::string error;  // non-empty when the data could not be loaded
};


const Drive& drive() {
    static const Drive d = [] {
        Drive out;
        const fs::path date = fs::path(MLPSLAM_SHARED_DATA_DIR) / "kitti_raw" / "2011_09_26";
        const fs::path dir = date / "2011_09_26_drive_0001_sync";
        try {
            out.camera = mlpslam::kitti::read_raw_calibration(date).camera;
        } catch (const mlpslam::Error& e) {
            out.error = e.what();
            return out;
        }
        for (int i = 0; i < kFrames; ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "%010d.png", i);
            const fs::path l = dir / "image_00" / "data" / name, r = dir / "image_01" / "data" / name;
            out.left.push_back(cv::imread(l.string(), cv::IMREAD_GRAYSCALE));
            out.right.push_back(cv::imread(r.string(), cv::IMREAD_GRAYSCALE));
            if (out.left.back().empty() || out.right.back().empty()) {
                out.error = "cannot read the stereo pair " + l.string() + " / " + r.string();
                return out;
            }
        }
        return out;
    }();
    return d;
}

double median(std::vector<double> v) { return v.empty() ? 0.0 : mlpslam::median_of(std::move(v)); }

enum class Stage { Extraction, Stereo };

void run_process(benchmark::State& state, Stage stage) {
    const Drive& d = drive();
    if (!d.error.empty()) {
        state.SkipWithError(d.error.c_str());
        return;
    }
    mlpslam::opencv::StereoOrbFrontend frontend(d.camera);
    std::vector<double> times;
    double features = 0, stereo = 0;
    int i = 0;
    for (auto _ : state) {
        const auto f = frontend.process(d.left[static_cast<std::size_t>(i)], d.right[static_cast<std::size_t>(i)]);
        benchmark::DoNotOptimize(f.depth_m.data());
        const auto& t = frontend.last_timings();
        const double ms = stage == Stage::Extraction ? t.extraction_ms : t.stereo_ms;
        state.SetIterationTime(ms * 1e-3);
        times.push_back(ms);
        features += static_cast<double>(f.size());
        stereo += static_cast<double>(f.stereo_count());
        i = (i + 1) % kFrames;
    }
    const double n = static_cast<double>(times.size());
    state.counters["median_ms"] = median(times);
    state.counters["features"] = features / n;
    state.counters["stereo_fraction"] = stereo / features;
}

void BM_FrontendExtraction(benchmark::State& state) { run_process(state, Stage::Extraction); }

void BM_FrontendExtractionParallel(benchmark::State& state) {
    const Drive& d = drive();
    if (!d.error.empty()) {
        state.SkipWithError(d.error.c_str());
        return;
    }
    mlpslam::opencv::OrbFrontendConfig sequential_config;
    sequential_config.parallel_extraction = false;
    mlpslam::opencv::StereoOrbFrontend parallel(d.camera), sequential(d.camera, sequential_config);
    std::vector<double> parallel_ms, sequential_ms;
    int i = 0;
    for (auto _ : state) {
        const auto& l = d.left[static_cast<std::size_t>(i)];
        const auto& r = d.right[static_cast<std::size_t>(i)];
        const auto f = parallel.process(l, r);
        const double ms = parallel.last_timings().extraction_ms;
        const auto g = sequential.process(l, r);  // the baseline, the same frame
        if (f.size() != g.size() || f.stereo_count() != g.stereo_count()) {
            state.SkipWithError("parallel and sequential extraction gave different keypoints");
            return;
        }
        benchmark::DoNotOptimize(f.depth_m.data());
        state.SetIterationTime(ms * 1e-3);
        parallel_ms.push_back(ms);
        sequential_ms.push_back(sequential.last_timings().extraction_ms);
        i = (i + 1) % kFrames;
    }
    state.counters["median_ms"] = median(parallel_ms);
    state.counters["sequential_median_ms"] = median(sequential_ms);
    state.counters["x_sequential"] = median(parallel_ms) / median(sequential_ms);
    state.SetLabel("wall time; x_sequential: parallel / sequential median, frame by frame in this run");
}
void BM_FrontendStereo(benchmark::State& state) { run_process(state, Stage::Stereo); }

void run_temporal(benchmark::State& state, bool predicted) {
    const Drive& d = drive();
    if (!d.error.empty()) {
        state.SkipWithError(d.error.c_str());
        return;
    }
    mlpslam::opencv::StereoOrbFrontend frontend(d.camera);
    std::vector<mlpslam::opencv::StereoFrame> frames;
    for (int i = 0; i < kFrames; ++i)
        frames.push_back(frontend.process(d.left[static_cast<std::size_t>(i)], d.right[static_cast<std::size_t>(i)]));
    // Prediction: the car drives straight ahead at about 0.9 m per frame at the drive's start
    // (a constant-velocity guess, as a tracker would have it; the window absorbs the error).
    mlpslam::RigidMotion forward;
    forward.translation = {0.0, 0.0, -0.9};
    std::vector<mlpslam::Correspondence> out;
    std::vector<double> times;
    double matches = 0;
    int i = 0;
    for (auto _ : state) {
        frontend.match(frames[static_cast<std::size_t>(i)], frames[static_cast<std::size_t>(i + 1)],
                       predicted ? &forward : nullptr, out);
        benchmark::DoNotOptimize(out.data());
        const double ms = frontend.last_timings().temporal_ms;
        state.SetIterationTime(ms * 1e-3);
        times.push_back(ms);
        matches += static_cast<double>(out.size());
        i = (i + 1) % (kFrames - 1);
    }
    state.counters["median_ms"] = median(times);
    state.counters["matches"] = matches / static_cast<double>(times.size());
}

void BM_FrontendTemporalDescriptor(benchmark::State& state) { run_temporal(state, false); }
void BM_FrontendTemporalPredicted(benchmark::State& state) { run_temporal(state, true); }

}  // namespace

BENCHMARK(BM_FrontendExtraction)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3 * kFrames);
BENCHMARK(BM_FrontendExtractionParallel)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3 * kFrames);
BENCHMARK(BM_FrontendStereo)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3 * kFrames);
BENCHMARK(BM_FrontendTemporalDescriptor)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3 * (kFrames - 1));
BENCHMARK(BM_FrontendTemporalPredicted)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3 * (kFrames - 1));

BENCHMARK_MAIN();
