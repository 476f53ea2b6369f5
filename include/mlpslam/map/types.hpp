#pragma once
/// @file map/types.hpp
/// The local map's data: a frame's keypoints as the map sees them (MapFrame), keyframes and map
/// points. Eigen only; the map never includes the pipeline's users, and the pipeline never
/// includes map/.
/// @note docs/local_map.md; ORB-SLAM2's KeyFrame and MapPoint (Mur-Artal and Tardos, 2017).

#include <mlpslam/geometry.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace mlpslam {

/// The camera centre in the world frame of a pose T_{camera<-world}.
[[nodiscard]] inline Eigen::Vector3d camera_center_world(const RigidMotion& camera_from_world) {
    return -(camera_from_world.rotation.transpose() * camera_from_world.translation);
}

/// A 256-bit ORB descriptor.
using OrbDescriptor = std::array<std::uint8_t, 32>;
/// Id of a keyframe or a map point: its index in the map's storage. Keyframe ids are never
/// reused; a retired point's slot is, by a later keyframe's new point (LocalMap).
using MapId = std::uint32_t;
/// "No map point" / "no keyframe".
inline constexpr MapId kNoMapId = std::numeric_limits<MapId>::max();

/// One keypoint of a frame: left pixel, right-image column and depth from stereo (NaN / 0 when
/// it has none), pyramid level and descriptor.
struct MapKeypoint {
    float u = 0.0f;
    float v = 0.0f;
    float right_u = std::numeric_limits<float>::quiet_NaN();
    float depth_m = 0.0f;
    int octave = 0;
    OrbDescriptor descriptor{};

    /// True when the keypoint has a usable stereo depth.
    [[nodiscard]] bool has_depth() const noexcept {
        return is_valid_depth(depth_m) && right_u == right_u;
    }
};

/// One frame as the local map tracks it. The VO fills `keypoints` and `excluded`; the tracker
/// writes `map_points` (the matched map point of each keypoint) and `camera_from_world`.
/// Reused across frames: its vectors only grow.
struct MapFrame {
    std::size_t index = 0;                      ///< frame number of the sequence
    int width = 0;                              ///< image size, pixels
    int height = 0;
    RigidMotion camera_from_world;              ///< T_{camera<-world}
    std::vector<MapKeypoint> keypoints;
    /// 1: the filters refused the keypoint (labelled Dynamic, or dropped by the mode): it is never
    /// matched to a map point, never becomes one, and a map point whose match lands on it gets a
    /// dynamic vote.
    std::vector<std::uint8_t> excluded;
    std::vector<MapId> map_points;              ///< per keypoint, kNoMapId when unmatched

    /// Sizes the per-keypoint vectors to keypoints.size(), clears the matches and exclusions.
    void reset_matches() {
        excluded.assign(keypoints.size(), 0);
        map_points.assign(keypoints.size(), kNoMapId);
    }
};

/// A keyframe: its pose, its keypoints and the map point each keypoint observes (all of the
/// frame's keypoints until they are released, keypoints_released).
struct KeyFrame {
    MapId id = kNoMapId;
    std::size_t frame_index = 0;
    int width = 0;                          ///< image size, pixels (MapFrame's)
    int height = 0;
    RigidMotion camera_from_world;          ///< T_{camera<-world}; local BA moves it
    std::vector<MapKeypoint> keypoints;
    std::vector<MapId> map_points;          ///< per keypoint
    std::vector<std::uint8_t> excluded;     ///< per keypoint, as MapFrame::excluded
    /// Culled as redundant (map/keyframe_culling.hpp): kept in storage (ids are stable) with its
    /// pose, its vectors freed, no point observed by it; never used again.
    bool bad = false;
    /// Its keypoints that observed no map point were freed (LocalMap::release_unobserved_keypoints):
    /// `keypoints`, `map_points` and `excluded` then hold only the observing ones, in their order.
    bool keypoints_released = false;

    /// Camera centre in the world frame.
    [[nodiscard]] Eigen::Vector3d center_world() const { return camera_center_world(camera_from_world); }
};

/// A keyframe's keypoint observing a map point.
struct MapObservation {
    MapId keyframe = kNoMapId;
    std::uint32_t keypoint = 0;
};

/// A map point: world position, observations, representative descriptor, viewing geometry for
/// the projection search, and the counters that decide whether it stays.
struct MapPoint {
    MapId id = kNoMapId;
    Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
    /// The observation's descriptor with the least median Hamming distance to the others
    /// (ORB-SLAM2's ComputeDistinctiveDescriptors).
    OrbDescriptor descriptor{};
    std::vector<MapObservation> observations;  ///< by good keyframes only; freed when retired
    /// ORB-SLAM2's observation count: 2 per stereo observation, 1 per mono one.
    int observation_weight = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< mean unit viewing direction (camera to point)
    /// Distances at which the point can be seen at the finest and the coarsest level (scale
    /// invariance range, ORB-SLAM2's UpdateNormalAndDepth).
    double min_distance_m = 0.0;
    double max_distance_m = 0.0;
    std::uint32_t visible = 1;   ///< frames whose frustum held it
    std::uint32_t found = 1;     ///< frames where it was matched and an inlier of the pose
    std::uint32_t dynamic_votes = 0;   ///< matches that landed on a keypoint the filters refused
    std::uint32_t outlier_streak = 0;  ///< consecutive frames where it was a pose outlier
    MapId first_keyframe = kNoMapId;
    std::size_t first_frame = 0;
    /// Retired: never used again; its slot holds a new point after the next keyframe insertion
    /// but one (LocalMap).
    bool bad = false;
    /// Scratch of the tracker: the frame that last listed it as a local point, and the frame it
    /// was last matched in (so a frame matches a point at most once).
    std::size_t local_for_frame = std::numeric_limits<std::size_t>::max();
    std::size_t matched_in_frame = std::numeric_limits<std::size_t>::max();

    /// True when keyframe `kf` observes the point.
    [[nodiscard]] bool observed_by(MapId kf) const noexcept {
        for (const MapObservation& o : observations)
            if (o.keyframe == kf) return true;
        return false;
    }

    /// found / visible (ORB-SLAM2's GetFoundRatio).
    [[nodiscard]] double found_ratio() const noexcept {
        return visible > 0 ? static_cast<double>(found) / static_cast<double>(visible) : 0.0;
    }
};

}  // namespace mlpslam
