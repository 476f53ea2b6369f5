// What keeps a long drive's map bounded (map/local_map.hpp, map/point_fusion.hpp): old keyframes'
// unused keypoints released, retired points' slots reused, duplicate points fused and merged, the
// keypoint grid both searches use, and the map's own memory count.

#include "map_checks.hpp"
#include "map_world.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/map.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <tuple>
#include <vector>

using namespace mlpslam;
using namespace mlpslam::test;

namespace {

// Runs the tracker over `frames` frames of `world` (keyframes often, no BA) and returns the
// poses of every frame. Every fifth world point has no stereo depth: its keypoints never become
// map points.
std::vector<RigidMotion> track_street(LocalMapTracker& tracker, const SyntheticWorld& world, std::size_t frames) {
    NoBundleAdjustment no_ba;
    std::vector<std::size_t> previous, current;
    std::vector<RigidMotion> poses;
    for (std::size_t t = 0; t < frames; ++t) {
        const RigidMotion truth = SyntheticWorld::pose(t);
        MapFrame f = world.frame(t, truth, current);
        for (std::size_t k = 0; k < current.size(); ++k)
            if (current[k] % 5 == 0) {
                f.keypoints[k].depth_m = 0.0f;
                f.keypoints[k].right_u = std::numeric_limits<float>::quiet_NaN();
            }
        RigidMotion predicted = truth;
        if (t > 0) predicted.translation += Eigen::Vector3d(0.02, -0.01, 0.05);
        const auto pairs = pairs_of(previous, current);
        (void)tracker.track(f, pairs, predicted, no_ba);
        poses.push_back(f.camera_from_world);
        previous = current;
    }
    return poses;
}

LocalMapTrackerConfig often() {
    LocalMapTrackerConfig c;
    c.keyframes.reference_ratio_first = c.keyframes.reference_ratio = 0.9;
    return c;
}

}  // namespace

TEST_CASE("old keyframes keep only their observing keypoints, and the trajectory is the same bits", "[map][memory]") {
    const SyntheticWorld world(1500, 5);
    LocalMapTrackerConfig kept = often();
    kept.map.release_keypoints_after_keyframes = 0;  // never
    LocalMapTrackerConfig released = often();
    released.map.release_keypoints_after_keyframes = 3;
    LocalMapTracker a(kCamera, kept), b(kCamera, released);
    const auto pa = track_street(a, world, 40);
    const auto pb = track_street(b, world, 40);
    for (std::size_t t = 0; t < pa.size(); ++t) {
        CHECK(pa[t].rotation == pb[t].rotation);
        CHECK(pa[t].translation == pb[t].translation);
    }
    const LocalMap& ma = a.map();
    const LocalMap& mb = b.map();
    REQUIRE(ma.keyframes().size() == mb.keyframes().size());
    REQUIRE(mb.keyframes().size() > 6);
    const std::size_t newest = mb.last_keyframe();
    std::size_t released_count = 0;
    for (const KeyFrame& k : mb.keyframes()) {
        const bool old = k.id + 3 <= newest;
        CHECK(k.keypoints_released == old);
        if (!old) continue;
        ++released_count;
        for (const MapId p : k.map_points) CHECK(p != kNoMapId);
        CHECK(k.keypoints.size() == k.map_points.size());
        CHECK(k.excluded.size() == k.keypoints.size());
        CHECK(k.keypoints.size() < ma.keyframe(k.id).keypoints.size());
    }
    CHECK(released_count > 3);
    check_map_consistent(mb);
    // the same points, each observed at the same pixels
    REQUIRE(ma.points().size() == mb.points().size());
    for (std::size_t i = 0; i < ma.points().size(); ++i) {
        const MapPoint& p = ma.points()[i];
        const MapPoint& q = mb.points()[i];
        REQUIRE(p.bad == q.bad);
        CHECK(p.position_world == q.position_world);
        REQUIRE(p.observations.size() == q.observations.size());
        for (std::size_t o = 0; o < p.observations.size(); ++o) {
            const MapKeypoint& kp = ma.keyframe(p.observations[o].keyframe).keypoints[p.observations[o].keypoint];
            const MapKeypoint& kq = mb.keyframe(q.observations[o].keyframe).keypoints[q.observations[o].keypoint];
            CHECK(kp.u == kq.u);
            CHECK(kp.v == kq.v);
            CHECK(kp.descriptor == kq.descriptor);
        }
    }
    const MapMemory mem_a = map_memory(ma), mem_b = map_memory(mb);
    CHECK(mem_b.keypoints < mem_a.keypoints);
    CHECK(mem_b.keyframe_bytes < mem_a.keyframe_bytes);
    CHECK(mem_b.point_slots == mem_a.point_slots);
    CHECK(mem_b.observations == mem_a.observations);
    // releasing again, or a keyframe already released, frees nothing
    LocalMap copy = mb;
    CHECK(copy.release_unobserved_keypoints(0) == 0);
}

TEST_CASE("a retired point's slot holds a new point from the keyframe after next on", "[map][memory]") {
    LocalMap map(kCamera, LocalMapConfig{});
    const SyntheticWorld world(300, 3);
    std::vector<std::size_t> source;
    MapFrame f0 = world.frame(0, SyntheticWorld::pose(0), source);
    map.add_keyframe(f0, true);
    const std::size_t slots = map.points().size();
    REQUIRE(slots > 20);
    map.retire(3);
    map.retire(7);
    CHECK(map.point(3).bad);
    const std::size_t good_before = map.good_point_count();
    // keyframe 1 (nothing matched: every stereo keypoint a new point) appends: the slots retired
    // since the last insertion wait one more keyframe
    MapFrame f1 = world.frame(1, SyntheticWorld::pose(1), source);
    map.add_keyframe(f1, false);
    CHECK(map.point(3).bad);
    CHECK(map.point(7).bad);
    const std::size_t created1 = map.last_created_points();
    CHECK(map.points().size() == slots + created1);
    CHECK(map.good_point_count() == good_before + created1);
    // keyframe 2 takes them first
    MapFrame f2 = world.frame(2, SyntheticWorld::pose(2), source);
    map.add_keyframe(f2, false);
    const std::size_t created2 = map.last_created_points();
    REQUIRE(created2 >= 2);
    CHECK(map.points().size() == slots + created1 + created2 - 2);
    for (const MapId id : {MapId{3}, MapId{7}}) {
        const MapPoint& p = map.point(id);
        CHECK_FALSE(p.bad);
        CHECK(p.id == id);
        CHECK(p.first_keyframe == 2);
        CHECK(p.dynamic_votes == 0);
        REQUIRE(p.observations.size() == 1);
        CHECK(p.observations[0].keyframe == 2);
    }
    // keyframe 0 no longer refers to the retired points
    for (const MapId p : map.keyframe(0).map_points) CHECK((p == kNoMapId || map.point(p).first_keyframe == 0));
    check_map_consistent(map);
    // the recently created list holds each point once: culling retires and counts them once
    const std::size_t retired_before = map.retired_point_count();
    const std::size_t culled = map.cull_recent_points(2);
    CHECK(map.retired_point_count() == retired_before + culled);
}

TEST_CASE("merge_point moves the observations, keeps one per keyframe and retires the duplicate", "[map][fusion]") {
    LocalMap map(kCamera, LocalMapConfig{});
    const SyntheticWorld world(200, 4);
    std::vector<std::size_t> s0, s1;
    MapFrame f0 = world.frame(0, SyntheticWorld::pose(0), s0);
    map.add_keyframe(f0, true);
    MapFrame f1 = world.frame(1, SyntheticWorld::pose(1), s1);
    map.add_keyframe(f1, true);  // every point again: duplicates of keyframe 0's
    // world point w seen in both keyframes: its two map points
    std::size_t w = 0, k0 = 0, k1 = 0;
    bool found = false;
    for (std::size_t i = 0; i < s0.size() && !found; ++i)
        for (std::size_t j = 0; j < s1.size() && !found; ++j)
            if (s0[i] == s1[j]) w = s0[i], k0 = i, k1 = j, found = true;
    REQUIRE(found);
    (void)w;
    const MapId a = map.keyframe(0).map_points[k0];
    const MapId b = map.keyframe(1).map_points[k1];
    REQUIRE(a != b);
    const int weight = map.point(a).observation_weight + map.point(b).observation_weight;
    map.merge_point(b, a);
    CHECK(map.point(b).bad);
    CHECK(map.point(a).observations.size() == 2);
    CHECK(map.point(a).observation_weight == weight);
    CHECK(map.keyframe(1).map_points[k1] == a);
    CHECK(map.point(a).visible == 2);
    // a keyframe that already observes the kept point loses the duplicate's keypoint
    const MapId c = map.keyframe(1).map_points[(k1 + 1) % s1.size()];
    REQUIRE(c != a);
    map.merge_point(c, a);
    CHECK(map.point(c).bad);
    CHECK(map.point(a).observations.size() == 2);
    CHECK(map.keyframe(1).map_points[(k1 + 1) % s1.size()] == kNoMapId);
    check_map_consistent(map);
}

TEST_CASE("fusion finds the points a new keyframe created twice, and leaves refused keypoints alone", "[map][fusion]") {
    LocalMap map(kCamera, LocalMapConfig{});
    const SyntheticWorld world(600, 6);
    std::vector<std::size_t> s0, s1;
    MapFrame f0 = world.frame(0, SyntheticWorld::pose(0), s0);
    f0.camera_from_world = SyntheticWorld::pose(0);
    // keypoints 0..9 of keyframe 0 were refused by the filters
    for (std::size_t k = 0; k < 10 && k < f0.excluded.size(); ++k) f0.excluded[k] = 1;
    map.add_keyframe(f0, true);
    MapFrame f1 = world.frame(1, SyntheticWorld::pose(1), s1);
    f1.camera_from_world = SyntheticWorld::pose(1);
    // keyframe 1 tracked every other common point; the rest become duplicates
    std::size_t duplicates = 0;
    for (std::size_t j = 0; j < s1.size(); ++j)
        for (std::size_t i = 0; i < s0.size(); ++i) {
            if (s0[i] != s1[j] || map.keyframe(0).map_points[i] == kNoMapId) continue;
            if (j % 2 == 0) f1.map_points[j] = map.keyframe(0).map_points[i];
            else ++duplicates;
        }
    REQUIRE(duplicates > 50);
    map.add_keyframe(f1, false);
    LocalWindow window;
    PointFuser off;
    CHECK(off.fuse(map, 1, window).merged == 0);
    PointFusionConfig on;
    on.enabled = true;
    PointFuser fuser(on);
    const FusionStats stats = fuser.fuse(map, 1, window);
    CHECK(stats.keyframes == 1);
    CHECK(stats.merged >= duplicates * 9 / 10);
    CHECK(stats.merged <= duplicates);
    // every world point both keyframes see is one map point, observed by both
    std::size_t one = 0, common = 0;
    for (std::size_t j = 0; j < s1.size(); ++j)
        for (std::size_t i = 0; i < s0.size(); ++i) {
            if (s0[i] != s1[j] || map.keyframe(0).excluded[i] != 0) continue;
            ++common;
            one += map.keyframe(0).map_points[i] != kNoMapId && map.keyframe(0).map_points[i] == map.keyframe(1).map_points[j];
        }
    CHECK(one >= common * 9 / 10);
    // the refused keypoints still observe nothing
    for (std::size_t k = 0; k < 10; ++k) CHECK(map.keyframe(0).map_points[k] == kNoMapId);
    check_map_consistent(map);
}

TEST_CASE("the tracker with fusion and culling keeps tracking the synthetic street in fewer keyframes", "[map][fusion]") {
    const SyntheticWorld world(1500, 5);
    LocalMapTrackerConfig plain = often();
    LocalMapTrackerConfig bounded = often();
    bounded.fusion.enabled = true;
    bounded.culling.enabled = true;
    LocalMapTracker a(kCamera, plain), b(kCamera, bounded);
    (void)track_street(a, world, 40);
    const auto pb = track_street(b, world, 40);
    double worst_m = 0.0;
    for (std::size_t t = 0; t < pb.size(); ++t)
        worst_m = std::max(worst_m, (pb[t] * SyntheticWorld::pose(t).inverse()).translation.norm());
    CHECK(worst_m < 1e-3);
    CHECK(b.map().live_keyframe_count() < a.map().live_keyframe_count());
    check_map_consistent(b.map());
}

TEST_CASE("PointFusionConfig names the setting it refuses", "[map][fusion]") {
    PointFusionConfig c;
    c.radius_px = 0.0;
    CHECK_THROWS_WITH(PointFuser(c), Catch::Contains("radius_px"));
    c = {};
    c.max_hamming = 300;
    CHECK_THROWS_WITH(PointFuser(c), Catch::Contains("max_hamming"));
    c = {};
    c.distance_margin = 1.0;
    CHECK_THROWS_WITH(PointFuser(c), Catch::Contains("distance_margin"));
}

TEST_CASE("the keypoint grid visits every keypoint near a point", "[map]") {
    std::vector<MapKeypoint> keypoints;
    for (int i = 0; i < 500; ++i) {
        MapKeypoint k;
        k.u = static_cast<float>((i * 37) % kWidth) + 0.5f;
        k.v = static_cast<float>((i * 53) % kHeight) + 0.25f;
        keypoints.push_back(k);
    }
    KeypointGrid grid(16);
    grid.index(keypoints, kWidth, kHeight);
    for (const auto& [u, v, r] : {std::tuple{100.0, 100.0, 10.0}, std::tuple{0.0, 0.0, 40.0},
                                  std::tuple{1199.0, 369.0, 25.0}, std::tuple{600.0, 180.0, 3.0}}) {
        std::vector<int> seen(keypoints.size(), 0);
        grid.for_each_near(u, v, r, [&](std::uint32_t i) { ++seen[i]; });
        for (std::size_t i = 0; i < keypoints.size(); ++i) {
            CHECK(seen[i] <= 1);
            if (std::abs(keypoints[i].u - u) <= r && std::abs(keypoints[i].v - v) <= r) CHECK(seen[i] == 1);
        }
    }
}
