#pragma once
// Checks of a LocalMap's bookkeeping shared by the local-map tests (Catch2).

#include <catch2/catch.hpp>

#include <mlpslam/map.hpp>

namespace mlpslam::test {

/// Every good point's observations name good keyframes whose keypoint (in range) lists it back;
/// a retired point holds no observation; a culled keyframe holds nothing.
inline void check_map_consistent(const LocalMap& map) {
    for (const MapPoint& p : map.points()) {
        if (p.bad) {
            CHECK(p.observations.empty());
            continue;
        }
        for (const MapObservation& o : p.observations) {
            const KeyFrame& k = map.keyframe(o.keyframe);
            REQUIRE_FALSE(k.bad);
            REQUIRE(o.keypoint < k.keypoints.size());
            CHECK(k.map_points[o.keypoint] == p.id);
        }
    }
    for (const KeyFrame& kf : map.keyframes())
        if (kf.bad) CHECK((kf.keypoints.empty() && kf.map_points.empty() && kf.excluded.empty()));
}

}  // namespace mlpslam::test
