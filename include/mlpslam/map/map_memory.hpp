#pragma once
/// @file map/map_memory.hpp
/// MapMemory and map_memory(): what a LocalMap holds in memory, for the reports of a long run
/// (run --json local_map.memory; docs/local_map.md "A bounded map"). Eigen only.

#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/types.hpp>

#include <cstddef>

namespace mlpslam {

/// What a LocalMap holds in memory, counted from its vectors' capacities (map_memory).
struct MapMemory {
    std::size_t keyframes = 0;      ///< stored, culled ones too
    std::size_t keypoints = 0;      ///< held by the keyframes
    std::size_t point_slots = 0;    ///< map points stored, retired ones whose slots are not reused yet too
    std::size_t observations = 0;   ///< of the points not retired
    std::size_t keyframe_bytes = 0; ///< keyframes with their keypoints, map points and exclusions
    std::size_t point_bytes = 0;    ///< points with their observations
    [[nodiscard]] double total_mb() const noexcept {
        return static_cast<double>(keyframe_bytes + point_bytes) / (1024.0 * 1024.0);
    }
};

/// What `map` holds, counted from the capacities of its keyframes' and points' vectors (the map's
/// own bookkeeping lists of ids left out): O(size), for the end of a run, not for every frame.
[[nodiscard]] inline MapMemory map_memory(const LocalMap& map) noexcept {
    MapMemory m;
    m.keyframes = map.keyframes().size();
    m.point_slots = map.points().size();
    m.keyframe_bytes = m.keyframes * sizeof(KeyFrame);
    for (const KeyFrame& k : map.keyframes()) {
        m.keypoints += k.keypoints.size();
        m.keyframe_bytes += k.keypoints.capacity() * sizeof(MapKeypoint) + k.map_points.capacity() * sizeof(MapId) +
                            k.excluded.capacity();
    }
    m.point_bytes = m.point_slots * sizeof(MapPoint);
    for (const MapPoint& p : map.points()) {
        m.observations += p.observations.size();
        m.point_bytes += p.observations.capacity() * sizeof(MapObservation);
    }
    return m;
}

}  // namespace mlpslam
