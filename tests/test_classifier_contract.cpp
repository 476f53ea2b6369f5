// One property suite over every classifier of PointBatches (mlp, mlp+, svm, and the three rules):
// the contract of classify/concepts.hpp that the pipeline and the evaluation protocol rely on.
//  - a batch of any size, 0 and 1 included, is classified, and only 0 (static) or 1 (dynamic) is
//    written, for exactly the batch's points;
//  - fitting twice on the same data with the same seed gives the same parameters and the same
//    labels, and classifying twice gives the same labels;
//  - classifying does not change what was fitted, and a copy of a fitted classifier labels as it;
//  - a training batch that lacks an input the classifier needs is refused (InvalidArgument).
#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/baselines.hpp>
#include <mlpslam/baselines/svm.hpp>
#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/random.hpp>

#include <cstdint>
#include <vector>

using namespace mlpslam;

namespace {

// The first `k` rows of `ds` (with their extra columns).
LabelledDataset first_rows(const LabelledDataset& ds, std::size_t k) {
    LabelledDataset out = ds;
    out.rows.resize(k);
    out.extra_values.resize(k * ds.extra_columns.size());
    if (out.source_lines.size() > k) out.source_lines.resize(k);
    return out;
}

MlpFitConfig quick_mlp(std::vector<BoxContextFeature> context) {
    MlpFitConfig c;
    c.trainer.hidden = {16};
    c.trainer.epochs = 6;
    c.trainer.milestones = {4};
    c.context = std::move(context);
    return c;
}

struct Mlp {
    static constexpr const char* name = "mlp";
    static constexpr bool needs_box_context = false;
    static MlpBatchClassifier make() { return MlpBatchClassifier(quick_mlp({})); }
};
struct MlpPlus {
    static constexpr const char* name = "mlp+";
    static constexpr bool needs_box_context = true;
    static MlpBatchClassifier make() {
        return MlpBatchClassifier(quick_mlp({BoxContextFeature::DepthZ, BoxContextFeature::BoxU}));
    }
};
struct SvmRbf {
    static constexpr const char* name = "svm";
    static constexpr bool needs_box_context = false;
    static SvmBatchClassifier make() {
        SvmFitConfig c;
        c.grid.c = {1.0};
        c.grid.gamma = {0.5};
        return SvmBatchClassifier(c);
    }
};
struct Epipolar {
    static constexpr const char* name = "epipolar";
    static constexpr bool needs_box_context = false;
    static EpipolarOnly make() { return EpipolarOnly(error_scaling(FeatureScaling::Log1p)); }
};
struct PointSlot {
    static constexpr const char* name = "pointslot";
    static constexpr bool needs_box_context = false;
    static PointSlotLike make() { return PointSlotLike(error_scaling(FeatureScaling::Log1p)); }
};
struct Cfp {
    static constexpr const char* name = "cfp";
    static constexpr bool needs_box_context = true;
    static CfpLike make() { return CfpLike(error_scaling(FeatureScaling::Log1p)); }
};

template <class C>
std::vector<std::uint8_t> classify_all(C& c, const PointBatch& batch) {
    std::vector<std::uint8_t> labels(batch.size(), 7);
    c.classify(batch, labels);
    return labels;
}

bool same_params(const FittedParams& a, const FittedParams& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].name != b[i].name || a[i].value != b[i].value) return false;
    return true;
}

}  // namespace

TEMPLATE_TEST_CASE("Every classifier keeps the PointBatch contract", "[classifier][contract]", Mlp, MlpPlus, SvmRbf,
                   Epipolar, PointSlot, Cfp) {
    INFO("classifier " << TestType::name);
    const LabelledDataset ds = testing::make_synthetic_dataset({.seed = 11, .frames = 6});
    const PointBatch train = make_point_batch(ds);
    REQUIRE(train.has_box_context);
    const std::vector<std::uint8_t> truth = ds.labels();

    auto fitted = [&] {
        auto c = TestType::make();
        Rng rng(5);
        c.fit(train, truth, train, truth, rng);
        return c;
    };
    auto c = fitted();
    static_assert(FittableClassifier<decltype(c)>);
    const FittedParams params = c.params();
    CHECK_FALSE(params.empty());

    SECTION("any batch size, labels only static or dynamic, for exactly the batch's points") {
        for (const std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{2}, ds.size()}) {
            INFO("batch of " << k);
            const PointBatch batch = make_point_batch(first_rows(ds, k));
            REQUIRE(batch.size() == k);
            std::vector<std::uint8_t> labels(k + 3, 7);  // room past the batch: must stay untouched
            c.classify(batch, labels);
            for (std::size_t i = 0; i < k; ++i) CHECK((labels[i] == kStaticClass || labels[i] == kDynamicClass));
            for (std::size_t i = k; i < labels.size(); ++i) CHECK(labels[i] == 7);
        }
        // a fitted classifier is not a constant: both classes on the training data
        const auto labels = classify_all(c, train);
        std::size_t dynamic = 0;
        for (auto l : labels) dynamic += l == kDynamicClass;
        CHECK(dynamic > 0);
        CHECK(dynamic < labels.size());
    }

    SECTION("deterministic: the same fit twice, the same labels twice") {
        auto again = fitted();
        CHECK(same_params(again.params(), params));
        const auto a = classify_all(c, train);
        CHECK(classify_all(c, train) == a);
        CHECK(classify_all(again, train) == a);
    }

    SECTION("classify keeps what fit found, and a copy labels as the original") {
        const auto a = classify_all(c, train);
        CHECK(same_params(c.params(), params));
        auto copy = c;
        CHECK(same_params(copy.params(), params));
        CHECK(classify_all(copy, train) == a);
    }

    SECTION("a training batch without an input the classifier needs is refused") {
        PointBatch errors_only = train;
        errors_only.has_box_context = false;
        errors_only.box_context = FeatureBatch{};
        auto fresh = TestType::make();
        Rng rng(5);
        if constexpr (TestType::needs_box_context) {
            CHECK_THROWS_AS(fresh.fit(errors_only, truth, errors_only, truth, rng), InvalidArgument);
        } else {
            fresh.fit(errors_only, truth, errors_only, truth, rng);
            CHECK(classify_all(fresh, errors_only).size() == train.size());
        }
    }
}
