// Box-context features: from dataset rows and from a live frame (DepthFilter) give the same
// numbers; hand-checked values.

#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/box_context.hpp>
#include <mlpslam/stages/depth_filter.hpp>

#include <cmath>
#include <vector>

using namespace mlpslam;

namespace {

LabelledDataset two_box_frame() {
    LabelledDataset ds;
    ds.extra_columns = {"track"};
    Rng rng(42);
    auto add = [&](int track, float u_lo, float u_hi, float depth, std::size_t n) {
        for (std::size_t k = 0; k < n; ++k) {
            LabelledPoint p;
            p.id1 = 4;
            p.id2 = 5;
            p.u2 = static_cast<float>(rng.uniform(u_lo, u_hi));
            p.v2 = static_cast<float>(rng.uniform(100.0, 180.0));
            p.u1 = p.u2 - 1.0f;
            p.v1 = p.v2;
            p.z1 = k % 5 == 4 ? static_cast<float>(depth + rng.uniform(5.0, 30.0))
                              : static_cast<float>(depth + 0.3 * rng.normal());
            p.e_intensity = static_cast<float>(rng.uniform(0.0, 50.0));
            p.e_epipolar_px = static_cast<float>(rng.uniform(0.0, 3.0));
            p.e_reprojection_px2 = static_cast<float>(rng.uniform(0.0, 400.0));
            ds.append(p, std::vector<std::string>{std::to_string(track)});
        }
    };
    add(7, 100.0f, 220.0f, 12.0f, 23);
    add(9, 500.0f, 640.0f, 25.0f, 17);
    LabelledPoint no_depth;  // a point without depth in box 7
    no_depth.id1 = 4, no_depth.id2 = 5, no_depth.u2 = 150.0f, no_depth.v2 = 140.0f, no_depth.z1 = 0.0f;
    ds.append(no_depth, std::vector<std::string>{"7"});
    return ds;
}

}  // namespace

TEST_CASE("box context: dataset rows and a live frame give the same features", "[baselines][box_context]") {
    const LabelledDataset ds = two_box_frame();
    const FeatureBatch from_rows = box_context_features(ds);
    REQUIRE(from_rows.dims() == kBoxContextFeatureCount);
    REQUIRE(from_rows.count() == ds.size());

    std::vector<Correspondence> points(ds.size());
    for (std::size_t i = 0; i < ds.size(); ++i) {
        const auto& r = ds.rows[i];
        points[i].u1 = r.u1, points[i].v1 = r.v1, points[i].depth1_m = r.z1, points[i].u2 = r.u2, points[i].v2 = r.v2;
    }
    // boxes: the extent of each track's points, plus a margin that does not overlap the other
    std::vector<ObjectBox> boxes{{ObjectClass::Car, 7, 1.0f, {90.0f, 90.0f, 230.0f, 190.0f}},
                                 {ObjectClass::Cyclist, 9, 1.0f, {490.0f, 90.0f, 650.0f, 190.0f}}};
    FrameData frame;
    frame.correspondences = points;
    frame.boxes = boxes;
    DepthFilter filter;
    filter.process(frame);
    // the errors the generator would have written for the in-box points (the rows' own)
    REQUIRE(frame.errors.size() == ds.size());
    for (std::size_t i = 0; i < ds.size(); ++i)
        frame.errors[i] = ErrorFeature{ds.rows[i].e_intensity, ds.rows[i].e_epipolar_px, ds.rows[i].e_reprojection_px2, 0};
    FeatureBatch from_frame;
    BoxContextFeatures features;
    features.compute(frame, filter.box_stats(), from_frame);
    REQUIRE(from_frame.dims() == kBoxContextFeatureCount);
    REQUIRE(from_frame.count() == ds.size());
    for (std::size_t d = 0; d < kBoxContextFeatureCount; ++d)
        for (std::size_t i = 0; i < ds.size(); ++i) {
            INFO("feature " << kBoxContextFeatureNames[d] << " point " << i);
            CHECK(from_frame(d, i) == Approx(from_rows(d, i)).margin(1e-5));
        }
    // the box's median errors are the box's, the same for each of its points, and not zero here
    const std::size_t re_row = static_cast<std::size_t>(BoxContextFeature::BoxReprojection);
    CHECK(from_rows(re_row, 0) > 0.0f);
    CHECK(from_rows(re_row, 0) == from_rows(re_row, 1));
    // the z-score is what DepthFilter thresholds: |z| > eta <=> Background
    const std::size_t z_row = static_cast<std::size_t>(BoxContextFeature::DepthZ);
    for (std::size_t i = 0; i < ds.size(); ++i) {
        if (!points[i].has_depth1()) continue;
        CHECK((std::abs(from_rows(z_row, i)) > 1.2f) == (frame.labels[i] == PointLabel::Background));
    }
    // with the detector's rectangle instead of the points' extent
    FeatureBatch rect;
    features.compute(frame, filter.box_stats(), rect, BoxPositionReference::Rectangle);
    const std::size_t u_row = static_cast<std::size_t>(BoxContextFeature::BoxU);
    CHECK(rect(u_row, 0) == Approx((points[0].u2 - 90.0f) / 140.0f));
}

TEST_CASE("box context: hand-checked values", "[baselines][box_context]") {
    // one box: depths 10, 11, 12, 13 and one without depth; u 0..40
    const std::vector<std::uint32_t> group{0, 0, 0, 0, 0, BoxContext::kNoGroup};
    const std::vector<float> depth{10, 11, 12, 13, -1, 5};
    const std::vector<float> u{0, 10, 20, 40, 30, 0}, v{0, 0, 0, 0, 0, 0};
    FeatureBatch out;
    BoxContextFeatures{}.compute({group, depth}, u, v, out);
    const double sigma = std::sqrt(1.25);  // population std of 10..13
    CHECK(out(0, 0) == Approx((10.0 - 11.5) / sigma));
    CHECK(out(1, 0) == Approx((10.0 - 11.5) / (1.4826 * 1.0)));  // MAD of 10..13 about 11.5 is 1
    CHECK(out(2, 1) == Approx(0.25));
    CHECK(out(3, 1) == Approx(0.5));  // zero height
    CHECK(out(4, 3) == 13.0f);
    CHECK(out(5, 2) == 5.0f);
    CHECK(out(0, 4) == 0.0f);  // no depth: z-scores 0
    CHECK(out(4, 4) == 0.0f);
    for (std::size_t d = 0; d < kBoxContextFeatureCount; ++d) CHECK(out(d, 5) == 0.0f);  // in no box
    // appended after the errors
    FeatureBatch errors(3, 6), joined;
    errors(2, 3) = 7.0f;
    const std::vector<BoxContextFeature> sel{BoxContextFeature::DepthZ, BoxContextFeature::DepthM};
    append_box_context(errors, out, sel, joined);
    CHECK(joined.dims() == 5);
    CHECK(joined(2, 3) == 7.0f);
    CHECK(joined(4, 3) == 13.0f);
    CHECK(parse_box_context_feature("box_v") == BoxContextFeature::BoxV);
    CHECK_THROWS_AS(parse_box_context_feature("nope"), InvalidArgument);
    CHECK_THROWS_WITH(parse_box_context_feature("nope"), Catch::Contains("box_e_re") && Catch::Contains("box_e_d"));

    // the box's median errors, over its points with a depth: e_Re 3, 0, 8, 15 (and 1000 for the
    // point without depth, left out) -> log1p of 0, 3, 8, 15: median (log 4 + log 9) / 2;
    // e_D 0.5, 2, 1, 4 -> 1.5; without errors both are 0
    const std::size_t re = static_cast<std::size_t>(BoxContextFeature::BoxReprojection);
    const std::size_t ed = static_cast<std::size_t>(BoxContextFeature::BoxEpipolar);
    CHECK(out(re, 0) == 0.0f);
    CHECK(out(ed, 0) == 0.0f);
    FeatureBatch e(3, 6), with_errors;
    const float re_values[] = {3, 0, 8, 15, 1000, 50}, ed_values[] = {0.5f, 2, 1, 4, 9, 9};
    for (std::size_t i = 0; i < 6; ++i) e(kReprojectionFeature, i) = re_values[i], e(kEpipolarFeature, i) = ed_values[i];
    BoxContextFeatures{}.compute({group, depth}, u, v, with_errors, e.view());
    for (std::size_t i = 0; i < 5; ++i) {
        INFO("point " << i);
        CHECK(with_errors(re, i) == Approx((std::log(4.0) + std::log(9.0)) / 2.0));
        CHECK(with_errors(ed, i) == Approx(1.5));
        for (std::size_t d = 0; d < re; ++d) CHECK(with_errors(d, i) == out(d, i));  // the others unchanged
    }
    CHECK(with_errors(re, 5) == 0.0f);  // in no box
    FeatureBatch short_errors(3, 5);
    CHECK_THROWS_WITH(BoxContextFeatures{}.compute({group, depth}, u, v, with_errors, short_errors.view()),
                      Catch::Contains("5 error columns"));
}

TEST_CASE("box grouping needs the track column", "[baselines][box_context]") {
    LabelledDataset ds;
    ds.source = "x.csv";
    ds.append(LabelledPoint{});
    try {
        (void)box_groups(ds);
        FAIL("no exception");
    } catch (const DataError& e) {
        CHECK(std::string(e.what()).find("'track'") != std::string::npos);
        CHECK(std::string(e.what()).find("x.csv") != std::string::npos);
    }
    const auto syn = testing::make_synthetic_dataset({.seed = 2, .frames = 3});
    const auto g = box_groups(syn);
    CHECK(g.group_count == 3 * 8);
}
