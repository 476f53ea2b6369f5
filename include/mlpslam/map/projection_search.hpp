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
    explicit ProjectionSearch(ProjectionSearchConfig config = {}) : config_(config) {}

    [[nodiscard]] const ProjectionSearchConfig& config() const noexcept { return config_; }

    /// Builds the keypoint grid of `frame` (size from frame.width, frame.height).
    void index(const MapFrame& frame) {
        cols_ = std::max(1, (frame.width + config_.cell_px - 1) / config_.cell_px);
        rows_ = std::max(1, (frame.height + config_.cell_px - 1) / config_.cell_px);
        cell_start_.assign(static_cast<std::size_t>(cols_ * rows_) + 1, 0);
        for (const MapKeypoint& k : frame.keypoints) ++cell_start_[cell_of(k.u, k.v) + 1];
        for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
        cell_items_.resize(frame.keypoints.size());
        fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t i = 0; i < frame.keypoints.size(); ++i)
            cell_items_[fill_[cell_of(frame.keypoints[i].u, frame.keypoints[i].v)]++] = static_cast<std::uint32_t>(i);
    }

    /// Searches every point of `points` that is good and not yet matched in `frame`, with the
    /// frame's pose frame.camera_from_world. A point in the frustum counts as visible; a match
    /// writes frame.map_points and the point's matched_in_frame; a best match on an excluded
    /// keypoint adds a dynamic vote instead. Call index(frame) first.
    ProjectionSearchStats search(LocalMap& map, std::span<const MapId> points, MapFrame& frame) noexcept {
        ProjectionSearchStats stats;
        const StereoCamera& cam = map.camera();
        const ScalePyramid& pyramid = map.config().pyramid;
        const RigidMotion& pose = frame.camera_from_world;
        const Eigen::Vector3d center = -(pose.rotation.transpose() * pose.translation);
        for (const MapId id : points) {
            MapPoint& p = map.point(id);
            if (p.bad || p.matched_in_frame == frame.index) continue;
            const Eigen::Vector3d xc = pose * p.position_world;
            if (!(xc.z() > 0.0)) continue;
            const double u = cam.fx * xc.x() / xc.z() + cam.cx;
            const double v = cam.fy * xc.y() / xc.z() + cam.cy;
            if (!(u >= 0.0 && v >= 0.0 && u < frame.width && v < frame.height)) continue;
            const Eigen::Vector3d ray = p.position_world - center;
            const double distance = ray.norm();
            if (distance < (1.0 - config_.distance_margin) * p.min_distance_m ||
                distance > (1.0 + config_.distance_margin) * p.max_distance_m)
                continue;
            const double view_cos = ray.dot(p.normal) / distance;
            if (view_cos < config_.min_view_cos) continue;
            ++p.visible;
            ++stats.in_frustum;
            const int level = pyramid.predict_level(p.max_distance_m, distance);
            const double radius =
                (view_cos > 0.998 ? 2.5 : 4.0) * config_.radius_factor * pyramid.scale(level);
            const double right_u = u - cam.bf() / xc.z();
            const Best best = search_window(frame, p.descriptor, u, v, right_u, radius, level);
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

    [[nodiscard]] std::size_t cell_of(double u, double v) const noexcept {
        const int c = std::clamp(static_cast<int>(u) / config_.cell_px, 0, cols_ - 1);
        const int r = std::clamp(static_cast<int>(v) / config_.cell_px, 0, rows_ - 1);
        return static_cast<std::size_t>(r * cols_ + c);
    }

    // Best and second best unmatched keypoint at levels level-1..level inside the square
    // window, stereo ones with a right u within the radius of the prediction.
    [[nodiscard]] Best search_window(const MapFrame& frame, const OrbDescriptor& descriptor, double u, double v,
                                     double right_u, double radius, int level) const noexcept {
        Best best;
        const int c0 = std::clamp(static_cast<int>(std::floor((u - radius) / config_.cell_px)), 0, cols_ - 1);
        const int c1 = std::clamp(static_cast<int>(std::floor((u + radius) / config_.cell_px)), 0, cols_ - 1);
        const int r0 = std::clamp(static_cast<int>(std::floor((v - radius) / config_.cell_px)), 0, rows_ - 1);
        const int r1 = std::clamp(static_cast<int>(std::floor((v + radius) / config_.cell_px)), 0, rows_ - 1);
        for (int r = r0; r <= r1; ++r)
            for (int c = c0; c <= c1; ++c) {
                const auto cell = static_cast<std::size_t>(r * cols_ + c);
                for (std::size_t j = cell_start_[cell]; j < cell_start_[cell + 1]; ++j) {
                    const std::uint32_t i = cell_items_[j];
                    const MapKeypoint& k = frame.keypoints[i];
                    if (k.octave < level - 1 || k.octave > level) continue;
                    if (std::abs(k.u - u) > radius || std::abs(k.v - v) > radius) continue;
                    if (frame.map_points[i] != kNoMapId) continue;
                    if (k.has_depth() && std::abs(k.right_u - right_u) > radius) continue;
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
                }
            }
        return best;
    }

    ProjectionSearchConfig config_;
    int cols_ = 1, rows_ = 1;
    std::vector<std::size_t> cell_start_, fill_;
    std::vector<std::uint32_t> cell_items_;
};

}  // namespace mlpslam
