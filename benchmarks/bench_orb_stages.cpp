// The ORB extractor's cost per stage on the first 40 left images of the shared KITTI raw drive
// (2,000 features, the frontend's default pyramid: 8 levels, scale 1.2), against OpenCV's cv::ORB
// with the same feature count, levels and scale factor on the same images.
//
// Every iteration takes the next frame and runs, one after the other: cv::ORB::detectAndCompute
// (the baseline), the extractor stage by stage with each stage timed (build_pyramid, detect =
// FAST at both thresholds, distribute = quadtree, orient, describe = descriptors), and the whole
// OrbExtractor::extract(). BM_OrbStage/<stage> reports that stage's wall time as the manual time
// and as counters:
//   median_ms      median over the iterations;
//   cv_orb_ms      median of cv::ORB over the same iterations;
//   x_cv_orb       median_ms / cv_orb_ms;
//   share_extract  mean of the stage / mean of the whole extract() (the five shares sum to about 1).
// BM_OrbStage/extract is the whole extract() (share_extract: the stages' sum / extract()), and
// BM_CvOrb is cv::ORB alone. Each run also checks that the staged run gives extract()'s keypoints
// and descriptors, bit for bit.

#include <mlpslam/opencv/orb/extractor.hpp>
#include <mlpslam/statistics.hpp>

#include <benchmark/benchmark.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
constexpr int kFrames = 40;
constexpr int kPasses = 2;  // iterations: every frame twice

struct Drive {
    std::vector<cv::Mat> left;
    std::string error;  // non-empty when the data could not be loaded
};

const Drive& drive() {
    static const Drive d = [] {
        Drive out;
        const fs::path dir = fs::path(MLPSLAM_SHARED_DATA_DIR) / "kitti_raw" / "2011_09_26" / "2011_09_26_drive_0001_sync";
        for (int i = 0; i < kFrames; ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "%010d.png", i);
            const fs::path l = dir / "image_00" / "data" / name;
            out.left.push_back(cv::imread(l.string(), cv::IMREAD_GRAYSCALE));
            if (out.left.back().empty()) {
                out.error = "cannot read the left image " + l.string();
                return out;
            }
        }
        return out;
    }();
    return d;
}

enum Stage { kPyramid, kDetect, kDistribute, kOrient, kDescribe, kExtract, kStages };
constexpr std::array<const char*, kStages> kStageNames{"pyramid", "fast", "quadtree", "orientation", "descriptors",
                                                       "extract"};

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double median(std::vector<double> v) { return v.empty() ? 0.0 : mlpslam::median_of(std::move(v)); }
double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

bool same_output(const std::vector<cv::KeyPoint>& a, const cv::Mat& da, const std::vector<cv::KeyPoint>& b,
                 const cv::Mat& db) {
    if (a.size() != b.size() || da.size() != db.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].pt != b[i].pt || a[i].angle != b[i].angle || a[i].octave != b[i].octave ||
            a[i].response != b[i].response || a[i].size != b[i].size)
            return false;
    for (int r = 0; r < da.rows; ++r)
        if (std::memcmp(da.ptr(r), db.ptr(r), static_cast<std::size_t>(da.cols)) != 0) return false;
    return true;
}

void BM_OrbStage(benchmark::State& state, Stage stage) {
    const Drive& d = drive();
    if (!d.error.empty()) {
        state.SkipWithError(d.error.c_str());
        return;
    }
    const mlpslam::opencv::OrbFrontendConfig config;
    mlpslam::opencv::OrbExtractor staged(config), whole(config);
    const cv::Ptr<cv::ORB> cv_orb = cv::ORB::create(config.features, config.scale_factor, config.levels);
    std::vector<cv::Mat> pyramid, whole_pyramid;
    std::vector<cv::KeyPoint> kps, whole_kps, cv_kps;
    cv::Mat desc, whole_desc, cv_desc;
    std::array<std::vector<double>, kStages> ms;
    std::vector<double> cv_ms;
    int i = 0;
    for (auto _ : state) {
        const cv::Mat& image = d.left[static_cast<std::size_t>(i)];
        auto t = Clock::now();
        cv_orb->detectAndCompute(image, cv::noArray(), cv_kps, cv_desc);
        cv_ms.push_back(ms_since(t));
        t = Clock::now();
        staged.build_pyramid(image, pyramid);
        ms[kPyramid].push_back(ms_since(t));
        t = Clock::now();
        staged.detect(pyramid);
        ms[kDetect].push_back(ms_since(t));
        t = Clock::now();
        staged.distribute(pyramid);
        ms[kDistribute].push_back(ms_since(t));
        t = Clock::now();
        staged.orient(pyramid);
        ms[kOrient].push_back(ms_since(t));
        t = Clock::now();
        staged.describe(pyramid, kps, desc);
        ms[kDescribe].push_back(ms_since(t));
        t = Clock::now();
        whole.extract(image, whole_pyramid, whole_kps, whole_desc);
        ms[kExtract].push_back(ms_since(t));
        benchmark::DoNotOptimize(cv_desc.data);
        benchmark::DoNotOptimize(whole_desc.data);
        if (!same_output(kps, desc, whole_kps, whole_desc)) {
            state.SkipWithError("the staged run and extract() gave different keypoints or descriptors");
            return;
        }
        state.SetIterationTime(ms[stage].back() * 1e-3);
        i = (i + 1) % kFrames;
    }
    const double cv_median = median(cv_ms);
    state.counters["median_ms"] = median(ms[stage]);
    state.counters["cv_orb_ms"] = cv_median;
    state.counters["x_cv_orb"] = median(ms[stage]) / cv_median;
    double stages_mean = 0;
    for (int s = 0; s < kExtract; ++s) stages_mean += mean(ms[static_cast<std::size_t>(s)]);
    state.counters["share_extract"] = (stage == kExtract ? stages_mean : mean(ms[stage])) / mean(ms[kExtract]);
    state.counters["features"] = static_cast<double>(whole_kps.size());
}

void BM_CvOrb(benchmark::State& state) {
    const Drive& d = drive();
    if (!d.error.empty()) {
        state.SkipWithError(d.error.c_str());
        return;
    }
    const mlpslam::opencv::OrbFrontendConfig config;
    const cv::Ptr<cv::ORB> cv_orb = cv::ORB::create(config.features, config.scale_factor, config.levels);
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    std::vector<double> ms;
    int i = 0;
    for (auto _ : state) {
        const auto t = Clock::now();
        cv_orb->detectAndCompute(d.left[static_cast<std::size_t>(i)], cv::noArray(), kps, desc);
        ms.push_back(ms_since(t));
        benchmark::DoNotOptimize(desc.data);
        state.SetIterationTime(ms.back() * 1e-3);
        i = (i + 1) % kFrames;
    }
    state.counters["median_ms"] = median(ms);
    state.counters["x_cv_orb"] = 1.0;
    state.counters["features"] = static_cast<double>(kps.size());
}

const bool registered = [] {
    benchmark::RegisterBenchmark("BM_CvOrb", BM_CvOrb)->UseManualTime()->Iterations(kFrames * kPasses)->Unit(benchmark::kMillisecond);
    for (int s = 0; s < kStages; ++s)
        benchmark::RegisterBenchmark((std::string("BM_OrbStage/") + kStageNames[static_cast<std::size_t>(s)]).c_str(),
                                     BM_OrbStage, static_cast<Stage>(s))
            ->UseManualTime()
            ->Iterations(kFrames * kPasses)
            ->Unit(benchmark::kMillisecond);
    return true;
}();

}  // namespace

BENCHMARK_MAIN();
