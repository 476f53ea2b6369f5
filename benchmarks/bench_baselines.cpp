// Latency of the rule baselines and the box-context features on frame-like batches: the rules on
// the paper's batch of 200 points, CfpLike's clustering + rule and BoxContextFeatures on a frame
// of 8 boxes x 40 points. Counters: points per second.

#include <benchmark/benchmark.h>
#include <mlpslam/baselines.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/box_context.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

using namespace mlpslam;

struct Frame {
    FeatureBatch errors;
    std::vector<std::uint32_t> group;
    std::vector<float> depth, u, v;
};

// `boxes` boxes of `per_box` points: an object depth cluster and background further away.
Frame make_frame(std::size_t boxes, std::size_t per_box) {
    Rng rng(5);
    Frame f;
    const std::size_t n = boxes * per_box;
    f.errors.resize(kErrorFeatureCount, n);
    for (std::size_t b = 0; b < boxes; ++b) {
        const double object_m = rng.uniform(8.0, 40.0);
        for (std::size_t k = 0; k < per_box; ++k) {
            const std::size_t i = b * per_box + k;
            f.group.push_back(static_cast<std::uint32_t>(b));
            f.depth.push_back(static_cast<float>(k % 3 == 2 ? object_m + rng.uniform(3.0, 40.0) : object_m + 0.3 * rng.normal()));
            f.u.push_back(static_cast<float>(rng.uniform(0.0, 1242.0)));
            f.v.push_back(static_cast<float>(rng.uniform(0.0, 375.0)));
            f.errors(kIntensityFeature, i) = static_cast<float>(90.0 * std::exp(rng.normal()));
            f.errors(kEpipolarFeature, i) = static_cast<float>(std::abs(0.6 * rng.normal()));
            f.errors(kReprojectionFeature, i) = static_cast<float>(2.4 * std::exp(rng.normal()));
        }
    }
    return f;
}

template <class Rule>
void rule_batch(benchmark::State& state) {
    const Frame f = make_frame(5, 40);  // 200 points
    Rule rule(error_scaling(FeatureScaling::Log1p));
    std::vector<std::uint8_t> labels(f.errors.count());
    for (auto _ : state) {
        rule.classify(f.errors.view(), labels);
        benchmark::DoNotOptimize(labels.data());
        benchmark::ClobberMemory();
    }
    state.counters["points_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations() * f.errors.count()), benchmark::Counter::kIsRate);
}

void BM_EpipolarOnly_200(benchmark::State& state) { rule_batch<EpipolarOnly>(state); }
void BM_PointSlotLike_200(benchmark::State& state) { rule_batch<PointSlotLike>(state); }
BENCHMARK(BM_EpipolarOnly_200);
BENCHMARK(BM_PointSlotLike_200);

void BM_CfpLike_frame(benchmark::State& state) {
    const Frame f = make_frame(8, 40);
    CfpLike cfp(error_scaling(FeatureScaling::Log1p));
    const BoxContext ctx{f.group, f.depth};
    std::vector<std::uint8_t> labels(f.errors.count());
    for (auto _ : state) {
        cfp.classify(f.errors.view(), ctx, labels);
        benchmark::DoNotOptimize(labels.data());
        benchmark::ClobberMemory();
    }
    state.counters["points_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations() * f.errors.count()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CfpLike_frame);

void BM_BoxContextFeatures_frame(benchmark::State& state) {
    const Frame f = make_frame(8, 40);
    BoxContextFeatures features;
    FeatureBatch out;
    for (auto _ : state) {
        features.compute({f.group, f.depth}, f.u, f.v, out);
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.counters["points_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations() * f.errors.count()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BoxContextFeatures_frame);

}  // namespace

BENCHMARK_MAIN();
