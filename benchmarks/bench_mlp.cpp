// bench_mlp: MLP inference latency per batch, every backend side by side in one run.
//   BM_Mlp/<shape>/<backend>/<batch>  backends: scalar, eigen (Eigen reference, project flags),
//   eigen-avx2 (the same code built with -mavx2 -mfma), eigen-native (built with -march=native),
//   avx2, avx512 (mlpslam's kernels)
//   BM_FmaPeak/<isa>                  the core's FMA throughput (independent accumulators)
// Counters: ns_per_batch, points_per_s, GFLOP/s (FLOPs per batch = 2 * sum over layers of
// inputs * outputs * batch: multiply-adds of the dense layers only, not the normaliser, log1p,
// ReLU or argmax; FmaPeak: 2 flops per FMA lane), peak_frac (that GFLOP/s over the FMA peak of the
// widest ISA this CPU runs, measured at start-up in this process as the best of 200 runs of the
// BM_FmaPeak loop; the context line fma_peak_gflops gives it).

#include "mlp_eigen_reference.hpp"

#include <benchmark/benchmark.h>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/random.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#endif

namespace {

using namespace mlpslam;

MlpModel bench_model(const std::vector<std::size_t>& sizes) {
    Rng rng(42);
    MlpModel m = MlpModel::zeros(sizes);
    for (auto& l : m.layers) {
        const double s = std::sqrt(2.0 / static_cast<double>(l.inputs));
        for (auto& w : l.weights) w = static_cast<float>(s * rng.normal());
        for (auto& b : l.bias) b = static_cast<float>(0.1 * rng.normal());
    }
    m.normalizer.scaling = FeatureNormalizer::error_feature_scaling();
    m.normalizer.mean = {3.0f, 0.5f, 1.5f};
    m.normalizer.stddev = {2.0f, 0.7f, 1.8f};
    return m;
}

FeatureBatch bench_features(std::size_t count) {
    Rng rng(7);
    FeatureBatch b(3, count);
    for (std::size_t i = 0; i < count; ++i) {
        b(0, i) = static_cast<float>(std::exp(2.0 * rng.normal() + 3.0));   // e_I
        b(1, i) = static_cast<float>(std::abs(rng.normal()));               // e_D
        b(2, i) = static_cast<float>(std::exp(2.5 * rng.normal() + 1.0));   // e_Re, heavy tail
    }
    return b;
}

/// FMA peak of this process in GFLOP/s (set in main before the benchmarks run; 0 without x86 SIMD).
double g_fma_peak_gflops = 0.0;

void set_counters(benchmark::State& state, std::size_t batch, std::size_t macs_per_point) {
    state.counters["ns_per_batch"] =
        benchmark::Counter(1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(batch), benchmark::Counter::kIsIterationInvariantRate);
    const double gflop = 2.0 * static_cast<double>(macs_per_point * batch) * 1e-9;
    state.counters["GFLOP/s"] = benchmark::Counter(gflop, benchmark::Counter::kIsIterationInvariantRate);
    if (g_fma_peak_gflops > 0.0)
        state.counters["peak_frac"] = benchmark::Counter(gflop / g_fma_peak_gflops, benchmark::Counter::kIsIterationInvariantRate);
}

void bench_mlpslam(benchmark::State& state, std::vector<std::size_t> sizes, MlpBackend backend, std::size_t batch) {
    const MlpModel model = bench_model(sizes);
    MlpClassifier c(model, backend);
    const FeatureBatch x = bench_features(batch);
    std::vector<std::uint8_t> labels(batch);
    for (auto _ : state) {
        c.classify(x, labels);
        benchmark::DoNotOptimize(labels.data());
        benchmark::ClobberMemory();
    }
    set_counters(state, batch, model.macs_per_point());
}

void bench_eigen(benchmark::State& state, std::vector<std::size_t> sizes, std::size_t batch) {
    const MlpModel model = bench_model(sizes);
    bench::EigenMlp e(model);
    const FeatureBatch x = bench_features(batch);
    std::vector<std::uint8_t> labels(batch);
    for (auto _ : state) {
        e.classify(x, labels.data());
        benchmark::DoNotOptimize(labels.data());
        benchmark::ClobberMemory();
    }
    set_counters(state, batch, model.macs_per_point());
}

void bench_eigen_avx2(benchmark::State& state, std::vector<std::size_t> sizes, std::size_t batch) {
    if (!mlp_backend_available(MlpBackend::Avx2) || !bench::eigen_avx2_compiled_with_fma()) {
        state.SkipWithError("no AVX2+FMA");
        return;
    }
    const MlpModel model = bench_model(sizes);
    bench::EigenAvx2Mlp* e = bench::eigen_avx2_create(model);
    const FeatureBatch x = bench_features(batch);
    std::vector<std::uint8_t> labels(batch);
    for (auto _ : state) {
        bench::eigen_avx2_classify(e, x, labels.data());
        benchmark::DoNotOptimize(labels.data());
        benchmark::ClobberMemory();
    }
    bench::eigen_avx2_destroy(e);
    set_counters(state, batch, model.macs_per_point());
}

void bench_eigen_native(benchmark::State& state, std::vector<std::size_t> sizes, std::size_t batch) {
    const MlpModel model = bench_model(sizes);
    bench::EigenNativeMlp* e = bench::eigen_native_create(model);
    const FeatureBatch x = bench_features(batch);
    std::vector<std::uint8_t> labels(batch);
    for (auto _ : state) {
        bench::eigen_native_classify(e, x, labels.data());
        benchmark::DoNotOptimize(labels.data());
        benchmark::ClobberMemory();
    }
    bench::eigen_native_destroy(e);
    set_counters(state, batch, model.macs_per_point());
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"  // GCC bug 105593 in _mm512_undefined_ps
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// 16 independent dependency chains of FMAs: enough to cover latency x pipes on current cores.
__attribute__((target("avx512f,fma"), noipa)) float fma_chains_avx512(std::int64_t n) {
    __m512 a[16];
    for (int j = 0; j < 16; ++j) a[j] = _mm512_set1_ps(0.01f * static_cast<float>(j));
    const __m512 m = _mm512_set1_ps(0.999f), c = _mm512_set1_ps(0.001f);
    for (std::int64_t i = 0; i < n; ++i) {
#pragma GCC unroll 16
        for (int j = 0; j < 16; ++j) a[j] = _mm512_fmadd_ps(a[j], m, c);
    }
    __m512 s = a[0];
    for (int j = 1; j < 16; ++j) s = _mm512_add_ps(s, a[j]);
    return _mm512_reduce_add_ps(s);
}
__attribute__((target("avx2,fma"), noipa)) float fma_chains_avx2(std::int64_t n) {
    __m256 a[12];
    for (int j = 0; j < 12; ++j) a[j] = _mm256_set1_ps(0.01f * static_cast<float>(j));
    const __m256 m = _mm256_set1_ps(0.999f), c = _mm256_set1_ps(0.001f);
    for (std::int64_t i = 0; i < n; ++i) {
#pragma GCC unroll 16
        for (int j = 0; j < 12; ++j) a[j] = _mm256_fmadd_ps(a[j], m, c);
    }
    __m256 s = a[0];
    for (int j = 1; j < 12; ++j) s = _mm256_add_ps(s, a[j]);
    alignas(32) float out[8];
    _mm256_store_ps(out, s);
    return out[0] + out[1] + out[2] + out[3] + out[4] + out[5] + out[6] + out[7];
}

void bench_fma_peak(benchmark::State& state, int lanes) {
    if (!mlp_backend_available(lanes == 16 ? MlpBackend::Avx512 : MlpBackend::Avx2)) {
        state.SkipWithError("ISA not available");
        return;
    }
    constexpr std::int64_t n = 4096;
    const int chains = lanes == 16 ? 16 : 12;
    for (auto _ : state) benchmark::DoNotOptimize(lanes == 16 ? fma_chains_avx512(n) : fma_chains_avx2(n));
    state.counters["GFLOP/s"] = benchmark::Counter(2.0 * lanes * chains * static_cast<double>(n) * 1e-9,
                                                   benchmark::Counter::kIsIterationInvariantRate);
    state.counters["FMA_per_ns"] = benchmark::Counter(static_cast<double>(chains) * static_cast<double>(n) * 1e-9,
                                                      benchmark::Counter::kIsIterationInvariantRate);
    if (g_fma_peak_gflops > 0.0)
        state.counters["peak_frac"] = benchmark::Counter(2.0 * lanes * chains * static_cast<double>(n) * 1e-9 / g_fma_peak_gflops,
                                                         benchmark::Counter::kIsIterationInvariantRate);
}

/// Best of `runs` timed calls of the widest FMA loop this CPU runs, in GFLOP/s.
double measure_fma_peak_gflops(int runs) {
    const bool wide = mlp_backend_available(MlpBackend::Avx512);
    if (!wide && !mlp_backend_available(MlpBackend::Avx2)) return 0.0;
    constexpr std::int64_t n = 4096;
    const double flops = wide ? 2.0 * 16 * 16 * n : 2.0 * 8 * 12 * n;
    double best_s = 1e30;
    for (int r = 0; r < runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(wide ? fma_chains_avx512(n) : fma_chains_avx2(n));
        const auto t1 = std::chrono::steady_clock::now();
        best_s = std::min(best_s, std::chrono::duration<double>(t1 - t0).count());
    }
    return flops / best_s * 1e-9;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

std::string shape_name(const std::vector<std::size_t>& sizes) {
    std::string s;
    for (auto w : sizes) {
        if (!s.empty()) s += '-';
        s += std::to_string(w);
    }
    return s;
}

const bool registered = [] {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    benchmark::RegisterBenchmark("BM_FmaPeak/avx512", bench_fma_peak, 16);
    benchmark::RegisterBenchmark("BM_FmaPeak/avx2", bench_fma_peak, 8);
#endif
    const std::vector<std::vector<std::size_t>> shapes{{3, 32, 2}, {3, 64, 64, 2}};
    const std::vector<std::size_t> batches{1, 8, 64, 200, 1000, 2000};
    for (const auto& shape : shapes)
        for (std::size_t batch : batches) {
            const auto name = [&](std::string_view backend) {
                std::string s = "BM_Mlp/";
                s += shape_name(shape);
                s += '/';
                s += backend;
                s += '/';
                s += std::to_string(batch);
                return s;
            };
            benchmark::RegisterBenchmark(name("scalar").c_str(), bench_mlpslam, shape, MlpBackend::Scalar, batch);
            benchmark::RegisterBenchmark(name("eigen").c_str(), bench_eigen, shape, batch);
            benchmark::RegisterBenchmark(name("eigen-avx2").c_str(), bench_eigen_avx2, shape, batch);
            benchmark::RegisterBenchmark(name("eigen-native").c_str(), bench_eigen_native, shape, batch);
            for (auto backend : {MlpBackend::Avx2, MlpBackend::Avx512})
                if (mlp_backend_available(backend))
                    benchmark::RegisterBenchmark(name(to_string(backend)).c_str(), bench_mlpslam, shape, backend, batch);
        }
    return true;
}();

}  // namespace

int main(int argc, char** argv) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    g_fma_peak_gflops = measure_fma_peak_gflops(200);
#endif
    benchmark::AddCustomContext("fma_peak_gflops", std::to_string(g_fma_peak_gflops));
    benchmark::AddCustomContext("fma_peak_isa", mlp_backend_available(MlpBackend::Avx512) ? "avx512" : "avx2");
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
