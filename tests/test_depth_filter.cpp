// DepthFilter: the DFM rule, overlapping boxes, empty boxes, sigma 0, invalid depths.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <cmath>
#include <limits>
#include <vector>

using namespace mlpslam;

namespace {

struct Run {
    std::vector<PointLabel> labels;
    std::vector<int> box;
    std::vector<BoxDepthStats> stats;
};

Run run(const std::vector<Correspondence>& pts, const std::vector<ObjectBox>& boxes, DepthFilterConfig cfg = {}) {
    DepthFilter f(cfg);
    Run r;
    r.labels.resize(pts.size());
    r.box.resize(pts.size());
    f.apply(pts, boxes, r.labels, r.box);
    r.stats.assign(f.box_stats().begin(), f.box_stats().end());
    return r;
}

Correspondence at(float u, float v, float depth) {
    Correspondence c;
    c.u1 = u;
    c.v1 = v;
    c.u2 = u;
    c.v2 = v;
    c.depth1_m = depth;
    return c;
}

ObjectBox box(float x0, float y0, float x1, float y1, int track = 0) {
    return {ObjectClass::Car, track, 1.0f, {x0, y0, x1, y1}};
}

}  // namespace

TEST_CASE("depth filter: far points in a box are background, the rest candidates") {
    // Nine points on a car at ~10 m and one wall point at 30 m: mu = 12, sigma = 6, 1.2 sigma = 7.2.
    std::vector<Correspondence> pts;
    for (int i = 0; i < 9; ++i) pts.push_back(at(10.0f + static_cast<float>(i), 10.0f, 9.6f + 0.1f * static_cast<float>(i)));
    pts.push_back(at(20.0f, 10.0f, 30.0f));
    pts.push_back(at(500.0f, 10.0f, 30.0f));  // outside every box
    const auto r = run(pts, {box(0, 0, 100, 100)});
    double sum = 0, sum2 = 0;
    for (int i = 0; i < 10; ++i) sum += pts[static_cast<std::size_t>(i)].depth1_m;
    const double mu = sum / 10;
    for (int i = 0; i < 10; ++i) sum2 += std::pow(pts[static_cast<std::size_t>(i)].depth1_m - mu, 2);
    const double sigma = std::sqrt(sum2 / 10);
    REQUIRE(r.stats.size() == 1);
    CHECK(r.stats[0].points == 10);
    CHECK(r.stats[0].valid_depths == 10);
    CHECK(r.stats[0].mean_m == Approx(mu));
    CHECK(r.stats[0].stddev_m == Approx(sigma));
    CHECK(r.stats[0].filtered);
    for (int i = 0; i < 9; ++i) CHECK(r.labels[static_cast<std::size_t>(i)] == PointLabel::Candidate);
    CHECK(r.labels[9] == PointLabel::Background);
    CHECK(r.labels[10] == PointLabel::Outside);
    CHECK(r.box[10] == -1);
    CHECK(r.box[0] == 0);
}

TEST_CASE("depth filter: eta and n_min are settable") {
    std::vector<Correspondence> pts;
    for (int i = 0; i < 4; ++i) pts.push_back(at(10.0f + static_cast<float>(i), 10.0f, 10.0f));
    pts.push_back(at(20.0f, 10.0f, 40.0f));
    // 5 valid depths = n_min: filtered; the 40 m point is 2 sigma away.
    CHECK(run(pts, {box(0, 0, 100, 100)}).labels[4] == PointLabel::Background);
    // n_min 6: the box passes every point on.
    const auto r6 = run(pts, {box(0, 0, 100, 100)}, {1.2, 6});
    CHECK_FALSE(r6.stats[0].filtered);
    for (auto l : r6.labels) CHECK(l == PointLabel::Candidate);
    // eta 2.5: 2 sigma is no longer far enough.
    CHECK(run(pts, {box(0, 0, 100, 100)}, {2.5, 5}).labels[4] == PointLabel::Candidate);
    CHECK_THROWS_AS(DepthFilter(DepthFilterConfig{0.0, 5}), InvalidArgument);
    CHECK_THROWS_AS(DepthFilter(DepthFilterConfig{std::numeric_limits<double>::quiet_NaN(), 5}), InvalidArgument);
}

TEST_CASE("depth filter: a point in two overlapping boxes goes to the smaller box only") {
    std::vector<Correspondence> pts;
    // Big box 0..200, small box 50..100 inside it. Points at u 60..64 are in both.
    for (int i = 0; i < 5; ++i) pts.push_back(at(60.0f + static_cast<float>(i), 50.0f, 8.0f));
    for (int i = 0; i < 5; ++i) pts.push_back(at(150.0f + static_cast<float>(i), 50.0f, 25.0f));
    const auto r = run(pts, {box(0, 0, 200, 200, 1), box(50, 0, 100, 200, 2)});
    for (int i = 0; i < 5; ++i) CHECK(r.box[static_cast<std::size_t>(i)] == 1);
    for (int i = 5; i < 10; ++i) CHECK(r.box[static_cast<std::size_t>(i)] == 0);
    CHECK(r.stats[0].points == 5);
    CHECK(r.stats[1].points == 5);
    CHECK(r.stats[0].mean_m == Approx(25.0));  // the small box's near points do not pull the big box's mean
    CHECK(r.stats[1].mean_m == Approx(8.0));
    // Equal areas: the lower index wins.
    const auto tie = run({at(10, 10, 5)}, {box(0, 0, 20, 20), box(5, 5, 25, 25)});
    CHECK(tie.box[0] == 0);
}

TEST_CASE("depth filter: empty boxes, invalid boxes, no boxes, no points") {
    const auto none = run({at(10, 10, 5)}, {});
    CHECK(none.labels[0] == PointLabel::Outside);
    const auto empty_box = run({at(10, 10, 5)}, {box(100, 100, 200, 200)});
    CHECK(empty_box.stats[0].points == 0);
    CHECK(empty_box.stats[0].mean_m == 0.0);
    CHECK_FALSE(empty_box.stats[0].filtered);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const auto invalid = run({at(10, 10, 5)}, {box(nan, 0, 100, 100), box(0, 0, 0, 100), box(50, 0, 40, 100)});
    CHECK(invalid.labels[0] == PointLabel::Outside);
    const auto no_points = run({}, {box(0, 0, 10, 10)});
    CHECK(no_points.labels.empty());
    CHECK(no_points.stats.size() == 1);
    // A box partly outside the image works like any other.
    const auto partial = run({at(2, 2, 5)}, {box(-50, -50, 10, 10)});
    CHECK(partial.labels[0] == PointLabel::Candidate);
}

TEST_CASE("depth filter: all depths equal (sigma 0) makes no point background") {
    std::vector<Correspondence> pts;
    for (int i = 0; i < 8; ++i) pts.push_back(at(10.0f + static_cast<float>(i), 10.0f, 12.0f));
    const auto r = run(pts, {box(0, 0, 100, 100)});
    CHECK(r.stats[0].stddev_m == 0.0);
    CHECK(r.stats[0].filtered);
    for (auto l : r.labels) CHECK(l == PointLabel::Candidate);
}

TEST_CASE("depth filter: invalid depths are never counted and never background") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<Correspondence> pts;
    for (int i = 0; i < 5; ++i) pts.push_back(at(10.0f + static_cast<float>(i), 10.0f, 10.0f + 0.1f * static_cast<float>(i)));
    for (float d : {0.0f, -4.0f, nan, inf, -inf}) pts.push_back(at(30.0f, 10.0f, d));
    const auto r = run(pts, {box(0, 0, 100, 100)});
    CHECK(r.stats[0].points == 10);
    CHECK(r.stats[0].valid_depths == 5);
    CHECK(std::isfinite(r.stats[0].mean_m));
    CHECK(r.stats[0].mean_m == Approx(10.2));
    for (std::size_t i = 5; i < pts.size(); ++i) CHECK(r.labels[i] == PointLabel::Candidate);
    // Only invalid depths: nothing to filter, every point passes on.
    std::vector<Correspondence> bad;
    for (int i = 0; i < 6; ++i) bad.push_back(at(10.0f, 10.0f, nan));
    const auto rb = run(bad, {box(0, 0, 100, 100)});
    CHECK(rb.stats[0].valid_depths == 0);
    CHECK_FALSE(rb.stats[0].filtered);
    for (auto l : rb.labels) CHECK(l == PointLabel::Candidate);
}

TEST_CASE("depth filter: non-finite pixels fall in no box") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    Correspondence c = at(10, 10, 5);
    c.u2 = nan;
    const auto r = run({c}, {box(0, 0, 100, 100)});
    CHECK(r.labels[0] == PointLabel::Outside);
}
