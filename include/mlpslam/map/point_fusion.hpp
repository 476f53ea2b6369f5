#pragma once
/// @file map/point_fusion.hpp
/// Point fusion: after a keyframe is inserted, its map points are projected into its
/// neighbouring keyframes and theirs into it. A point whose projection lands on a keypoint with
/// the same descriptor becomes that keypoint's observation, or, when the keypoint already
/// observes another point, the two are one point (the one with fewer observations is merged into
/// the other). Without it a point is observed only by the frames that tracked it, each keyframe
/// creates duplicates of what its neighbours saw, and no keyframe is ever seen well enough by
/// others to be culled. Eigen only.
/// @note ORB-SLAM2 LocalMapping::SearchInNeighbors, ORBmatcher::Fuse, MapPoint::Replace.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/hamming.hpp>
#include <mlpslam/map/keypoint_grid.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/local_window.hpp>
#include <mlpslam/map/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Settings of PointFuser; the numbers are ORB-SLAM2's for stereo.
struct PointFusionConfig {
    /// Fuse after each new keyframe. Off by default: every recorded result was made without it.
    bool enabled = false;
    std::size_t neighbours = 10;        ///< the new keyframe's best covisible keyframes
    std::size_t second_neighbours = 5;  ///< ... and this many of each of theirs
    /// Search radius at level 0, pixels, times scale_factor^predicted level (ORB-SLAM2: th = 3).
    double radius_px = 3.0;
    int max_hamming = 50;               ///< ORB-SLAM2's TH_LOW
    /// Reprojection error bounds, squared pixels at the keypoint's level (chi2 at 95 %: 2 and 3
    /// degrees of freedom for a mono and a stereo observation).
    double chi2_mono = 5.991;
    double chi2_stereo = 7.815;
    double min_view_cos = 0.5;          ///< viewing angle to the point's mean direction under 60 degrees
    double distance_margin = 0.2;       ///< distance within [0.8 min, 1.2 max] of the point's range

    /// @throws InvalidArgument naming the setting that is out of range.
    void validate() const {
        if (!(radius_px > 0.0)) throw InvalidArgument("PointFusionConfig::radius_px must be positive");
        if (max_hamming < 0 || max_hamming > 256)
            throw InvalidArgument("PointFusionConfig::max_hamming " + std::to_string(max_hamming) + " is outside [0, 256]");
        if (!(chi2_mono > 0.0) || !(chi2_stereo > 0.0)) throw InvalidArgument("PointFusionConfig: chi2 bounds must be positive");
        if (!(distance_margin >= 0.0 && distance_margin < 1.0))
            throw InvalidArgument("PointFusionConfig::distance_margin must be in [0, 1)");
    }
};

/// What one fusion did.
struct FusionStats {
    std::size_t keyframes = 0;  ///< neighbouring keyframes searched
    std::size_t added = 0;      ///< observations added on keypoints that observed no point
    std::size_t merged = 0;     ///< duplicate points merged into another (and retired)
};

/// Fuses a new keyframe's points with its neighbours'. Keeps its scratch: warmed up, a fusion
/// allocates only when the map grows.
class PointFuser {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit PointFuser(PointFusionConfig config = {}) : config_(config) { config_.validate(); }

    [[nodiscard]] const PointFusionConfig& config() const noexcept { return config_; }

    /// ORB-SLAM2's SearchInNeighbors for keyframe `current`: its points into each neighbouring
    /// keyframe (the best `neighbours` covisible ones and `second_neighbours` of each of theirs),
    /// then the neighbours' points into it; the points it then observes get their descriptor
    /// and viewing geometry anew. Nothing happens unless `enabled`.
    FusionStats fuse(LocalMap& map, MapId current, LocalWindow& window) {
        FusionStats stats;
        if (!config_.enabled || map.empty() || map.keyframe(current).bad) return stats;
        targets_.clear();
        stamp_.resize(map.keyframes().size(), 0);
        ++stamp_value_;
        stamp_[current] = stamp_value_;
        window.covisible(map, current, covisible_);
        for (std::size_t i = 0; i < covisible_.size() && i < config_.neighbours; ++i) add_target(map, covisible_[i].keyframe);
        const std::size_t first = targets_.size();
        for (std::size_t t = 0; t < first; ++t) {
            window.covisible(map, targets_[t], second_);
            std::size_t taken = 0;
            for (const CovisibleKeyFrame& c : second_) {
                if (taken >= config_.second_neighbours) break;
                if (add_target(map, c.keyframe)) ++taken;
            }
        }
        stats.keyframes = targets_.size();
        const ScalePyramid& pyramid = map.config().pyramid;
        inv_sigma2_.resize(static_cast<std::size_t>(std::max(pyramid.levels, 1)));
        for (int l = 0; l < pyramid.levels; ++l)
            inv_sigma2_[static_cast<std::size_t>(l)] = 1.0 / (pyramid.scale(l) * pyramid.scale(l));
        // the current keyframe's points into each neighbour
        good_points_of(map, current, points_);
        for (const MapId t : targets_) fuse_into(map, t, points_, stats);
        // the neighbours' points into the current keyframe (each point once)
        points_.clear();
        ++point_stamp_value_;
        point_stamp_.resize(map.points().size(), 0);
        for (const MapId t : targets_)
            for (const MapId p : map.keyframe(t).map_points)
                if (p != kNoMapId && !map.point(p).bad && point_stamp_[p] != point_stamp_value_) {
                    point_stamp_[p] = point_stamp_value_;
                    points_.push_back(p);
                }
        fuse_into(map, current, points_, stats);
        for (const MapId p : map.keyframe(current).map_points)
            if (p != kNoMapId && !map.point(p).bad) map.update_point(p);
        return stats;
    }

private:
    bool add_target(const LocalMap& map, MapId kf) {
        if (stamp_[kf] == stamp_value_ || map.keyframe(kf).bad) return false;
        stamp_[kf] = stamp_value_;
        targets_.push_back(kf);
        return true;
    }

    static void good_points_of(const LocalMap& map, MapId kf, std::vector<MapId>& out) {
        out.clear();
        for (const MapId p : map.keyframe(kf).map_points)
            if (p != kNoMapId && !map.point(p).bad) out.push_back(p);
    }

    // ORB-SLAM2's Fuse: each of `points` projected into keyframe `target`.
    void fuse_into(LocalMap& map, MapId target, std::span<const MapId> points, FusionStats& stats) {
        const KeyFrame& k = map.keyframe(target);
        if (k.bad) return;
        grid_.index(k.keypoints, k.width, k.height);
        const StereoCamera& cam = map.camera();
        const ScalePyramid& pyramid = map.config().pyramid;
        const Eigen::Vector3d center = k.center_world();
        PointInView view;
        for (const MapId id : points) {
            const MapPoint& p = map.point(id);
            if (p.bad || p.observed_by(target)) continue;
            if (!point_in_view(p, k.camera_from_world, center, cam, pyramid, k.width, k.height, config_.min_view_cos,
                               config_.distance_margin, view))
                continue;
            const int level = view.level;
            const double radius = config_.radius_px * pyramid.scale(level);
            int best = -1, best_distance = std::numeric_limits<int>::max();
            grid_.for_each_near(view.u, view.v, radius, [&](std::uint32_t i) {
                const MapKeypoint& kp = k.keypoints[i];
                if (kp.octave < level - 1 || kp.octave > level) return;
                if (k.excluded[i] != 0) return;  // the filters refused it: it observes nothing
                const double ex = view.u - kp.u, ey = view.v - kp.v;
                const double inv_sigma2 = kp.octave >= 0 && kp.octave < pyramid.levels
                                              ? inv_sigma2_[static_cast<std::size_t>(kp.octave)]
                                              : 1.0 / (pyramid.scale(kp.octave) * pyramid.scale(kp.octave));
                if (map.is_stereo_observation(kp)) {
                    const double er = view.right_u - kp.right_u;
                    if ((ex * ex + ey * ey + er * er) * inv_sigma2 > config_.chi2_stereo) return;
                } else if ((ex * ex + ey * ey) * inv_sigma2 > config_.chi2_mono) {
                    return;
                }
                const int d = detail::hamming256(kp.descriptor.data(), p.descriptor.data());
                if (d < best_distance) {
                    best_distance = d;
                    best = static_cast<int>(i);
                }
            });
            if (best < 0 || best_distance > config_.max_hamming) continue;
            const auto j = static_cast<std::uint32_t>(best);
            const MapId there = k.map_points[j];
            if (there != kNoMapId && !map.point(there).bad) {
                // one point seen twice: the one with more observations stays
                if (map.point(there).observations.size() > p.observations.size()) map.merge_point(id, there);
                else map.merge_point(there, id);
                ++stats.merged;
            } else {
                map.add_observation(id, target, j);
                ++stats.added;
            }
        }
    }

    PointFusionConfig config_;
    KeypointGrid grid_;
    std::vector<CovisibleKeyFrame> covisible_, second_;
    std::vector<MapId> targets_, points_;
    std::vector<std::size_t> stamp_, point_stamp_;
    std::vector<double> inv_sigma2_;  // 1 / scale(level)^2 per pyramid level
    std::size_t stamp_value_ = 0, point_stamp_value_ = 0;
};

}  // namespace mlpslam
