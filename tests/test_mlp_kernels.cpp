// Every SIMD backend of MlpClassifier against the scalar reference kernel.

#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/mlp/classifier.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace mlpslam;

static_assert(PointClassifier<MlpClassifier>);
static_assert(ScoringClassifier<MlpClassifier>);

namespace {

const std::vector<std::vector<std::size_t>> kShapes{
    {3, 16, 2}, {3, 32, 2}, {3, 64, 2}, {3, 64, 64, 2}, {3, 128, 128, 2}, {8, 64, 64, 2},
    {16, 37, 2}, {1, 5, 2}, {5, 2}, {16, 128, 19, 2}, {3, 9, 11, 13, 2}};
// 256 and 257: one AVX-512 input chunk exactly, and one point more.
const std::vector<std::size_t> kBatches{0, 1, 7, 8, 9, 15, 16, 17, 31, 33, 200, 256, 257, 1001};

// Every shape and batch size through `backend` and through the scalar reference kernel.
// The [cpu-...] cases below are run by ctest entries that report "skipped" on a CPU without the
// instruction set (tests/main.cpp --skip-unless-cpu); run by hand there, they warn and compare nothing.
void check_backend_matches_scalar(MlpBackend backend) {
    if (!mlp_backend_available(backend)) {
        WARN("CPU lacks " << to_string(backend) << ": not tested on this machine");
        return;
    }
    for (std::size_t s = 0; s < kShapes.size(); ++s) {
        const MlpModel model = test::random_mlp(kShapes[s], 100 + s);
        MlpClassifier ref(model, MlpBackend::Scalar);
        MlpClassifier simd(model, backend);
        REQUIRE(simd.backend() == backend);
        for (std::size_t count : kBatches) {
            // Extra rows beyond D and a padded stride: the kernel must read only its rows.
            const FeatureBatch x = test::random_features(model.input_dims() + 1, count, 7 * count + s);
            std::vector<float> l_ref(2 * count), l_simd(2 * count);
            ref.logits(x, l_ref);
            simd.logits(x, l_simd);
            INFO("backend " << to_string(backend) << " shape " << model.shape_string() << " batch " << count);
            std::size_t bad = 0;
            for (std::size_t i = 0; i < 2 * count; ++i)
                if (!(std::abs(l_ref[i] - l_simd[i]) <= 1e-5f * std::abs(l_ref[i]) + 1e-5f)) ++bad;
            CHECK(bad == 0);
            std::vector<float> p_ref(count), p_simd(count);
            std::vector<std::uint8_t> y_ref(count), y_simd(count);
            ref.classify_and_score(x, y_ref, p_ref);
            simd.classify_and_score(x, y_simd, p_simd);
            std::size_t bad_p = 0, flipped = 0;
            for (std::size_t i = 0; i < count; ++i) {
                if (!(std::abs(p_ref[i] - p_simd[i]) <= 1e-5f * p_ref[i] + 1e-6f)) ++bad_p;
                // A label may flip only where the two logits are equal to within the tolerance.
                if (y_ref[i] != y_simd[i] && std::abs(l_ref[i] - l_ref[count + i]) > 1e-4f) ++flipped;
            }
            CHECK(bad_p == 0);
            CHECK(flipped == 0);
        }
    }
}

}  // namespace

TEST_CASE("MLP AVX2 backend agrees with the scalar kernel", "[mlp][cpu-avx2]") {
    check_backend_matches_scalar(MlpBackend::Avx2);
}

TEST_CASE("MLP AVX-512 backend agrees with the scalar kernel", "[mlp][cpu-avx512]") {
    check_backend_matches_scalar(MlpBackend::Avx512);
}

TEST_CASE("MLP scalar kernel equals a direct evaluation", "[mlp]") {
    const MlpModel model = test::random_mlp({4, 6, 5, 2}, 3);
    MlpClassifier c(model, MlpBackend::Scalar);
    const FeatureBatch x = test::random_features(4, 40, 9);
    std::vector<float> logits(80);
    c.logits(x, logits);
    for (std::size_t i = 0; i < 40; ++i) {
        std::vector<double> h(4);
        for (std::size_t d = 0; d < 4; ++d) h[d] = model.normalizer.apply_one(d, x(d, i));
        for (std::size_t l = 0; l < model.layers.size(); ++l) {
            const auto& L = model.layers[l];
            std::vector<double> o(L.outputs);
            for (std::size_t j = 0; j < L.outputs; ++j) {
                double a = L.bias[j];
                for (std::size_t k = 0; k < L.inputs; ++k) a += static_cast<double>(L.w(j, k)) * h[k];
                o[j] = (l + 1 < model.layers.size() && a < 0) ? 0.0 : a;
            }
            h = o;
        }
        CHECK(logits[i] == Approx(h[0]).epsilon(1e-5).margin(1e-5));
        CHECK(logits[40 + i] == Approx(h[1]).epsilon(1e-5).margin(1e-5));
    }
}

namespace {

// relu(log1p(x)) through `backend` on zeros, negatives, NaN, infinities and huge values.
void check_log1p_kernel(MlpBackend backend) {
    if (!mlp_backend_available(backend)) {
        WARN("CPU lacks " << to_string(backend) << ": not tested on this machine");
        return;
    }
    MlpModel model = MlpModel::zeros({1, 1, 2});
    model.normalizer.scaling[0] = FeatureScaling::Log1p;
    model.layers[0].weights = {1.0f};
    model.layers[1].weights = {1.0f, -1.0f};  // logit0 = relu(log1p(x)), logit1 = -logit0
    const std::vector<float> values{0.0f, -3.0f, std::nanf(""), 1e-8f, 1e-3f, 0.5f, 1.0f, 2.7f, 1e5f, 3e38f,
                                    std::numeric_limits<float>::infinity(), 1e-30f, 123.456f, 7e-5f, 0.999f, 1e10f, 2.0f,
                                    5.9e-8f, 1.2e-7f, 3e-6f, 0.004f, 0.03125f, 0.031249f, 1.99f, 3.0f, 1e-40f};
    FeatureBatch x(1, values.size());
    for (std::size_t i = 0; i < values.size(); ++i) x(0, i) = values[i];
    MlpClassifier c(model, backend);
    std::vector<float> l(2 * values.size());
    c.logits(x, l);
    for (std::size_t i = 0; i < values.size(); ++i) {
        INFO(to_string(backend) << " x = " << values[i]);
        const float want = std::log1p(values[i] > 0 ? values[i] : 0.0f);
        if (std::isinf(want)) CHECK(std::isinf(l[i]));
        else CHECK(std::abs(l[i] - want) <= 1e-6f * want + 1e-30f);
    }
}

}  // namespace

TEST_CASE("MLP log1p kernel handles zeros, negatives, NaN, infinities and huge values", "[mlp]") {
    check_log1p_kernel(MlpBackend::Scalar);
}

TEST_CASE("MLP AVX2 log1p kernel handles zeros, negatives, NaN, infinities and huge values", "[mlp][cpu-avx2]") {
    check_log1p_kernel(MlpBackend::Avx2);
}

TEST_CASE("MLP AVX-512 log1p kernel handles zeros, negatives, NaN, infinities and huge values", "[mlp][cpu-avx512]") {
    check_log1p_kernel(MlpBackend::Avx512);
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
TEST_CASE("MLP AVX-512 log1p tables are what their comment defines", "[mlp]") {
    for (std::size_t i = 0; i < 32; ++i) {
        INFO("entry " << i);
        const float inv = i == 0 ? 1.0f : static_cast<float>(1.0 / (1.0 + (static_cast<double>(i) + 0.5) / 32.0));
        CHECK(detail::avx512::kLog1pInv[i] == inv);
        CHECK(detail::avx512::kLog1pLogC[i] == static_cast<float>(-std::log(static_cast<double>(inv))));
    }
}
#endif

TEST_CASE("MLP backend selection", "[mlp]") {
    const MlpModel model = test::random_mlp({3, 16, 2}, 1);
    MlpClassifier automatic(model);
    CHECK(automatic.backend() == best_mlp_backend());
    CHECK(automatic.backend() != MlpBackend::Auto);
    for (auto backend : {MlpBackend::Avx2, MlpBackend::Avx512})
        if (!mlp_backend_available(backend)) CHECK_THROWS_AS(MlpClassifier(model, backend), InvalidArgument);
    CHECK(parse_mlp_backend("avx512") == MlpBackend::Avx512);
    CHECK_THROWS_AS(parse_mlp_backend("sse"), InvalidArgument);
    MlpModel bad = model;
    bad.layers[0].weights[0] = std::nanf("");
    CHECK_THROWS_AS(MlpClassifier(bad), InvalidArgument);
    bad = model;
    bad.layers.back().outputs = 3;
    CHECK_THROWS_AS(MlpClassifier(bad), InvalidArgument);
}
