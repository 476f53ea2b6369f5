// Keyframe culling with Ceres local BA, inline and on a BundleThread, on the synthetic street of
// map_world.hpp: the map keeps tracking, every BA is written back, and no observation, window or BA
// problem names a culled keyframe (test_keyframe_culling.cpp has the rule itself).
#include "map_world.hpp"

// Ceres' headers bring glog, whose CHECK macro would replace Catch's: include them first and
// let Catch define CHECK (docs/local_ba.md).
#include <mlpslam/ceres/local_ba.hpp>
#undef CHECK

#include <catch2/catch.hpp>

#include <mlpslam/map/bundle_thread.hpp>
#include <mlpslam/map/tracker.hpp>

#include <cstddef>
#include <vector>

using namespace mlpslam;
using namespace mlpslam::test;

namespace {

struct BaRun {
    double final_m = 0;
    std::size_t keyframes = 0, culled = 0, adjusted = 0, finished = 0;
    bool all_ok = true;
};

template <class Adjuster>
BaRun drive(LocalMapTracker& tracker, Adjuster& adjuster) {
    const SyntheticWorld world(1500, 11);
    std::vector<std::size_t> previous, current;
    MapFrame f;
    BaRun out;
    constexpr std::size_t kFrames = 30;
    for (std::size_t t = 0; t < kFrames; ++t) {
        f = world.frame(t, SyntheticWorld::pose(t), current);
        RigidMotion predicted = SyntheticWorld::pose(t);
        if (t > 0) predicted.translation += Eigen::Vector3d(0.02, -0.01, 0.05);
        const MapTrackReport& r = tracker.track(f, pairs_of(previous, current), predicted, adjuster);
        out.all_ok = out.all_ok && r.ok;
        out.keyframes += r.keyframe;
        out.culled += r.culled_keyframes;
        out.finished += r.ba_finished;
        out.adjusted += r.bundle_adjusted;
        previous = current;
    }
    if (tracker.finish_mapping(adjuster)) {
        ++out.finished;
        out.adjusted += tracker.last_report().bundle_adjusted;
    }
    const Eigen::Vector3d estimated = f.camera_from_world.inverse().translation;
    const Eigen::Vector3d truth = SyntheticWorld::pose(kFrames - 1).inverse().translation;
    out.final_m = (estimated - truth).norm();
    const LocalMap& map = tracker.map();
    std::size_t to_bad = 0;
    for (const MapPoint& p : map.points())
        for (const MapObservation& o : p.observations) to_bad += map.keyframe(o.keyframe).bad;
    CHECK(to_bad == 0);
    CHECK(map.culled_keyframe_count() == out.culled);
    return out;
}

LocalMapTrackerConfig culling_config() {
    LocalMapTrackerConfig config;
    config.keyframes.reference_ratio_first = config.keyframes.reference_ratio = 0.9;  // keyframes often
    // ... even while a background BA runs (mapping busy): at least every second frame, so that
    // the background run has culling candidates whatever the worker's timing.
    config.keyframes.max_frames = 2;
    config.culling.enabled = true;
    return config;
}

}  // namespace

TEST_CASE("keyframe culling with inline and background local BA keeps the synthetic street on track",
          "[map][culling][local_ba]") {
    CeresLocalBundleAdjuster ba;
    LocalMapTracker inline_tracker(kCamera, culling_config());
    const BaRun in = drive(inline_tracker, ba);
    LocalMapTracker background_tracker(kCamera, culling_config());
    BundleThread background(ba);
    const BaRun bg = drive(background_tracker, background);
    CHECK_FALSE(background.busy());
    for (const BaRun* r : {&in, &bg}) {
        INFO(r->keyframes << " keyframes, " << r->culled << " culled, " << r->adjusted << " BAs succeeded, final error "
                          << r->final_m << " m");
        CHECK(r->all_ok);
        CHECK(r->culled > 0);
        CHECK(r->finished == r->keyframes);       // every keyframe's BA was written back
        CHECK(r->adjusted == r->keyframes - 1);   // the first keyframe alone has nothing to move
        CHECK(r->final_m < 0.05);
    }
}
