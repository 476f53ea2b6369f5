// The local map's per-keyframe work beside a tracking step's projection search, on the tests'
// synthetic street (tests/map_world.hpp: 1,500 points, every fifth without stereo, 0.8 m a frame,
// keyframes often; the map after 30 frames). Eigen only.
//
// BM_ProjectionSearch: the local window's points searched in the next frame (a tracking step's
//   projection search; the baseline).
// BM_PointFusion: PointFuser::fuse for the newest keyframe (run --fuse-points), on a copy of the
//   map made outside the timing.
// BM_FarStereoCheck: FarStereoCheck::measure on the newest keyframe's local-BA window (run after
//   every local BA on the tracking thread).
// BM_ReleaseKeypoints: LocalMap::release_unobserved_keypoints of one keyframe (once per keyframe).
// Counters: x_search = this row's median / the projection search's median, the latter timed
// again inside the same benchmark (median of 21), so the ratio is of this run.

#include "../tests/map_world.hpp"

#include <mlpslam/map.hpp>
#include <mlpslam/statistics.hpp>

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

using namespace mlpslam;
using namespace mlpslam::test;

namespace {

struct Street {
    SyntheticWorld world{1500, 5};
    LocalMap map{kCamera, LocalMapConfig{}};
    MapFrame next;         // frame 30 at its true pose, unmatched
    MapId newest = kNoMapId;
};

const Street& street() {
    static const Street s = [] {
        Street out;
        LocalMapTrackerConfig config;
        config.keyframes.reference_ratio_first = config.keyframes.reference_ratio = 0.9;
        config.map.release_keypoints_after_keyframes = 0;  // every keyframe whole, for the release row
        LocalMapTracker tracker(kCamera, config);
        NoBundleAdjustment no_ba;
        std::vector<std::size_t> previous, current;
        for (std::size_t t = 0; t < 30; ++t) {
            MapFrame f = out.world.frame(t, SyntheticWorld::pose(t), current);
            for (std::size_t k = 0; k < current.size(); ++k)
                if (current[k] % 5 == 0) {  // every fifth world point without stereo: never a map point
                    f.keypoints[k].depth_m = 0.0f;
                    f.keypoints[k].right_u = std::numeric_limits<float>::quiet_NaN();
                }
            (void)tracker.track(f, pairs_of(previous, current), SyntheticWorld::pose(t), no_ba);
            previous = current;
        }
        out.map = tracker.map();
        out.newest = out.map.last_keyframe();
        out.next = out.world.frame(30, SyntheticWorld::pose(30), current);
        out.next.camera_from_world = SyntheticWorld::pose(30);
        return out;
    }();
    return s;
}

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// One projection search of the window's points in the next frame, ms.
double search_once(LocalMap& map, LocalWindow& window, ProjectionSearch& search) {
    static std::size_t index = 30;
    MapFrame f = street().next;
    f.index = ++index;  // a new frame each time: the window and the search mark their points per frame
    const auto t0 = Clock::now();
    window.collect(map, f, map.last_keyframe());
    search.index(f);
    benchmark::DoNotOptimize(search.search(map, window.points(), f));
    return ms_since(t0);
}

double search_median_ms() {
    LocalMap map = street().map;
    LocalWindow window;
    ProjectionSearch search;
    std::vector<double> t;
    for (int r = 0; r < 21; ++r) t.push_back(search_once(map, window, search));
    return median_in_place(std::span<double>(t));
}

void report(benchmark::State& state, std::vector<double>& ms) {
    const double median = median_in_place(std::span<double>(ms));
    state.counters["ms_median"] = median;
    state.counters["x_search"] = median / search_median_ms();
}

void BM_ProjectionSearch(benchmark::State& state) {
    LocalMap map = street().map;
    LocalWindow window;
    ProjectionSearch search;
    std::vector<double> ms;
    for (auto _ : state) ms.push_back(search_once(map, window, search));
    state.counters["points"] = static_cast<double>(window.points().size());
    report(state, ms);
}

void BM_PointFusion(benchmark::State& state) {
    PointFusionConfig config;
    config.enabled = true;
    PointFuser fuser(config);
    LocalWindow window;
    std::vector<double> ms;
    FusionStats stats;
    for (auto _ : state) {
        state.PauseTiming();
        LocalMap map = street().map;
        state.ResumeTiming();
        const auto t0 = Clock::now();
        stats = fuser.fuse(map, street().newest, window);
        ms.push_back(ms_since(t0));
    }
    state.counters["keyframes"] = static_cast<double>(stats.keyframes);
    state.counters["merged"] = static_cast<double>(stats.merged);
    state.counters["added"] = static_cast<double>(stats.added);
    report(state, ms);
}

void BM_FarStereoCheck(benchmark::State& state) {
    LocalMap map = street().map;
    LocalWindow window;
    BundleWindow bundle;
    BundleProblem problem;
    bundle.fill(map, street().newest, window, problem);
    FarStereoCheck check;
    std::vector<double> ms;
    FarStereoMeasurement m;
    for (auto _ : state) {
        const auto t0 = Clock::now();
        m = check.measure(map, bundle.point_ids());
        ms.push_back(ms_since(t0));
    }
    state.counters["window_points"] = static_cast<double>(bundle.point_ids().size());
    state.counters["far_points_measured"] = static_cast<double>(m.points);
    report(state, ms);
}

void BM_ReleaseKeypoints(benchmark::State& state) {
    std::vector<double> ms;
    std::size_t freed = 0;
    for (auto _ : state) {
        state.PauseTiming();
        LocalMap map = street().map;
        state.ResumeTiming();
        const auto t0 = Clock::now();
        freed = map.release_unobserved_keypoints(street().newest - 5);
        ms.push_back(ms_since(t0));
    }
    state.counters["freed"] = static_cast<double>(freed);
    report(state, ms);
}

}  // namespace

BENCHMARK(BM_ProjectionSearch)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PointFusion)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FarStereoCheck)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReleaseKeypoints)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
