// Baselines: the accuracy sweep, 1-D DBSCAN, the rules' concept conformance, and their
// behaviour on the synthetic labelled set.

#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/baselines.hpp>
#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace mlpslam;

static_assert(ScoringClassifier<EpipolarOnly>);
static_assert(ScoringClassifier<PointSlotLike>);
static_assert(ScoringBatchClassifier<EpipolarOnly> && FittableClassifier<EpipolarOnly>);
static_assert(ScoringBatchClassifier<PointSlotLike> && FittableClassifier<PointSlotLike>);
static_assert(ScoringBatchClassifier<CfpLike> && FittableClassifier<CfpLike>);

TEST_CASE("threshold sweep separates a clean case exactly", "[baselines][threshold]") {
    const std::vector<float> v{4, 1, 3, 2};
    const std::vector<std::uint8_t> l{1, 0, 1, 0};
    const auto r = fit_threshold_max_accuracy(v, l);
    CHECK(r.threshold == 2.5);
    CHECK(r.dynamic_above);
    CHECK(r.accuracy == 1.0);
}

TEST_CASE("threshold sweep never splits equal values and takes the lowest best cut", "[baselines][threshold]") {
    const std::vector<float> v{1, 2, 2, 3};
    const std::vector<std::uint8_t> l{0, 0, 1, 1};
    const auto r = fit_threshold_max_accuracy(v, l, ThresholdSide::Above);
    // cuts: {}|1223 -> 2 right, 1|223 -> 3, 122|3 -> 3, 1223|{} -> 2: the lower of the two 3s
    CHECK(r.threshold == 1.5);
    CHECK(r.accuracy == 0.75);
    // a threshold never lands on a tied value
    const std::vector<float> same{5, 5, 5, 5};
    const std::vector<std::uint8_t> mixed{0, 1, 0, 1};
    const auto s = fit_threshold_max_accuracy(same, mixed, ThresholdSide::Above);
    CHECK(s.accuracy == 0.5);
    CHECK(std::isfinite(s.threshold));
    for (float x : same) CHECK(s.is_dynamic(x) == s.is_dynamic(same[0]));
}

TEST_CASE("threshold sweep on one class puts every point on its side", "[baselines][threshold]") {
    const std::vector<float> v{3, 1, 2};
    const auto all_dynamic = fit_threshold_max_accuracy(v, std::vector<std::uint8_t>{1, 1, 1});
    CHECK(all_dynamic.accuracy == 1.0);
    CHECK(all_dynamic.dynamic_above);
    CHECK(all_dynamic.threshold < 1.0);
    const auto all_static = fit_threshold_max_accuracy(v, std::vector<std::uint8_t>{0, 0, 0});
    CHECK(all_static.accuracy == 1.0);
    CHECK(all_static.dynamic_above);
    CHECK(all_static.threshold >= 3.0);
    for (float x : v) CHECK_FALSE(all_static.is_dynamic(x));
    for (float x : v) CHECK(all_dynamic.is_dynamic(x));
}

TEST_CASE("threshold sweep maximises accuracy, not F1", "[baselines][threshold]") {
    // A weak feature on a balanced set: "everything dynamic" has the best F1 (2/3, accuracy 0.5);
    // the accuracy optimum calls only 6, 7, 8 dynamic (accuracy 5/8, F1 4/7).
    const std::vector<float> v{1, 2, 3, 4, 5, 6, 7, 8};
    const std::vector<std::uint8_t> l{1, 0, 1, 0, 0, 1, 0, 1};
    const auto r = fit_threshold_max_accuracy(v, l, ThresholdSide::Above);
    CHECK(r.threshold == 5.5);
    CHECK(r.accuracy == 0.625);
    std::vector<std::uint8_t> pred(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) pred[i] = r.is_dynamic(v[i]);
    const auto cm = confusion_matrix(l, pred);
    CHECK(cm.f1() == Approx(4.0 / 7.0));
    CHECK(cm.f1() < 2.0 / 3.0);
}

TEST_CASE("threshold sweep finds the dynamic-below side when asked for either", "[baselines][threshold]") {
    const std::vector<float> v{1, 2, 3, 4};
    const std::vector<std::uint8_t> l{1, 1, 0, 0};
    const auto r = fit_threshold_max_accuracy(v, l, ThresholdSide::Either);
    CHECK_FALSE(r.dynamic_above);
    CHECK(r.threshold == 2.5);
    CHECK(r.accuracy == 1.0);
    CHECK(fit_threshold_max_accuracy(v, l, ThresholdSide::Above).accuracy == 0.5);
    CHECK_THROWS_AS(fit_threshold_max_accuracy(std::vector<float>{}, std::vector<std::uint8_t>{}), InvalidArgument);
    CHECK_THROWS_AS(fit_threshold_max_accuracy(std::vector<float>{NAN}, std::vector<std::uint8_t>{1}), InvalidArgument);
}

TEST_CASE("1-D DBSCAN: clusters, borders, noise", "[baselines][dbscan]") {
    std::vector<int> c(16);
    SECTION("two clusters and a noise point") {
        const std::vector<float> d{0.0f, 0.1f, 0.2f, 5.0f, 5.1f, 5.2f, 5.3f, 20.0f};
        CHECK(dbscan_1d(d, 0.5, 3, c) == 2);
        CHECK(std::vector<int>(c.begin(), c.begin() + 8) == std::vector<int>{0, 0, 0, 1, 1, 1, 1, kDbscanNoise});
    }
    SECTION("border points join the core within eps") {
        const std::vector<float> d{0.0f, 0.4f, 0.8f, 1.2f};  // cores 0.4 and 0.8; 0 and 1.2 are borders
        CHECK(dbscan_1d(d, 0.5, 3, c) == 1);
        CHECK(std::vector<int>(c.begin(), c.begin() + 4) == std::vector<int>{0, 0, 0, 0});
    }
    SECTION("a border point equidistant from two clusters joins the lower one") {
        const std::vector<float> d{-0.9f, -0.8f, -0.7f, 0.0f, 1.0f, 2.0f, 2.7f, 2.8f, 2.9f};
        CHECK(dbscan_1d(d, 1.0, 4, c) == 2);
        CHECK(std::vector<int>(c.begin(), c.begin() + 9) == std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1});
    }
    SECTION("too few points: everything noise") {
        const std::vector<float> d{1.0f, 1.1f};
        CHECK(dbscan_1d(d, 0.5, 3, c) == 0);
        CHECK(c[0] == kDbscanNoise);
        CHECK(c[1] == kDbscanNoise);
    }
    SECTION("empty input") { CHECK(dbscan_1d(std::span<const float>{}, 0.5, 3, c) == 0); }
}

TEST_CASE("CfpLike picks the nearest big depth cluster as the object", "[baselines][cfp]") {
    // group 0: object at 10 m, scattered background; group 1: a small near cluster, a big far one
    const std::vector<float> depth{10.0f, 10.1f, 10.2f, 10.3f, 10.1f, 30.0f, 45.0f, 47.0f, 60.0f,  // group 0
                                   5.0f,  5.1f,  5.2f,  20.0f, 20.1f, 20.2f, 20.3f, 20.4f, 20.5f, 20.1f, 20.2f,
                                   0.0f};  // group 1; the last point has no depth
    std::vector<std::uint32_t> group(depth.size(), 1);
    for (int i = 0; i < 9; ++i) group[static_cast<std::size_t>(i)] = 0;
    std::vector<std::uint8_t> obj(depth.size());
    CfpLikeConfig config;
    config.eps_m = 0.5;
    config.min_pts = 3;
    CfpLike cfp(error_scaling(FeatureScaling::Raw), config);
    cfp.object_mask({group, depth}, obj);
    CHECK(std::vector<std::uint8_t>(obj.begin(), obj.begin() + 9) == std::vector<std::uint8_t>{1, 1, 1, 1, 1, 0, 0, 0, 0});
    // near cluster has 3 points, under half of the far one's 8: the far cluster is the object
    CHECK(std::vector<std::uint8_t>(obj.begin() + 9, obj.end()) ==
          std::vector<std::uint8_t>{0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1});
    config.object_min_fraction = 0.3;  // now the near cluster is big enough
    cfp.set_config(config);
    cfp.object_mask({group, depth}, obj);
    CHECK(std::vector<std::uint8_t>(obj.begin() + 9, obj.end()) ==
          std::vector<std::uint8_t>{1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 1});
    CHECK_THROWS_AS(cfp.set_config(CfpLikeConfig{0.0, 3, 0.5, CfpCombine::And}), InvalidArgument);
}

TEST_CASE("CfpLike thresholds: and / or", "[baselines][cfp]") {
    FeatureBatch f(3, 4);
    const float e_d[] = {0.5f, 3.0f, 3.0f, 0.5f}, e_re[] = {50.0f, 50.0f, 1.0f, 1.0f};
    for (std::size_t i = 0; i < 4; ++i) f(kEpipolarFeature, i) = e_d[i], f(kReprojectionFeature, i) = e_re[i];
    const std::vector<std::uint8_t> obj{1, 1, 1, 1};
    std::vector<std::uint8_t> labels(4);
    CfpLike and_rule(error_scaling(FeatureScaling::Raw), {}, 10.0, 1.0);
    and_rule.classify(f, std::span<const std::uint8_t>(obj), labels);
    CHECK(labels == std::vector<std::uint8_t>{0, 1, 0, 0});
    CfpLikeConfig c;
    c.combine = CfpCombine::Or;
    CfpLike or_rule(error_scaling(FeatureScaling::Raw), c, 10.0, 1.0);
    or_rule.classify(f, std::span<const std::uint8_t>(obj), labels);
    CHECK(labels == std::vector<std::uint8_t>{1, 1, 1, 0});
    // background is static whatever its errors
    or_rule.classify(f, std::span<const std::uint8_t>(std::vector<std::uint8_t>{0, 0, 0, 0}), labels);
    CHECK(labels == std::vector<std::uint8_t>{0, 0, 0, 0});
    // the fit finds the "and" pair that separates these four exactly
    const std::vector<std::uint8_t> truth{0, 1, 0, 0};
    CfpLike fitted(error_scaling(FeatureScaling::Raw));
    CHECK(fitted.fit_thresholds(f, obj, truth) == 1.0);
    fitted.classify(f, std::span<const std::uint8_t>(obj), labels);
    CHECK(labels == truth);
}

TEST_CASE("PointSLOT's object vote drops outliers above 5x the median", "[baselines][pointslot]") {
    PointSlotLike rule(error_scaling(FeatureScaling::Raw), 2.0, {2.0, 5.0, 5});
    const std::vector<float> small{1.0f, 1.0f, 1.5f, 1.0f, 1.2f, 1000.0f};  // the mismatch is dropped
    const auto v = rule.object_vote(small);
    CHECK(v.decided);
    CHECK_FALSE(v.dynamic);
    CHECK(v.used == 5);
    CHECK(v.mean_error == Approx(1.14));
    const std::vector<float> moving{4.0f, 5.0f, 6.0f, 5.0f, 4.5f};
    CHECK(rule.object_vote(moving).dynamic);
    CHECK_FALSE(rule.object_vote(std::vector<float>{9.0f, 9.0f, 9.0f, 9.0f}).decided);  // under 5 points
}

namespace {

struct Parts {
    LabelledDataset ds;
    DatasetSplit split;
    FeatureBatch train, test;
    std::vector<std::uint8_t> train_labels, test_labels;
};

Parts synthetic_parts(std::uint64_t seed) {
    Parts p;
    testing::SyntheticDatasetConfig config;
    config.frames = 12;
    config.seed = 3;
    p.ds = testing::make_synthetic_dataset(config);
    p.split = balanced_split(p.ds.labels(), seed);
    p.ds.error_features(p.split.train, p.train);
    p.ds.error_features(p.split.test, p.test);
    for (auto i : p.split.train) p.train_labels.push_back(p.ds.rows[i].label);
    for (auto i : p.split.test) p.test_labels.push_back(p.ds.rows[i].label);
    return p;
}

template <class C>
double test_accuracy(C& c, const Parts& p) {
    std::vector<std::uint8_t> pred(p.test.count());
    c.classify(p.test.view(), pred);
    return confusion_matrix(p.test_labels, pred).accuracy();
}

}  // namespace

TEST_CASE("synthetic dataset is deterministic and shaped like the drive", "[baselines][synthetic]") {
    const auto a = testing::make_synthetic_dataset();
    const auto b = testing::make_synthetic_dataset();
    REQUIRE(a.size() == b.size());
    REQUIRE(a.size() > 5000);
    std::size_t dynamic = 0, same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        dynamic += a.rows[i].label;
        same += a.rows[i].e_reprojection_px2 == b.rows[i].e_reprojection_px2 && a.extra_values[i * 4] == b.extra_values[i * 4];
    }
    CHECK(same == a.size());
    CHECK(dynamic > a.size() / 5);
    CHECK(dynamic < a.size() / 2);
    // static median e_Re near 2.4 px^2, with a tail beyond 1e4
    std::vector<float> re;
    for (const auto& r : a.rows)
        if (r.label == 0) re.push_back(r.e_reprojection_px2);
    std::sort(re.begin(), re.end());
    CHECK(re[re.size() / 2] > 1.5f);
    CHECK(re[re.size() / 2] < 4.0f);
    CHECK(re.back() > 1e4f);
    CHECK(a.extra_columns == std::vector<std::string>{"track", "object", "ambiguous", "motion_px"});
}

TEST_CASE("rules beat chance on the synthetic set with sane thresholds", "[baselines][synthetic]") {
    const Parts p = synthetic_parts(7);
    for (auto scaling : {FeatureScaling::Raw, FeatureScaling::Log1p}) {
        INFO("scaling " << to_string(scaling));
        EpipolarOnly epi(error_scaling(scaling));
        CHECK(epi.threshold_px() == Approx(1.0));  // DS-SLAM's default before fitting
        epi.fit(p.train, p.train_labels);
        CHECK(std::isfinite(epi.threshold_px()));
        CHECK(epi.threshold_px() > 0.0);
        CHECK(epi.threshold_px() < 50.0);
        CHECK(test_accuracy(epi, p) > 0.52);

        PointSlotLike slot(error_scaling(scaling));
        slot.fit(p.train, p.train_labels);
        CHECK(std::isfinite(slot.threshold_px2()));
        CHECK(slot.threshold_px2() > 1.0);
        CHECK(slot.threshold_px2() < 1000.0);
        const double slot_acc = test_accuracy(slot, p);
        CHECK(slot_acc > 0.65);

        // CfpLike with the grouping of the whole file
        const BoxGroups groups = box_groups(p.ds);
        CfpLike cfp(error_scaling(scaling), CfpLikeConfig{1.0, 3, 0.5, CfpCombine::And});
        std::vector<std::uint8_t> all_mask(p.ds.size()), train_mask, test_mask;
        cfp.object_mask(groups.view(), all_mask);
        for (auto i : p.split.train) train_mask.push_back(all_mask[i]);
        for (auto i : p.split.test) test_mask.push_back(all_mask[i]);
        const double train_acc = cfp.fit_thresholds(p.train, train_mask, p.train_labels);
        CHECK(train_acc > 0.6);
        CHECK(std::isfinite(cfp.threshold_re_px2()));
        CHECK(std::isfinite(cfp.threshold_d_px()));
        std::vector<std::uint8_t> pred(p.test.count());
        cfp.classify(p.test, std::span<const std::uint8_t>(test_mask), pred);
        const double cfp_acc = confusion_matrix(p.test_labels, pred).accuracy();
        CHECK(cfp_acc > 0.65);
        // depth clustering removes background with large e_Re: it beats e_Re alone here, as on the drive
        CHECK(cfp_acc > slot_acc);
        // rule thresholds are the same decisions in either space
        if (scaling == FeatureScaling::Log1p) CHECK(slot.threshold() == Approx(std::log1p(slot.threshold_px2())));
    }
}

TEST_CASE("rule fits are identical for a fixed seed", "[baselines][synthetic]") {
    const Parts a = synthetic_parts(11), b = synthetic_parts(11);
    PointSlotLike s1(error_scaling(FeatureScaling::Log1p)), s2(error_scaling(FeatureScaling::Log1p));
    s1.fit(a.train, a.train_labels);
    s2.fit(b.train, b.train_labels);
    CHECK(s1.threshold() == s2.threshold());
    EpipolarOnly e1, e2;
    e1.fit(a.train, a.train_labels);
    e2.fit(b.train, b.train_labels);
    CHECK(e1.threshold() == e2.threshold());
    CHECK(test_accuracy(s1, a) == test_accuracy(s2, b));
}

TEST_CASE("CfpLike on a PointBatch clusters the whole boxes, also for a subset", "[baselines][cfp]") {
    const Parts p = synthetic_parts(5);
    const BoxGroups groups = box_groups(p.ds);
    const PointBatch all = make_point_batch(p.ds);
    REQUIRE(all.has_box_context);
    CfpLike cfp(error_scaling(FeatureScaling::Log1p), {}, 20.0, 0.0);
    // the whole file: the batch form equals the BoxContext form
    std::vector<std::uint8_t> direct(all.size()), batch_labels(all.size()), mask(all.size());
    cfp.classify(all.errors.view(), groups.view(), direct);
    cfp.classify(all, batch_labels);
    CHECK(direct == batch_labels);
    cfp.object_mask(groups.view(), mask);
    std::size_t background = 0;
    for (auto m : mask) background += m == 0;
    CHECK(background > 0);
    CHECK(background < all.size() / 2);
    // a test part: its points are judged against the clustering of their whole boxes
    PointBatch test;
    PointBatchBuilder{}.select(all, p.split.test, test);
    std::vector<std::uint8_t> test_mask, expected;
    cfp.object_mask(test, test_mask);
    for (auto r : p.split.test) expected.push_back(mask[r]);
    CHECK(test_mask == expected);
    // no box context: the rule alone
    PointBatch plain;
    PointBatchBuilder{}.build(all.errors.view(), {}, all.depth_m, {}, {}, plain);
    cfp.object_mask(plain, test_mask);
    CHECK(std::count(test_mask.begin(), test_mask.end(), std::uint8_t{1}) == static_cast<std::ptrdiff_t>(all.size()));
    Rng rng(1);
    CHECK_THROWS_AS(cfp.fit(plain, p.ds.labels(), plain, p.ds.labels(), rng), InvalidArgument);
}

TEST_CASE("CfpLike::fit searches the clustering grid by training accuracy", "[baselines][cfp]") {
    const Parts p = synthetic_parts(5);
    const PointBatch all = make_point_batch(p.ds);
    PointBatch train;
    PointBatchBuilder{}.select(all, p.split.train, train);
    CfpLike cfp(error_scaling(FeatureScaling::Log1p));
    Rng rng(3);
    cfp.fit(train, p.train_labels, train, p.train_labels, rng);
    // no grid cell beats the chosen one on the training part
    for (double eps : cfp.fit_grid().eps_m)
        for (std::size_t min_pts : cfp.fit_grid().min_pts) {
            CfpLike other(error_scaling(FeatureScaling::Log1p), CfpLikeConfig{eps, min_pts, 0.5, CfpCombine::And});
            std::vector<std::uint8_t> mask;
            other.object_mask(train, mask);
            CHECK(other.fit_thresholds(train.errors.view(), mask, p.train_labels) <= cfp.train_accuracy());
        }
    const auto params = cfp.params();
    REQUIRE(params.size() == 9);
    CHECK(params[0].name == "eps_m");
    CHECK(std::get<double>(params[0].value) == cfp.config().eps_m);
}
