// The local map on synthetic data (Eigen only): the keyframe rule, map-point creation and the
// filters' exclusions, covisibility, culling, the projection search, dynamic votes, the BA
// window, and the tracker on a synthetic stereo sequence.

#include "alloc_counter.hpp"
#include "map_world.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/map.hpp>
#include <mlpslam/random.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace mlpslam;

using namespace mlpslam::test;

namespace {

MapKeypoint stereo_keypoint(float u, float v, float depth_m, std::uint8_t fill) {
    MapKeypoint k;
    k.u = u;
    k.v = v;
    k.depth_m = depth_m;
    k.right_u = u - static_cast<float>(kCamera.bf() / depth_m);
    k.descriptor.fill(fill);
    return k;
}

}  // namespace

TEST_CASE("keyframe decision follows ORB-SLAM2's stereo rules", "[map]") {
    const KeyFramePolicy policy;
    KeyFrameEvidence e;
    e.keyframes = 5;
    e.frames_since_last = 1;
    e.reference_tracked = 400;
    e.inliers = 350;  // above 0.75 x 400
    e.close_tracked = 200;
    e.close_untracked = 50;
    CHECK_FALSE(need_keyframe(policy, e));
    e.inliers = 290;  // under 0.75 x 400, mapping idle
    CHECK(need_keyframe(policy, e));
    KeyFramePolicy busy = policy;
    busy.mapping_idle = false;
    CHECK_FALSE(need_keyframe(busy, e));  // neither max_frames nor the weak ratio
    e.frames_since_last = 10;
    CHECK(need_keyframe(busy, e));        // max_frames = fps reached
    e.frames_since_last = 1;
    e.inliers = 350;
    e.close_tracked = 99;
    e.close_untracked = 71;               // close points needed
    CHECK(need_keyframe(busy, e));
    e.close_untracked = 70;
    CHECK_FALSE(need_keyframe(busy, e));
    e.inliers = 15;                       // too few inliers for any keyframe
    e.close_untracked = 200;
    CHECK_FALSE(need_keyframe(policy, e));
}

TEST_CASE("map points come from admitted stereo keypoints, close first, 100-point rule", "[map]") {
    LocalMapConfig config;
    config.far_points = false;
    LocalMap map(kCamera, config);
    MapFrame f;
    f.width = kWidth;
    f.height = kHeight;
    const double close = map.close_depth_m();  // 35 x 0.54 = 18.9 m
    CHECK(close == Approx(18.9));
    for (int i = 0; i < 50; ++i) f.keypoints.push_back(stereo_keypoint(100.0f + 10.0f * i, 100.0f, 5.0f + 0.1f * i, 1));
    for (int i = 0; i < 200; ++i) f.keypoints.push_back(stereo_keypoint(100.0f + 5.0f * i, 200.0f, 30.0f + 0.1f * i, 2));
    MapKeypoint mono;
    mono.u = 50;
    mono.v = 50;
    f.keypoints.push_back(mono);
    f.reset_matches();
    for (int i = 0; i < 10; ++i) f.excluded[static_cast<std::size_t>(i)] = 1;  // refused by the filters
    const MapId kf = map.add_keyframe(f, false);
    // 40 admitted close points, then far ones, nearest first, until more than 100 are observed.
    CHECK(map.last_created_points() == 101);
    const KeyFrame& k = map.keyframe(kf);
    for (int i = 0; i < 10; ++i) CHECK(k.map_points[static_cast<std::size_t>(i)] == kNoMapId);
    for (int i = 10; i < 50; ++i) CHECK(k.map_points[static_cast<std::size_t>(i)] != kNoMapId);
    CHECK(k.map_points[50] != kNoMapId);
    CHECK(k.map_points[50 + 61] == kNoMapId);
    CHECK(k.map_points.back() == kNoMapId);  // no depth, no point
    // A point sits where its keypoint back-projects.
    const MapPoint& p = map.point(k.map_points[10]);
    CHECK((p.position_world - kCamera.back_project(200.0, 100.0, 6.0)).norm() < 1e-5);
    CHECK(p.observation_weight == 2);

    // The first keyframe takes every admitted stereo point; excluded ones still never.
    LocalMap all(kCamera, config);
    all.add_keyframe(f, true);
    CHECK(all.last_created_points() == 240);
    LocalMap far(kCamera, LocalMapConfig{});
    far.add_keyframe(f, false);
    CHECK(far.last_created_points() == 240);
}

TEST_CASE("covisibility counts shared points, culling retires the weak ones", "[map]") {
    const SyntheticWorld world(300);
    LocalMap map(kCamera);
    std::vector<std::size_t> s0, s1;
    MapFrame f0 = world.frame(0, SyntheticWorld::pose(0), s0);
    const MapId k0 = map.add_keyframe(f0, true);
    MapFrame f1 = world.frame(1, SyntheticWorld::pose(1), s1);
    // Frame 1 observes 40 of keyframe 0's points.
    std::size_t shared = 0;
    for (const auto& [i0, i1] : pairs_of(s0, s1)) {
        if (shared == 40) break;
        f1.map_points[static_cast<std::size_t>(i1)] = map.keyframe(k0).map_points[static_cast<std::size_t>(i0)];
        ++shared;
    }
    const MapId k1 = map.add_keyframe(f1, false);
    LocalWindow window;
    std::vector<CovisibleKeyFrame> covisible;
    window.covisible(map, k1, covisible);
    REQUIRE(covisible.size() == 1);
    CHECK(covisible[0].keyframe == k0);
    CHECK(covisible[0].shared == 40);

    // A point seen often but found rarely goes at the next culling; so does a point that only
    // its own keyframe observes, two keyframes after its creation.
    const MapId seen_not_found = map.keyframe(k1).map_points[static_cast<std::size_t>(pairs_of(s0, s1).back().second)];
    REQUIRE(seen_not_found != kNoMapId);
    map.point(seen_not_found).visible = 20;
    map.point(seen_not_found).found = 4;
    const std::size_t before = map.good_point_count();
    const std::size_t culled = map.cull_recent_points(k1);
    CHECK(culled >= 1);
    CHECK(map.point(seen_not_found).bad);
    CHECK(map.good_point_count() == before - culled);
    // Two keyframes on, keyframe 0's points seen by no other keyframe are culled; the shared ones stay.
    MapFrame f2 = world.frame(2, SyntheticWorld::pose(2), s1);
    const MapId k2 = map.add_keyframe(f2, false);
    map.cull_recent_points(k2);
    std::size_t kept0 = 0;
    for (const MapId p : map.keyframe(k0).map_points) kept0 += p != kNoMapId;
    CHECK(kept0 == 40);
    for (const MapId p : map.keyframe(k0).map_points)
        if (p != kNoMapId) CHECK(map.point(p).observations.size() == 2);
}

TEST_CASE("projection search finds the right keypoint, refused keypoints get a vote instead", "[map]") {
    // Every keypoint is at level 0, so keep the points far enough for the predicted level to
    // stay at 0 or 1 over one frame.
    const SyntheticWorld world(400, 3, 10.0);
    LocalMap map(kCamera);
    std::vector<std::size_t> s0, s1;
    MapFrame f0 = world.frame(0, SyntheticWorld::pose(0), s0);
    const MapId k0 = map.add_keyframe(f0, true);
    RigidMotion truth = SyntheticWorld::pose(1);
    MapFrame f1 = world.frame(1, truth, s1);
    // Distractors 1.5 px away with different descriptors.
    Rng rng(9);
    const std::size_t real = f1.keypoints.size();
    for (std::size_t i = 0; i < real; ++i) {
        MapKeypoint k = f1.keypoints[i];
        k.u += 1.5f;
        k.descriptor = random_descriptor(rng);
        f1.keypoints.push_back(k);
    }
    f1.reset_matches();
    f1.excluded[0] = 1;
    // Predicted pose off by 2 cm and 0.03 degrees: about a pixel.
    RigidMotion predicted = truth;
    predicted.translation += Eigen::Vector3d(0.01, 0.0, 0.02);
    predicted.rotation = Eigen::AngleAxisd(0.0005, Eigen::Vector3d::UnitY()).toRotationMatrix() * predicted.rotation;
    f1.camera_from_world = predicted;
    std::vector<MapId> local;
    for (const MapId p : map.keyframe(k0).map_points)
        if (p != kNoMapId) local.push_back(p);
    ProjectionSearch search;
    search.index(f1);
    const ProjectionSearchStats stats = search.search(map, local, f1);
    CHECK(stats.matched > local.size() * 8 / 10);
    std::size_t right = 0, wrong = 0;
    for (std::size_t k = 0; k < f1.keypoints.size(); ++k) {
        if (f1.map_points[k] == kNoMapId) continue;
        const MapObservation& o = map.point(f1.map_points[k]).observations.front();
        const std::size_t source0 = s0[o.keypoint];
        (k < real && s1[k] == source0 ? right : wrong) += 1;
    }
    CHECK(wrong == 0);
    CHECK(right == stats.matched);
    CHECK(f1.map_points[0] == kNoMapId);
    CHECK(stats.dynamic_votes >= 1);

    // Warmed up, a search allocates nothing.
    f1.reset_matches();
    for (const MapId p : local) map.point(p).matched_in_frame = static_cast<std::size_t>(-1);
    search.index(f1);
    {
        test::CountAllocations allocations;
        search.search(map, local, f1);
        CHECK(allocations.count() == 0);
    }
}

TEST_CASE("the tracker follows a synthetic drive, refused keypoints never become map points and retire theirs",
          "[map]") {
    const SyntheticWorld world(1500, 5);
    LocalMapTrackerConfig config;
    config.keyframes.reference_ratio_first = config.keyframes.reference_ratio = 0.9;  // keyframes often
    LocalMapTracker tracker(kCamera, config);
    NoBundleAdjustment no_ba;
    std::vector<std::size_t> previous, current;
    // Points 0..99 start moving at frame 5: from then on the filters refuse their keypoints.
    auto refused = [](std::size_t point, std::size_t t) { return point < 100 && t >= 5; };
    // Points 100..149 are refused from the start: they must never become map points.
    auto never = [](std::size_t point) { return point >= 100 && point < 150; };
    std::vector<std::size_t> moving_seen(100, 0);  // frames from 5 on where a mover was in view
    double worst_m = 0.0;
    std::size_t keyframes = 0;
    for (std::size_t t = 0; t < 25; ++t) {
        const RigidMotion truth = SyntheticWorld::pose(t);
        MapFrame f = world.frame(t, truth, current);
        for (std::size_t k = 0; k < current.size(); ++k) f.excluded[k] = refused(current[k], t) || never(current[k]);
        // The prediction: truth disturbed (a frame-to-frame pose); frame 0 defines the world.
        RigidMotion predicted = truth;
        if (t > 0) predicted.translation += Eigen::Vector3d(0.02, -0.01, 0.05);
        for (const std::size_t i : current)
            if (refused(i, t) && t <= 8) ++moving_seen[i];
        const auto pairs = pairs_of(previous, current);
        const MapTrackReport& r = tracker.track(f, pairs, predicted, no_ba);
        CHECK(r.ok);
        keyframes += r.keyframe;
        const RigidMotion error = f.camera_from_world * truth.inverse();
        if (t > 0) worst_m = std::max(worst_m, error.translation.norm());
        for (std::size_t k = 0; k < current.size(); ++k)
            if (f.excluded[k] != 0) CHECK(f.map_points[k] == kNoMapId);
        previous = current;
    }
    CHECK(worst_m < 1e-3);
    CHECK(keyframes >= 3);
    // No map point sits on a never-admitted point, and the movers' points were retired.
    const LocalMap& map = tracker.map();
    std::size_t movers_alive = 0, movers_voted_out = 0;
    for (const KeyFrame& kf : map.keyframes())
        for (std::size_t k = 0; k < kf.keypoints.size(); ++k)
            if (kf.excluded[k] != 0) CHECK(kf.map_points[k] == kNoMapId);
    // Keyframe 0 saw the movers before they moved: the ones in view in frames 5..8 were
    // matched onto refused keypoints, voted out, and are gone.
    const KeyFrame& k0 = map.keyframe(0);
    std::vector<std::size_t> s0;
    (void)world.frame(0, SyntheticWorld::pose(0), s0);
    for (std::size_t k = 0; k < s0.size(); ++k) {
        if (s0[k] >= 100 || moving_seen[s0[k]] < 4) continue;
        if (k0.map_points[k] != kNoMapId) ++movers_alive;
    }
    for (const MapPoint& p : map.points())
        if (p.bad && p.dynamic_votes >= tracker.config().dynamic_votes_to_retire) ++movers_voted_out;
    CHECK(movers_alive == 0);
    CHECK(movers_voted_out > 0);
}

TEST_CASE("the BA window frees the newest keyframes, anchors the others, and drops outliers", "[map]") {
    const SyntheticWorld world(800, 7);
    LocalMapTrackerConfig tracker_config;
    tracker_config.keyframes.reference_ratio_first = tracker_config.keyframes.reference_ratio = 0.9;
    LocalMapTracker tracker(kCamera, tracker_config);
    NoBundleAdjustment no_ba;
    std::vector<std::size_t> previous, current;
    for (std::size_t t = 0; t < 30; ++t) {
        MapFrame f = world.frame(t, SyntheticWorld::pose(t), current);
        tracker.track(f, pairs_of(previous, current), SyntheticWorld::pose(t), no_ba);
        previous = current;
    }
    LocalMap map = tracker.map();
    REQUIRE(map.keyframes().size() >= 4);
    const MapId newest = map.last_keyframe();
    LocalWindow window;
    BundleWindowConfig config;
    config.free_keyframes = 3;
    BundleWindow bundle(config);
    BundleProblem problem;
    bundle.fill(map, newest, window, problem);
    REQUIRE(problem.keyframe_poses.size() >= 3);
    CHECK(bundle.keyframe_ids().front() == newest);
    std::size_t free = 0;
    for (std::size_t k = 0; k < problem.keyframe_fixed.size(); ++k) free += problem.keyframe_fixed[k] == 0;
    CHECK(free <= 3);
    CHECK(free >= 1);
    CHECK(free < problem.keyframe_poses.size());  // anchors exist
    for (const BundleObservation& o : problem.observations) {
        REQUIRE(o.keyframe < problem.keyframe_poses.size());
        REQUIRE(o.point < problem.points_world.size());
        // Observations are exact in this world: the problem reprojects with zero error.
        const Eigen::Vector3d x = problem.keyframe_poses[o.keyframe] * problem.points_world[o.point];
        CHECK((kCamera.project(x) - Eigen::Vector2d(o.u, o.v)).norm() < 1e-3);
    }
    // Write back a result with the first observation an outlier.
    BundleResult result;
    result.ok = true;
    result.observation_inlier.assign(problem.observations.size(), 1);
    result.observation_inlier[0] = 0;
    const MapId point = bundle.point_ids()[problem.observations[0].point];
    const std::size_t observations = map.point(point).observations.size();
    CHECK(bundle.apply(map, problem, result) == 1);
    CHECK((map.point(point).bad || map.point(point).observations.size() == observations - 1));
    // NoBundleAdjustment is a configuration: it says so and changes nothing.
    const BundleResult none = NoBundleAdjustment{}.adjust(problem);
    CHECK_FALSE(none.ok);
    CHECK_FALSE(none.failure.empty());
    static_assert(!kRunsBundleAdjustment<NoBundleAdjustment>);
}

TEST_CASE("far keypoints are mono observations of the BA window, close ones stay stereo", "[map]") {
    const SyntheticWorld world(1500, 11);
    const double close_m = LocalMapConfig{}.close_depth_baselines * kCamera.baseline_m;
    for (const bool far_mono : {true, false}) {
        LocalMapTrackerConfig config;
        config.map.far_observations_mono = far_mono;
        LocalMapTracker tracker(kCamera, config);
        NoBundleAdjustment no_ba;
        std::vector<std::size_t> previous, current;
        for (std::size_t t = 0; t < 12; ++t) {
            MapFrame f = with_far_disparity_bias(world.frame(t, SyntheticWorld::pose(t), current), close_m, 0.3);
            CHECK(tracker.track(f, pairs_of(previous, current), SyntheticWorld::pose(t), no_ba).ok);
            previous = current;
        }
        LocalMap map = tracker.map();
        LocalWindow window;
        BundleWindow bundle;
        BundleProblem problem;
        bundle.fill(map, map.last_keyframe(), window, problem);
        std::size_t far = 0, far_stereo = 0, close = 0, close_stereo = 0;
        for (std::size_t o = 0; o < problem.observations.size(); ++o) {
            const BundleObservation& b = problem.observations[o];
            const double z = (problem.keyframe_poses[b.keyframe] * problem.points_world[b.point]).z();
            if (z > 1.1 * close_m) ++far, far_stereo += b.is_stereo();
            if (z < 0.9 * close_m) ++close, close_stereo += b.is_stereo();
        }
        INFO("far_observations_mono " << far_mono << ": " << far << " far, " << close << " close observations");
        REQUIRE(far > 0);
        REQUIRE(close > 0);
        CHECK(close_stereo == close);
        CHECK(far_stereo == (far_mono ? 0 : far));
        MapKeypoint k = stereo_keypoint(100.0f, 100.0f, static_cast<float>(2.0 * close_m), 1);
        CHECK(map.is_stereo_observation(k) == !far_mono);
        k = stereo_keypoint(100.0f, 100.0f, static_cast<float>(0.5 * close_m), 1);
        CHECK(map.is_stereo_observation(k));
    }
}

TEST_CASE("representative descriptor is the one with the least median distance", "[map]") {
    // 0, 1, 2, 3, 4 bits set per byte: the middle one has the least median distance (ties b, d
    // come later in the list).
    OrbDescriptor a{}, b{}, c{}, d{}, e{};
    a.fill(0x00);
    b.fill(0x01);
    c.fill(0x03);
    d.fill(0x07);
    e.fill(0x0F);
    std::vector<const OrbDescriptor*> v{&a, &e, &c, &b, &d};
    DescriptorScratch scratch;
    CHECK(&representative_descriptor(v, scratch) == &c);
    const ScalePyramid pyramid;
    CHECK(pyramid.predict_level(10.0, 10.0) == 0);
    CHECK(pyramid.predict_level(10.0, 10.0 / 1.2 / 1.2) == 2);
    CHECK(pyramid.predict_level(10.0, 0.01) == 7);
}
