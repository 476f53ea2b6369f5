// The evidence stage (DynamicBelief, stages/dynamic_belief.hpp) per frame, against the classifier
// it follows, on the same candidates in the same program (issue 19: the stage at most 0.2 ms a
// frame at 2,000 features). The baseline is the shipped MLP (data/models/default.txt, the 9-input
// network `mlpslam run` uses) scoring the frame's candidates, MlpBatchClassifier::
// classify_and_score as the pipeline calls it; the belief's counter ratio_to_classifier is its
// median time per frame over the classifier's at the same candidate count.
//
// A synthetic street of 60 frames per candidate count (500, 1,000, 2,000 and 4,000 candidates a
// frame: every one of 2,000 features in a box is the stage's worst case): each frame keeps 80 % of
// the previous frame's feature tracks and starts the rest anew, the candidates spread over 12
// object tracks, probabilities drawn once. The stage runs the frames in order, once through before
// timing, so its tables have grown to the scene as in a run; then it allocates nothing.
//
//   build/release/bin/bench_belief --benchmark_repetitions=3 --benchmark_report_aggregates_only=true

#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/box_context.hpp>
#include <mlpslam/stages/dynamic_belief.hpp>
#include <mlpslam/stages/point_batch.hpp>
#include <mlpslam/statistics.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace mlpslam;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kFrames = 60;
constexpr int kObjects = 12;

struct Frame {
    std::vector<float> p_dynamic;
    std::vector<std::uint8_t> verdict;
    std::vector<std::uint64_t> point_id;
    std::vector<int> track_id;
};

struct Street {
    std::vector<Frame> frames;
    PointBatch batch;  ///< one frame's classifier inputs (the classifier's cost does not depend on the values)
};

const Street& street(std::size_t n) {
    static std::map<std::size_t, Street> cache;
    if (auto it = cache.find(n); it != cache.end()) return it->second;
    Street s;
    Rng rng(n);
    std::vector<std::uint64_t> ids(n);
    std::uint64_t next_id = 1;
    for (auto& id : ids) id = next_id++;
    for (std::size_t f = 0; f < kFrames; ++f) {
        Frame fr;
        fr.p_dynamic.resize(n), fr.verdict.resize(n), fr.point_id.resize(n), fr.track_id.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            if (f > 0 && rng.uniform() >= 0.8) ids[k] = next_id++;  // a track lost, a new one started
            fr.point_id[k] = ids[k];
            fr.track_id[k] = static_cast<int>(ids[k] % kObjects);
            fr.p_dynamic[k] = static_cast<float>(rng.uniform());
            fr.verdict[k] = fr.p_dynamic[k] > 0.6f ? 1 : 0;  // the shipped model's threshold
        }
        s.frames.push_back(std::move(fr));
    }
    s.batch.errors.resize(kErrorFeatureCount, n);
    s.batch.box_context.resize(kBoxContextFeatureCount, n);
    for (std::size_t d = 0; d < kErrorFeatureCount; ++d)
        for (float& x : s.batch.errors.row(d)) x = static_cast<float>(rng.uniform(0.0, 8.0));
    for (std::size_t d = 0; d < kBoxContextFeatureCount; ++d)
        for (float& x : s.batch.box_context.row(d)) x = static_cast<float>(rng.uniform(-2.0, 2.0));
    s.batch.has_box_context = true;
    s.batch.group.assign(n, 0);
    s.batch.depth_m.assign(n, 15.0f);
    s.batch.source_index.resize(n);
    for (std::size_t k = 0; k < n; ++k) s.batch.source_index[k] = k;
    return cache.emplace(n, std::move(s)).first->second;
}

std::map<std::size_t, double>& classifier_us() {
    static std::map<std::size_t, double> m;
    return m;
}

double us_since(Clock::time_point t) { return std::chrono::duration<double, std::micro>(Clock::now() - t).count(); }

void BM_Classifier(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const Street& s = street(n);
    MlpBatchClassifier mlp(load_mlp(fs::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / "default.txt"));
    std::vector<std::uint8_t> labels(n);
    std::vector<float> p(n);
    mlp.classify_and_score(s.batch, labels, p);  // warm-up
    std::vector<double> per_frame;
    for (auto _ : state) {
        const auto t = Clock::now();
        mlp.classify_and_score(s.batch, labels, p);
        per_frame.push_back(us_since(t));
        benchmark::DoNotOptimize(p.data());
    }
    const double median = median_in_place(std::span<double>(per_frame));
    classifier_us()[n] = median;
    state.counters["us_per_frame"] = median;
    state.SetItemsProcessed(static_cast<std::int64_t>(per_frame.size() * n));
}

void BM_Belief(benchmark::State& state) {
    const auto n = static_cast<std::size_t>(state.range(0));
    const Street& s = street(n);
    DynamicBeliefConfig config;
    config.enabled = true;
    DynamicBelief belief(config);
    std::vector<std::uint8_t> labels(n);
    auto update = [&](const Frame& f) {
        const CandidateEvidence e{f.p_dynamic, f.verdict, f.point_id, f.track_id, false, 0.6f};
        return belief.update(e, labels);
    };
    for (const Frame& f : s.frames) update(f);  // the tables grow to the scene
    std::vector<double> per_frame;
    std::size_t i = 0;
    for (auto _ : state) {
        const auto t = Clock::now();
        benchmark::DoNotOptimize(update(s.frames[i]));
        per_frame.push_back(us_since(t));
        i = (i + 1) % s.frames.size();
    }
    const double median = median_in_place(std::span<double>(per_frame));
    state.counters["us_per_frame"] = median;
    state.counters["remembered_points"] = static_cast<double>(belief.remembered_points());
    if (const auto it = classifier_us().find(n); it != classifier_us().end() && it->second > 0)
        state.counters["ratio_to_classifier"] = median / it->second;
    state.SetItemsProcessed(static_cast<std::int64_t>(per_frame.size() * n));
}

}  // namespace

// the classifier first: each belief row divides by its median
BENCHMARK(BM_Classifier)->Arg(500)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Belief)->Arg(500)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
