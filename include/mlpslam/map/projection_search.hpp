#pragma once
/// @file map/projection_search.hpp
/// ProjectionSearch: matches local map points to a frame's keypoints by projecting them with the
/// frame's predicted pose and searching a window whose radius grows with the predicted pyramid
/// level, with Hamming distance on the 256-bit descriptors. Keypoints the filters refused are
/// never matched; a point whose best match is such a keypoint gets a dynamic vote. Eigen only.
/// @note ORB-SLAM2 Frame::isInFrustum, ORBmatcher::SearchByProjection (frame and map points),
/// Tracking::SearchLocalPoints.

#include <mlpslam/camera.hpp>
#include <mlpslam/hamming.hpp>
#include <mlpslam/map/keypoint_grid.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace mlpslam {

/// Settings of ProjectionSearch; the defaults are ORB-SLAM2's SearchLocalPoints for stereo.
struct ProjectionSearchConfig {
    int max_hamming = 100;        ///< TH_HIGH: the best match's largest Hamming distance
    double ratio = 0.8;           ///< best / second best, when both are at the same level
    /// Window half-size at level 0: 2.5 px for a point seen almost head-on (viewing cosine above
    /// 0.998), 4 px otherwise, times this factor (ORB-SLAM2's th = 1 for stereo), times
    /// scale_factor^predicted level.
    double radius_factor = 1.0;
    double min_view_cos = 0.5;    ///< frustum: the viewing angle to the mean direction under 60 degrees
    double distance_margin = 0.2; ///< frustum: distance within [0.8 min, 1.2 max]
    int cell_px = 16;             ///< grid cell of the keypoint index
};

/// What one search did.
struct ProjectionSearchStats {
    std::size_t in_frustum = 0;     ///< points that passed the frustum test (their `visible` grew)
    std::size_t matched = 0;        ///< points matched to a keypoint
    std::size_t dynamic_votes = 0;  ///< points whose best match was a refused keypoint
};

/// Projection search over a grid of the frame's keypoints. Keeps its grid between calls: after
/// the first frames a search allocates nothing.
class ProjectionSearch {
public:
    explicit ProjectionSearch(ProjectionSearchConfig config = {}) : config_(config), grid_(config.cell_px) {}

    [[nodiscard]] const ProjectionSearchConfig& config() const noexcept { return config_; }

    /// Builds the keypoint grid of `frame` (size from frame.width, frame.height).
    void index(const MapFrame& frame) { grid_.index(frame.keypoints, frame.width, frame.height); }

    /// Searches every point of `points` that is good and not yet matched in `frame`, with the
    /// frame's pose frame.camera_from_world. A point in the frustum counts as visible; a match
    /// writes frame.map_points and the point's matched_in_frame; a best match on an excluded
    /// keypoint adds a dynamic vote instead. Call index(frame) first.
    ProjectionSearchStats search(LocalMap& map, std::span<const MapId> points, MapFrame& frame) noexcept {
        ProjectionSearchStats stats;
        const StereoCamera& cam = map.camera();
        const ScalePyramid& pyramid = map.config().pyramid;
        const RigidMotion& pose = frame.camera_from_world;
        const Eigen::Vector3d center = camera_center_world(pose);
        PointInView view;
        for (const MapId id : points) {
            MapPoint& p = map.point(id);
            if (p.bad || p.matched_in_frame == frame.index) continue;
            if (!point_in_view(p, pose, center, cam, pyramid, frame.width, frame.height, config_.min_view_cos,
                               config_.distance_margin, view))
                continue;
            ++p.visible;
            ++stats.in_frustum;
            const double radius =
                (view.view_cos > 0.998 ? 2.5 : 4.0) * config_.radius_factor * pyramid.scale(view.level);
            const Best best = search_window(frame, p.descriptor, view.u, view.v, view.right_u, radius, view.level);
            if (best.keypoint < 0 || best.distance > config_.max_hamming) continue;
            if (best.level == best.second_level && best.distance > config_.ratio * best.second_distance) continue;
            const auto k = static_cast<std::size_t>(best.keypoint);
            if (frame.excluded[k] != 0) {
                ++p.dynamic_votes;
                ++stats.dynamic_votes;
                continue;
            }
            frame.map_points[k] = id;
            p.matched_in_frame = frame.index;
            ++stats.matched;
        }
        return stats;
    }

private:
    struct Best {
        int keypoint = -1;
        int distance = std::numeric_limits<int>::max();
        int level = -1;
        int second_distance = std::numeric_limits<int>::max();
        int second_level = -1;
    };

    // Best and second best unmatched keypoint at levels level-1..level inside the square
    // window, stereo ones with a right u within the radius of the prediction.
    [[nodiscard]] Best search_window(const MapFrame& frame, const OrbDescriptor& descriptor, double u, double v,
                                     double right_u, double radius, int level) const noexcept {
        Best best;
        grid_.for_each_near(u, v, radius, [&](std::uint32_t i) {
            const MapKeypoint& k = frame.keypoints[i];
            if (k.octave < level - 1 || k.octave > level) return;
            if (std::abs(k.u - u) > radius || std::abs(k.v - v) > radius) return;
            if (frame.map_points[i] != kNoMapId) return;
            if (k.has_depth() && std::abs(k.right_u - right_u) > radius) return;
            const int d = detail::hamming256(k.descriptor.data(), descriptor.data());
            if (d < best.distance) {
                best.second_distance = best.distance;
                best.second_level = best.level;
                best.distance = d;
                best.level = k.octave;
                best.keypoint = static_cast<int>(i);
            } else if (d < best.second_distance) {
                best.second_distance = d;
                best.second_level = k.octave;
            }
        });
        return best;
    }

    ProjectionSearchConfig config_;
    KeypointGrid grid_;
};

}  // namespace mlpslam
