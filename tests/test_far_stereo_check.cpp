// FarStereoCheck on the synthetic street of map_world.hpp (Eigen only): the far disparities'
// bias measured against ray-triangulated depths, the evidence over the last windows and the switch with its hysteresis,
// and the points it must leave out (too few views, too little parallax, a mover).

#include "map_world.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/map.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

using namespace mlpslam;
using namespace mlpslam::test;

namespace {

/// A map of `keyframes` keyframes on the synthetic street at the true poses (frame t = pose(step
/// x t)), every point matched in each keyframe that sees it, far disparities read `bias_px` short.
struct StreetMap {
    LocalMap map{kCamera};
    std::vector<MapId> point_ids;

    StreetMap(double bias_px, std::size_t keyframes, std::size_t step = 1, std::uint64_t seed = 3) {
        const SyntheticWorld world(1500, seed);
        const double close_m = map.close_depth_m();
        std::vector<MapId> of_world(world.points.size(), kNoMapId);
        std::vector<std::size_t> source;
        for (std::size_t k = 0; k < keyframes; ++k) {
            MapFrame f = with_far_disparity_bias(world.frame(k, SyntheticWorld::pose(step * k), source), close_m, bias_px);
            f.camera_from_world = SyntheticWorld::pose(step * k);
            for (std::size_t i = 0; i < source.size(); ++i) f.map_points[i] = of_world[source[i]];
            const MapId kf = map.add_keyframe(f, k == 0);
            for (std::size_t i = 0; i < source.size(); ++i)
                if (of_world[source[i]] == kNoMapId) of_world[source[i]] = map.keyframe(kf).map_points[i];
        }
        for (const MapId id : of_world)
            if (id != kNoMapId) point_ids.push_back(id);
    }
};

}  // namespace

TEST_CASE("far-stereo check: measures the far disparities' bias against ray-triangulated depths", "[map][far_stereo]") {
    for (const double bias : {0.0, 0.3, -0.2}) {
        StreetMap street(bias, 8, 2);
        FarStereoCheck check;
        const FarStereoMeasurement m = check.measure(street.map, street.point_ids);
        INFO("bias " << bias << " px: " << m.points << " points, measured " << m.bias_px << " px, relative "
                     << m.relative_depth_error);
        REQUIRE(m.points >= check.config().min_points);
        // read short: stereo minus triangulated disparity is -bias (exact views, exact poses)
        CHECK(m.bias_px == Approx(-bias).margin(0.01));
        if (bias > 0) CHECK(m.relative_depth_error > 0.0);  // stereo depths read long
        CHECK(m.counted);
    }
}

TEST_CASE("far-stereo check: decides on the median of the last windows, and gathers fresh evidence after a switch", "[map][far_stereo]") {
    StreetMap unbiased(0.0, 8, 2), biased(0.3, 8, 2), edge(0.17, 8, 2), two(0.0, 2);
    FarStereoCheck check;
    const std::size_t n = check.config().windows;
    CHECK_FALSE(check.trusted());  // mono until the map says otherwise
    for (std::size_t i = 0; i + 1 < n; ++i) {
        const FarStereoMeasurement m = check.measure(unbiased.map, unbiased.point_ids);
        CHECK(m.counted);
        CHECK(std::isnan(m.evidence_px));  // not enough windows yet
    }
    // a window with no far point to measure is no evidence
    CHECK_FALSE(check.measure(two.map, two.point_ids).counted);
    CHECK_FALSE(check.trusted());
    CHECK(check.measure(unbiased.map, unbiased.point_ids).evidence_px == Approx(0.0).margin(0.01));
    CHECK(check.trusted());
    CHECK(check.switches() == 1);
    // trusted: biased windows are a median of the last windows since the switch, one outlier is not
    for (std::size_t i = 0; i + 1 < n; ++i) check.measure(edge.map, edge.point_ids);  // 0.17 px: within distrust_px
    check.measure(biased.map, biased.point_ids);
    CHECK(check.trusted());
    for (std::size_t i = 0; i < n; ++i) check.measure(biased.map, biased.point_ids);
    CHECK_FALSE(check.trusted());
    CHECK(check.switches() == 2);
    CHECK(check.last().bias_px == Approx(-0.3).margin(0.01));
    // mono again: 0.17 px is not close enough to trust (trust_px 0.15)
    for (std::size_t i = 0; i < 2 * n; ++i) check.measure(edge.map, edge.point_ids);
    CHECK_FALSE(check.trusted());
}

TEST_CASE("far-stereo check: leaves out points with too few views, too little parallax, or that moved", "[map][far_stereo]") {
    // Two keyframes: no point has three views.
    StreetMap two(0.0, 2);
    FarStereoCheck check;
    CHECK(check.measure(two.map, two.point_ids).points == 0);
    CHECK(std::isnan(check.last().bias_px));

    // Keyframes 0.8 m apart over 4 frames: 2.4 m of baseline; a 6-degree parallax asks more than that
    // of the far points, so fewer qualify than with 8 keyframes 3 frames apart (16.8 m).
    StreetMap narrow(0.0, 4), wide(0.0, 8, 3);
    const std::size_t n_narrow = FarStereoCheck{}.measure(narrow.map, narrow.point_ids).points;
    const std::size_t n_wide = FarStereoCheck{}.measure(wide.map, wide.point_ids).points;
    INFO("qualifying far points: 4 keyframes 0.8 m apart " << n_narrow << ", 8 keyframes 2.4 m apart " << n_wide);
    CHECK(n_narrow < n_wide / 2);

    // A far point whose observations do not meet in one place (it moved) leaves by its RMS error.
    StreetMap moved(0.0, 8, 2);
    std::vector<MapId> far_ids;
    for (const MapId id : moved.point_ids)
        if ((moved.map.keyframe(0).camera_from_world * moved.map.point(id).position_world).z() > 25.0 &&
            moved.map.point(id).observations.size() >= 5)
            far_ids.push_back(id);
    REQUIRE(far_ids.size() > 10);
    const std::size_t before = FarStereoCheck{}.measure(moved.map, far_ids).points;
    for (const MapId id : far_ids) {
        // the newest view of each point slides 8 px to the right: the point moved across the view
        const MapObservation& o = moved.map.point(id).observations.back();
        moved.map.keyframe(o.keyframe).keypoints[o.keypoint].u += 8.0f;
    }
    CHECK(FarStereoCheck{}.measure(moved.map, far_ids).points < before / 4);

    // Disabled, it measures nothing and never trusts.
    FarStereoCheckConfig off;
    off.enabled = false;
    FarStereoCheck disabled(off);
    for (int i = 0; i < 5; ++i) CHECK(disabled.measure(two.map, two.point_ids).points == 0);
    CHECK_FALSE(disabled.trusted());
}

TEST_CASE("far-stereo check: refuses settings that cannot work", "[map][far_stereo]") {
    auto refused = [](auto edit) {
        FarStereoCheckConfig c;
        edit(c);
        CHECK_THROWS_AS(FarStereoCheck(c), InvalidArgument);
    };
    refused([](FarStereoCheckConfig& c) { c.min_views = 1; });
    refused([](FarStereoCheckConfig& c) { c.min_parallax_deg = 0.0; });
    refused([](FarStereoCheckConfig& c) { c.min_parallax_deg = std::nan(""); });
    refused([](FarStereoCheckConfig& c) { c.trust_px = 0.3; });  // above distrust_px
    refused([](FarStereoCheckConfig& c) { c.distrust_px = std::nan(""); });
    refused([](FarStereoCheckConfig& c) { c.windows = 0; });
    refused([](FarStereoCheckConfig& c) { c.windows = FarStereoCheckConfig::kMaxWindows + 1; });
    refused([](FarStereoCheckConfig& c) { c.max_rms_px = -1.0; });
    CHECK_NOTHROW(FarStereoCheck(FarStereoCheckConfig{}));
}
