// PointBatch: built from dataset rows and from a live frame it holds the same numbers; the
// builder and every classifier's batch path allocate nothing once warmed up; the classifiers'
// concepts; named model inputs and the refusal of a batch that lacks one.

#include "alloc_counter.hpp"
#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/baselines.hpp>
#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/trainer.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/depth_filter.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace mlpslam;

static_assert(FittableClassifier<MlpBatchClassifier> && ScoringBatchClassifier<MlpBatchClassifier>);
static_assert(FittableClassifier<EpipolarOnly> && FittableClassifier<PointSlotLike> && FittableClassifier<CfpLike>);

namespace {

/// One frame of two boxes and a few points outside them, as dataset rows (track column) and as
/// correspondences with errors, after DepthFilter.
struct TwoBoxFrame {
    LabelledDataset ds;
    std::vector<Correspondence> points;
    std::vector<ObjectBox> boxes{{ObjectClass::Car, 7, 1.0f, {90.0f, 90.0f, 230.0f, 190.0f}},
                                 {ObjectClass::Cyclist, 9, 1.0f, {490.0f, 90.0f, 650.0f, 190.0f}}};
    FrameData frame;
    DepthFilter filter;

    explicit TwoBoxFrame(std::uint64_t seed = 42) {
        ds.extra_columns = {"track"};
        Rng rng(seed);
        auto add = [&](int track, float u_lo, float u_hi, float depth, std::size_t n) {
            for (std::size_t k = 0; k < n; ++k) {
                LabelledPoint p;
                p.id1 = 4, p.id2 = 5;
                p.u2 = static_cast<float>(rng.uniform(u_lo, u_hi));
                p.v2 = static_cast<float>(rng.uniform(100.0, 180.0));
                p.u1 = p.u2 - 1.0f, p.v1 = p.v2;
                p.z1 = k % 5 == 4 ? static_cast<float>(depth + rng.uniform(5.0, 30.0))
                                  : static_cast<float>(depth + 0.3 * rng.normal());
                p.e_intensity = static_cast<float>(rng.uniform(0.0, 100.0));
                p.e_epipolar_px = static_cast<float>(rng.uniform(0.0, 2.0));
                p.e_reprojection_px2 = static_cast<float>(rng.uniform(0.0, 30.0));
                p.label = k % 3 == 0 ? 1 : 0;
                ds.append(p, std::vector<std::string>{std::to_string(track)});
            }
        };
        add(7, 100.0f, 220.0f, 12.0f, 23);
        add(9, 500.0f, 640.0f, 25.0f, 17);
        points.resize(ds.size());
        for (std::size_t i = 0; i < ds.size(); ++i) {
            const auto& r = ds.rows[i];
            points[i].u1 = r.u1, points[i].v1 = r.v1, points[i].depth1_m = r.z1, points[i].u2 = r.u2, points[i].v2 = r.v2;
        }
        frame.correspondences = points;
        frame.boxes = boxes;
        filter.process(frame);
        for (std::size_t i = 0; i < ds.size(); ++i) {
            const auto& r = ds.rows[i];
            frame.errors[i] = {r.e_intensity, r.e_epipolar_px, r.e_reprojection_px2, kErrorFlagNone};
        }
    }
};

}  // namespace

TEST_CASE("PointBatch from dataset rows and from a live frame hold the same points", "[point_batch]") {
    TwoBoxFrame f;
    const PointBatch rows = make_point_batch(f.ds);
    REQUIRE(rows.has_box_context);
    REQUIRE(rows.size() == f.ds.size());
    CHECK(rows.group_depths.group_count() == 2);

    PointBatch live;
    PointBatchBuilder builder;
    builder.build(f.frame, f.filter.box_stats(), live, FramePoints::All);
    REQUIRE(live.size() == rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        INFO("point " << i);
        for (std::size_t d = 0; d < kErrorFeatureCount; ++d) CHECK(live.errors(d, i) == rows.errors(d, i));
        for (std::size_t d = 0; d < kBoxContextFeatureCount; ++d)
            CHECK(live.box_context(d, i) == Approx(rows.box_context(d, i)).margin(1e-5));
        CHECK(live.group[i] == rows.group[i]);  // both number the boxes 7, 9 as 0, 1
        CHECK(live.depth_m[i] == rows.depth_m[i]);
    }
    for (std::size_t g = 0; g < 2; ++g) {
        const auto a = live.group_depths.depths(g), b = rows.group_depths.depths(g);
        CHECK(std::vector<float>(a.begin(), a.end()) == std::vector<float>(b.begin(), b.end()));
    }

    // the candidates only: DepthFilter's background is left out, the clustering still sees it
    PointBatch candidates;
    builder.build(f.frame, f.filter.box_stats(), candidates);
    std::size_t expected = 0;
    for (auto l : f.frame.labels) expected += l == PointLabel::Candidate;
    REQUIRE(candidates.size() == expected);
    REQUIRE(expected < rows.size());
    CHECK(candidates.group_depths.depth_m == live.group_depths.depth_m);
    CfpLike cfp(error_scaling(FeatureScaling::Log1p), CfpLikeConfig{1.0, 3, 0.5, CfpCombine::And}, 5.0, 0.0);
    std::vector<std::uint8_t> all_labels(rows.size()), cand_labels(candidates.size());
    cfp.classify(rows, all_labels);
    cfp.classify(candidates, cand_labels);
    for (std::size_t k = 0; k < candidates.size(); ++k) CHECK(cand_labels[k] == all_labels[candidates.source_index[k]]);
}

TEST_CASE("PointBatch builder and the classifiers' batch paths allocate nothing once warm", "[point_batch][alloc]") {
    TwoBoxFrame f;
    const PointBatch rows = make_point_batch(f.ds);
    const auto labels = f.ds.labels();
    Rng rng(5);
    MlpFitConfig config;
    config.trainer.hidden = {8};
    config.trainer.epochs = 3;
    config.context = {BoxContextFeature::DepthZ, BoxContextFeature::BoxU};
    MlpBatchClassifier mlp_plus(config);
    mlp_plus.fit(rows, labels, rows, labels, rng);
    config.context.clear();
    MlpBatchClassifier mlp(config);
    mlp.fit(rows, labels, rows, labels, rng);
    PointSlotLike slot(error_scaling(FeatureScaling::Log1p));
    slot.fit(rows, labels, rows, labels, rng);
    CfpLike cfp(error_scaling(FeatureScaling::Log1p));
    cfp.fit(rows, labels, rows, labels, rng);

    PointBatchBuilder builder;
    PointBatch batch;
    std::vector<std::uint8_t> out(rows.size());
    std::vector<float> scores(rows.size());
    auto one_frame = [&] {
        builder.build(f.frame, f.filter.box_stats(), batch);
        mlp_plus.classify(batch, out);
        mlp.classify_and_score(batch, out, scores);
        slot.classify(batch, out);
        cfp.classify(batch, out);
        cfp.dynamic_score(batch, scores);
    };
    one_frame();  // warm-up
    test::CountAllocations count;
    for (int k = 0; k < 3; ++k) one_frame();
    CHECK(count.count() == 0);
}

TEST_CASE("model inputs: named, gathered from a batch, refused when the batch lacks one", "[point_batch][mlp]") {
    TwoBoxFrame f;
    const PointBatch with = make_point_batch(f.ds);
    LabelledDataset no_track = f.ds;
    no_track.extra_columns.clear();
    no_track.extra_values.clear();
    const PointBatch without = make_point_batch(no_track);
    CHECK_FALSE(without.has_box_context);

    const ClassifierInputs plus(error_and_context_names(std::vector{BoxContextFeature::DepthRobustZ}));
    CHECK(plus.names() == std::vector<std::string>{"e_I", "e_D", "e_Re", "depth_robust_z"});
    FeatureBatch scratch;
    const FeatureView v = plus.gather(with, scratch);
    REQUIRE(v.dims == 4);
    for (std::size_t i = 0; i < with.size(); ++i) {
        CHECK(v(2, i) == with.errors(2, i));
        CHECK(v(3, i) == with.box_context(static_cast<std::size_t>(BoxContextFeature::DepthRobustZ), i));
    }
    CHECK_THROWS_WITH(plus.require(without), Catch::Contains("'depth_robust_z'") && Catch::Contains("track"));
    CHECK_NOTHROW(ClassifierInputs(error_and_context_names({})).require(without));
    CHECK_THROWS_WITH(ClassifierInputs(default_mlp_input_names(4)), Catch::Contains("'input4'"));
    CHECK(parse_box_context_features("depth_z,box_v") ==
          std::vector<BoxContextFeature>{BoxContextFeature::DepthZ, BoxContextFeature::BoxV});
    CHECK_THROWS_AS(parse_box_context_features("depth_z,depth_z"), InvalidArgument);
    CHECK_THROWS_AS(parse_box_context_features(""), InvalidArgument);

    // a trained mlp+ names its inputs in the model, and refuses a batch without box context
    Rng rng(2);
    MlpFitConfig config;
    config.trainer.hidden = {8};
    config.trainer.epochs = 2;
    config.context = {BoxContextFeature::DepthRobustZ};
    MlpBatchClassifier mlp(config);
    const auto labels = f.ds.labels();
    mlp.fit(with, labels, with, labels, rng);
    CHECK(mlp.model().inputs == plus.names());
    std::vector<std::uint8_t> out(with.size());
    CHECK_THROWS_WITH(mlp.classify(without, out), Catch::Contains("'depth_robust_z'"));
    FeatureBatch rows;
    const FeatureView model_rows = model_input_rows(mlp.model(), with, rows);
    CHECK(model_rows.dims == 4);
    CHECK(model_rows(3, 5) == v(3, 5));
    CHECK_THROWS_WITH(model_input_rows(mlp.model(), without, rows), Catch::Contains("'depth_robust_z'"));
    MlpBatchClassifier loaded(mlp.model());
    std::vector<std::uint8_t> a(with.size()), b(with.size());
    mlp.classify(with, a);
    loaded.classify(with, b);
    CHECK(a == b);
}

TEST_CASE("MlpBatchClassifier trains exactly as train_mlp with the same generator", "[point_batch][mlp]") {
    const auto ds = testing::make_synthetic_dataset({.seed = 4, .frames = 4});
    const PointBatch all = make_point_batch(ds);
    const auto labels = ds.labels();
    MlpFitConfig config;
    config.trainer.hidden = {16};
    config.trainer.epochs = 4;
    MlpBatchClassifier mlp(config);
    Rng rng(11);
    mlp.fit(all, labels, all, labels, rng);
    TrainerConfig direct = config.trainer;
    direct.seed = 11;
    const auto s = error_scaling(FeatureScaling::Log1p);
    const TrainingResult r = train_mlp(all.errors, labels, all.errors, labels, {s.begin(), s.end()}, direct);
    REQUIRE(mlp.model().layers.size() == r.model.layers.size());
    for (std::size_t l = 0; l < r.model.layers.size(); ++l) CHECK(mlp.model().layers[l].weights == r.model.layers[l].weights);
    CHECK(mlp.best_epoch() == r.best_epoch);
}
