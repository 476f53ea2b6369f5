// Keyframe culling (map/keyframe_culling.hpp, ORB-SLAM2's KeyFrameCulling) on constructed maps and
// on the synthetic street of map_world.hpp: which keyframes are redundant, which are never culled,
// what a culled keyframe leaves behind, and a tracker that keeps tracking with fewer keyframes.

#include "alloc_counter.hpp"
#include "map_checks.hpp"
#include "map_world.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/map.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

using namespace mlpslam;
using namespace mlpslam::test;

namespace {

// Keypoint of point `i` of a constructed map: its own pixel, descriptor and depth.
MapKeypoint keypoint_of(std::size_t i, float depth_m, int octave) {
    MapKeypoint k;
    k.u = 20.0f + 10.0f * static_cast<float>(i % 100);
    k.v = 20.0f + 10.0f * static_cast<float>(i / 100);
    k.depth_m = depth_m;
    k.right_u = k.u - static_cast<float>(kCamera.bf() / depth_m);
    k.octave = octave;
    k.descriptor.fill(static_cast<std::uint8_t>(i));
    return k;
}

struct Seen {
    std::size_t point = 0;   // index into ConstructedMap::ids (creation order)
    float depth_m = 8.0f;
    int octave = 0;
};

// A map built keyframe by keyframe from lists of (point, depth, octave): a point seen for the
// first time becomes a new map point of that keyframe, a point seen before is matched.
struct ConstructedMap {
    LocalMap map{kCamera, LocalMapConfig{}};
    std::vector<MapId> ids;  // map point of each constructed point

    MapId add(const std::vector<Seen>& seen) {
        MapFrame f;
        f.index = map.keyframes().size();
        f.width = kWidth;
        f.height = kHeight;
        f.camera_from_world.translation = Eigen::Vector3d(0.0, 0.0, -0.5 * static_cast<double>(f.index));
        for (const Seen& s : seen) f.keypoints.push_back(keypoint_of(s.point, s.depth_m, s.octave));
        f.reset_matches();
        for (std::size_t k = 0; k < seen.size(); ++k)
            if (seen[k].point < ids.size()) f.map_points[k] = ids[seen[k].point];
        const MapId kf = map.add_keyframe(f, map.empty());
        // record which map point each constructed point seen for the first time became (new
        // points may take retired points' slots)
        std::size_t fresh = 0;
        for (std::size_t k = 0; k < seen.size(); ++k) {
            if (seen[k].point < ids.size() && ids[seen[k].point] != kNoMapId) continue;
            ++fresh;
            if (ids.size() <= seen[k].point) ids.resize(seen[k].point + 1, kNoMapId);
            ids[seen[k].point] = map.keyframe(kf).map_points[k];
        }
        REQUIRE(map.last_created_points() == fresh);
        return kf;
    }
};

std::vector<Seen> range(std::size_t first, std::size_t count, float depth_m = 8.0f, int octave = 0) {
    std::vector<Seen> out;
    for (std::size_t i = first; i < first + count; ++i) out.push_back({i, depth_m, octave});
    return out;
}

std::vector<Seen> operator+(std::vector<Seen> a, const std::vector<Seen>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

KeyFrameCullingConfig enabled() {
    KeyFrameCullingConfig c;
    c.enabled = true;
    return c;
}

}  // namespace

TEST_CASE("a keyframe whose close points three other keyframes see at its scale is redundant", "[map][culling]") {
    // Points 0..99 (8 m) are seen by keyframes 0..4 at octave 0.
    ConstructedMap m;
    for (int k = 0; k < 5; ++k) m.add(range(0, 100));
    const KeyFrameCuller culler(enabled());
    for (MapId kf = 0; kf < 5; ++kf) CHECK(culler.redundant(m.map, kf));  // four others see every point

    SECTION("more than 90 % of its close points must be redundant") {
        ConstructedMap a, b;
        for (ConstructedMap* c : {&a, &b}) c->add(range(0, 100)), c->add(range(0, 100));
        a.add(range(0, 100) + range(100, 15));  // keyframe 2: 100 of 115 redundant (87 %)
        b.add(range(0, 100) + range(100, 10));  // keyframe 2: 100 of 110 redundant (91 %)
        for (ConstructedMap* c : {&a, &b}) c->add(range(0, 100) + range(100, 15)), c->add(range(0, 100));
        CHECK_FALSE(culler.redundant(a.map, 2));
        CHECK(culler.redundant(b.map, 2));
        // Keyframe 3 shares points 100.. with keyframe 2 alone: not redundant either.
        CHECK_FALSE(culler.redundant(a.map, 3));
    }
    SECTION("far points do not count, close ones seen by too few do") {
        ConstructedMap c;
        c.add(range(0, 100)), c.add(range(0, 100));
        c.add(range(0, 100) + range(100, 50, 40.0f));  // 50 far points (40 m > 18.9 m) of its own
        c.add(range(0, 100)), c.add(range(0, 100));
        CHECK(culler.redundant(c.map, 2));
        KeyFrameCullingConfig four = enabled();
        four.min_observers = 5;  // only four other keyframes exist
        CHECK_FALSE(KeyFrameCuller(four).redundant(c.map, 2));
    }
    SECTION("observers at a coarser scale than octave + 1 do not count") {
        ConstructedMap c;
        for (int k = 0; k < 5; ++k) c.add(range(0, 100, 8.0f, k == 2 ? 0 : 2));
        CHECK_FALSE(culler.redundant(c.map, 2));  // the others see it at octave 2 > 0 + 1
        CHECK(culler.redundant(c.map, 1));        // at octave 2, keyframes 0, 2, 3, 4 (octaves 2, 0, 2, 2) count
        ConstructedMap d;
        for (int k = 0; k < 5; ++k) d.add(range(0, 100, 8.0f, k == 2 ? 0 : 1));
        CHECK(culler.redundant(d.map, 2));  // octave 1 <= 0 + 1
    }
    SECTION("a keyframe without close stereo points is not redundant") {
        ConstructedMap c;
        for (int k = 0; k < 5; ++k) c.add(range(0, 100, 30.0f));
        CHECK_FALSE(culler.redundant(c.map, 2));
    }
}

TEST_CASE("cull takes the new keyframe's covisible keyframes one after the other, never the first, the newest "
          "or one in flight",
          "[map][culling]") {
    ConstructedMap m;
    for (int k = 0; k < 5; ++k) m.add(range(0, 100));
    LocalWindow window;

    SECTION("disabled: nothing") {
        KeyFrameCuller off;
        CHECK(off.cull(m.map, 4, window) == 0);
        CHECK(m.map.culled_keyframe_count() == 0);
    }
    SECTION("keyframe 1 goes, then 2 (three others left), then 3 keeps two others and stays") {
        KeyFrameCuller culler(enabled());
        CHECK(culler.cull(m.map, 4, window) == 2);
        CHECK(m.map.keyframe(1).bad);
        CHECK(m.map.keyframe(2).bad);
        CHECK_FALSE(m.map.keyframe(0).bad);  // redundant too, but the first keyframe stays
        CHECK_FALSE(m.map.keyframe(3).bad);
        CHECK_FALSE(m.map.keyframe(4).bad);
        CHECK(m.map.culled_keyframe_count() == 2);
        CHECK(m.map.live_keyframe_count() == 3);
        CHECK(m.map.keyframes().size() == 5);  // ids stay: the slots are kept
        check_map_consistent(m.map);
        // Warmed up, a cull that finds nothing more to cull allocates nothing.
        std::size_t again = 1, allocated = 1;
        bool three = true;
        {
            CountAllocations allocations;
            again = culler.cull(m.map, 4, window);
            three = culler.redundant(m.map, 3);
            allocated = allocations.count();
        }
        CHECK(again == 0);
        CHECK_FALSE(three);
        CHECK(allocated == 0);
    }
    SECTION("the keyframes of a BA in flight stay") {
        KeyFrameCuller culler(enabled());
        const std::vector<MapId> in_flight{1, 2};
        CHECK(culler.cull(m.map, 4, window, in_flight) == 1);
        CHECK(m.map.keyframe(3).bad);  // 0, 1, 2 and 4 still see every point
        CHECK_FALSE(m.map.keyframe(1).bad);
        CHECK_FALSE(m.map.keyframe(2).bad);
    }
    SECTION("the newest keyframe stays even when it is not the one just inserted") {
        KeyFrameCuller culler(enabled());
        CHECK(culler.redundant(m.map, 4));
        CHECK(culler.cull(m.map, 3, window) == 2);  // 1 and 2; 4 is the newest
        CHECK_FALSE(m.map.keyframe(4).bad);
        CHECK_FALSE(m.map.cull_keyframe(4));
        CHECK_FALSE(m.map.cull_keyframe(0));
        CHECK_FALSE(m.map.cull_keyframe(1));  // already culled
    }
}

TEST_CASE("a culled keyframe's points lose exactly its observations, and one left with one view is retired",
          "[map][culling]") {
    // Keyframe 1 sees points 0..99 with keyframes 0, 2, 3, 4, and points 100..104 with keyframe 3 alone.
    ConstructedMap m;
    m.add(range(0, 100));
    m.add(range(0, 100) + range(100, 5));
    m.add(range(0, 100));
    m.add(range(0, 100) + range(100, 5));
    m.add(range(0, 100));
    const KeyFrameCuller culler(enabled());
    REQUIRE(culler.redundant(m.map, 1));  // 100 of 105 (95 %)
    std::vector<std::vector<MapObservation>> before;
    std::vector<int> weight_before;
    for (const MapPoint& p : m.map.points()) before.push_back(p.observations), weight_before.push_back(p.observation_weight);
    const std::size_t good_before = m.map.good_point_count();
    REQUIRE(m.map.cull_keyframe(1));
    const KeyFrame& k1 = m.map.keyframe(1);
    CHECK(k1.bad);
    CHECK(k1.keypoints.capacity() == 0);
    CHECK(k1.map_points.capacity() == 0);
    CHECK(k1.excluded.capacity() == 0);
    for (std::size_t i = 0; i < 100; ++i) {
        const MapPoint& p = m.map.point(m.ids[i]);
        std::vector<MapObservation> expected;
        for (const MapObservation& o : before[p.id])
            if (o.keyframe != 1) expected.push_back(o);
        REQUIRE(p.observations.size() == expected.size());
        for (std::size_t k = 0; k < expected.size(); ++k) {
            CHECK(p.observations[k].keyframe == expected[k].keyframe);
            CHECK(p.observations[k].keypoint == expected[k].keypoint);
        }
        CHECK(p.observation_weight == weight_before[p.id] - 2);  // a stereo observation
        CHECK_FALSE(p.bad);
    }
    // Points 100..104: one stereo view (keyframe 3) left, weight 2: retired, their memory freed.
    for (std::size_t i = 100; i < 105; ++i) {
        const MapPoint& p = m.map.point(m.ids[i]);
        CHECK(p.bad);
        CHECK(p.observations.capacity() == 0);
    }
    CHECK(m.map.good_point_count() == good_before - 5);
    for (const MapId p : m.map.keyframe(3).map_points) CHECK((p == kNoMapId || !m.map.point(p).bad));
    check_map_consistent(m.map);
    CHECK(m.map.tracked_points(1, 1) == 0);
}

TEST_CASE("KeyFrameCullingConfig names the setting it refuses", "[map][culling]") {
    KeyFrameCullingConfig c;
    CHECK_NOTHROW(c.validate());
    c.redundant_ratio = 1.5;
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("redundant_ratio"));
    c = {};
    c.min_observers = 0;
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("min_observers"));
    c = {};
    c.octave_margin = -1;
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("octave_margin"));
    c = {};
    c.min_shared_points = 0;
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("min_shared_points"));
    LocalMapTrackerConfig t;
    t.culling.redundant_ratio = 0.0;
    CHECK_THROWS_WITH(LocalMapTracker(kCamera, t), Catch::Contains("redundant_ratio"));
}

namespace {

struct StreetRun {
    double worst_m = 0;            // worst position error of a tracked frame
    std::size_t keyframes = 0;     // keyframes inserted
    std::size_t live = 0;          // live keyframes at the end
    std::size_t culled = 0;        // culled, as the reports summed them
    bool all_ok = true;
};

StreetRun drive_street(bool cull, std::size_t frames) {
    const SyntheticWorld world(2500, 5);
    LocalMapTrackerConfig config;
    config.keyframes.reference_ratio_first = config.keyframes.reference_ratio = 0.9;  // keyframes often
    config.culling.enabled = cull;
    LocalMapTracker tracker(kCamera, config);
    NoBundleAdjustment no_ba;
    std::vector<std::size_t> previous, current;
    StreetRun out;
    for (std::size_t t = 0; t < frames; ++t) {
        const RigidMotion truth = SyntheticWorld::pose(t);
        MapFrame f = world.frame(t, truth, current);
        RigidMotion predicted = truth;
        if (t > 0) predicted.translation += Eigen::Vector3d(0.02, -0.01, 0.05);
        const MapTrackReport& r = tracker.track(f, pairs_of(previous, current), predicted, no_ba);
        out.all_ok = out.all_ok && r.ok;
        out.keyframes += r.keyframe;
        out.culled += r.culled_keyframes;
        if (t > 0) out.worst_m = std::max(out.worst_m, (f.camera_from_world * truth.inverse()).translation.norm());
        // No point the frame matched is observed by a culled keyframe.
        std::size_t to_bad = 0;
        for (const MapId p : f.map_points)
            if (p != kNoMapId)
                for (const MapObservation& o : tracker.map().point(p).observations) to_bad += tracker.map().keyframe(o.keyframe).bad;
        CHECK(to_bad == 0);
        previous = current;
    }
    const LocalMap& map = tracker.map();
    out.live = map.live_keyframe_count();
    CHECK(map.culled_keyframe_count() == out.culled);
    CHECK(out.live + out.culled == map.keyframes().size());
    CHECK_FALSE(map.keyframe(0).bad);
    CHECK_FALSE(map.keyframe(map.last_keyframe()).bad);
    check_map_consistent(map);
    // The local window and the BA window of the newest keyframe leave culled keyframes out.
    LocalMap copy = map;
    LocalWindow window;
    MapFrame f = world.frame(frames, SyntheticWorld::pose(frames), current);
    window.collect(copy, f, copy.last_keyframe());
    for (const MapId kf : window.keyframes()) CHECK_FALSE(copy.keyframe(kf).bad);
    std::vector<CovisibleKeyFrame> covisible;
    window.covisible(copy, copy.last_keyframe(), covisible);
    for (const CovisibleKeyFrame& c : covisible) CHECK_FALSE(copy.keyframe(c.keyframe).bad);
    BundleWindow bundle;
    BundleProblem problem;
    bundle.fill(copy, copy.last_keyframe(), window, problem);
    CHECK(problem.keyframe_poses.size() >= 2);
    for (const MapId kf : bundle.keyframe_ids()) CHECK_FALSE(copy.keyframe(kf).bad);
    return out;
}

}  // namespace

TEST_CASE("the tracker with keyframe culling keeps tracking the synthetic street with fewer keyframes",
          "[map][culling]") {
    constexpr std::size_t kFrames = 45;  // 36 m
    const StreetRun kept = drive_street(false, kFrames);
    const StreetRun culled = drive_street(true, kFrames);
    INFO("without culling: " << kept.keyframes << " keyframes, worst " << kept.worst_m << " m; with: "
                             << culled.keyframes << " inserted, " << culled.culled << " culled, " << culled.live
                             << " live, worst " << culled.worst_m << " m");
    CHECK(kept.all_ok);
    CHECK(culled.all_ok);
    CHECK(kept.culled == 0);
    CHECK(kept.live == kept.keyframes);
    CHECK(culled.culled > 0);
    CHECK(culled.live < kept.live);
    CHECK(kept.worst_m < 1e-3);
    CHECK(culled.worst_m < 1e-3);
}
