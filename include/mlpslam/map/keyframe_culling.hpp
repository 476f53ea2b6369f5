#pragma once
/// @file map/keyframe_culling.hpp
/// Keyframe culling: after a keyframe is inserted, its covisible keyframes whose close stereo
/// points are nearly all seen by enough other keyframes at the same or a finer scale are
/// redundant and are culled (LocalMap::cull_keyframe), so the map stops growing with every
/// keyframe on a street driven once. Eigen only.
/// @note ORB-SLAM2 LocalMapping::KeyFrameCulling (Mur-Artal and Tardos, 2017, section V-E).

#include <mlpslam/error.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/local_window.hpp>
#include <mlpslam/map/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Settings of KeyFrameCuller; the numbers are ORB-SLAM2's.
struct KeyFrameCullingConfig {
    /// Cull redundant keyframes. Off by default: the map then keeps every keyframe, as before
    /// culling existed (every recorded result was made so).
    bool enabled = false;
    /// A keyframe is redundant when more than this fraction of its good close stereo points
    /// (depth within LocalMap::close_depth_m()) are redundant (ORB-SLAM2: 0.9, compared strictly).
    double redundant_ratio = 0.9;
    /// A point is redundant when at least this many other keyframes observe it at the same or a
    /// finer scale (ORB-SLAM2: 3).
    std::size_t min_observers = 3;
    /// "The same or a finer scale": an observer's octave at most the keyframe's own plus this
    /// (ORB-SLAM2: 1).
    int octave_margin = 1;
    /// The candidates: keyframes sharing at least this many points with the new keyframe
    /// (ORB-SLAM2's covisibility graph links keyframes sharing 15 or more).
    std::uint32_t min_shared_points = 15;

    /// @throws InvalidArgument naming the setting that is out of range.
    void validate() const {
        if (!(redundant_ratio > 0.0 && redundant_ratio <= 1.0))
            throw InvalidArgument("KeyFrameCullingConfig::redundant_ratio " + std::to_string(redundant_ratio) +
                                  " is outside (0, 1]");
        if (min_observers < 1) throw InvalidArgument("KeyFrameCullingConfig::min_observers must be at least 1");
        if (octave_margin < 0)
            throw InvalidArgument("KeyFrameCullingConfig::octave_margin " + std::to_string(octave_margin) + " is negative");
        if (min_shared_points < 1) throw InvalidArgument("KeyFrameCullingConfig::min_shared_points must be at least 1");
    }
};

/// Decides which keyframes are redundant and culls them. Keeps its scratch: warmed up, a cull
/// allocates nothing (it frees the culled keyframes' vectors).
class KeyFrameCuller {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit KeyFrameCuller(KeyFrameCullingConfig config = {}) : config_(config) { config_.validate(); }

    [[nodiscard]] const KeyFrameCullingConfig& config() const noexcept { return config_; }

    /// True when keyframe `kf` is redundant: it has good close stereo points, and more than
    /// redundant_ratio of them are each observed by at least min_observers other keyframes at an
    /// octave <= the keyframe's own + octave_margin. Ignores `enabled` and the protected
    /// keyframes (see cull); false for a culled keyframe.
    [[nodiscard]] bool redundant(const LocalMap& map, MapId kf) const noexcept {
        const KeyFrame& k = map.keyframe(kf);
        if (k.bad) return false;
        const double close = map.close_depth_m();
        std::size_t good = 0, redundant = 0;
        for (std::size_t i = 0; i < k.map_points.size(); ++i) {
            const MapId id = k.map_points[i];
            if (id == kNoMapId || map.point(id).bad) continue;
            const MapKeypoint& kp = k.keypoints[i];
            if (!kp.has_depth() || kp.depth_m > close) continue;  // close stereo points only
            ++good;
            const MapPoint& p = map.point(id);
            if (p.observations.size() <= config_.min_observers) continue;  // itself and too few others
            std::size_t observers = 0;
            for (const MapObservation& o : p.observations) {
                if (o.keyframe == kf) continue;
                if (map.keyframe(o.keyframe).keypoints[o.keypoint].octave > kp.octave + config_.octave_margin) continue;
                if (++observers >= config_.min_observers) break;
            }
            redundant += observers >= config_.min_observers;
        }
        return good > 0 && static_cast<double>(redundant) > config_.redundant_ratio * static_cast<double>(good);
    }

    /// ORB-SLAM2's KeyFrameCulling after keyframe `current` was inserted: each keyframe sharing
    /// at least min_shared_points points with it (most shared first) is culled when redundant(),
    /// one after the other (a culled keyframe's observations no longer count for the next).
    /// Never culled: the first keyframe, `current`, the newest, and those in `keep` (the
    /// keyframes of a local BA still in flight). Nothing happens unless `enabled`. Returns the
    /// keyframes culled.
    std::size_t cull(LocalMap& map, MapId current, LocalWindow& window, std::span<const MapId> keep = {}) {
        if (!config_.enabled || map.empty()) return 0;
        window.covisible(map, current, covisible_, config_.min_shared_points);
        std::size_t culled = 0;
        for (const CovisibleKeyFrame& c : covisible_) {
            const MapId kf = c.keyframe;
            if (kf == 0 || kf == current || kf == map.last_keyframe() || map.keyframe(kf).bad) continue;
            if (std::find(keep.begin(), keep.end(), kf) != keep.end()) continue;
            if (redundant(map, kf) && map.cull_keyframe(kf)) ++culled;
        }
        return culled;
    }

private:
    KeyFrameCullingConfig config_;
    std::vector<CovisibleKeyFrame> covisible_;
};

}  // namespace mlpslam
