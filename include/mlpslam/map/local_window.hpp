#pragma once
/// @file map/local_window.hpp
/// Covisibility (keyframes weighted by the map points they share) and the local window a frame
/// is tracked against: the keyframes that see its matched points, their best covisible
/// neighbours, and every map point of those keyframes. Eigen only.
/// @note ORB-SLAM2 KeyFrame::UpdateConnections, Tracking::UpdateLocalKeyFrames, UpdateLocalPoints.

#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace mlpslam {

/// Settings of LocalWindow (ORB-SLAM2's numbers).
struct LocalWindowConfig {
    std::size_t max_keyframes = 80;           ///< local keyframes at most
    std::size_t neighbours_per_keyframe = 10; ///< best covisible neighbours added per local keyframe
};

/// A keyframe and how many map points it shares with another keyframe or a frame.
struct CovisibleKeyFrame {
    MapId keyframe = kNoMapId;
    std::uint32_t shared = 0;
};

/// Finds covisible keyframes and builds a frame's local window. Keeps its scratch; a warmed-up
/// window allocates only when the map grows.
class LocalWindow {
public:
    explicit LocalWindow(LocalWindowConfig config = {}) : config_(config) {}

    /// Keyframes sharing at least `min_shared` map points with keyframe `kf`, most shared first
    /// (ties: lower id), `kf` itself left out.
    void covisible(const LocalMap& map, MapId kf, std::vector<CovisibleKeyFrame>& out, std::uint32_t min_shared = 1) {
        begin_count(map);
        for (const MapId p : map.keyframe(kf).map_points) {
            if (p == kNoMapId || map.point(p).bad) continue;
            for (const MapObservation& o : map.point(p).observations) bump(o.keyframe);
        }
        finish_count(out, min_shared, kf);
    }

    /// The local window of `frame` (its map_points matched so far): local keyframes (those that
    /// see its points, then their neighbours, at most max_keyframes), the reference keyframe
    /// (the one sharing most), and the local points: every good point of the local keyframes
    /// (marked with local_for_frame = frame.index). When the frame has no match yet, the window
    /// grows from `fallback` (the last keyframe).
    void collect(LocalMap& map, const MapFrame& frame, MapId fallback) {
        keyframes_.clear();
        points_.clear();
        reference_ = kNoMapId;
        if (map.empty()) return;
        begin_count(map);
        for (const MapId p : frame.map_points) {
            if (p == kNoMapId || map.point(p).bad) continue;
            for (const MapObservation& o : map.point(p).observations) bump(o.keyframe);
        }
        finish_count(direct_, 1, kNoMapId);
        if (direct_.empty() && fallback != kNoMapId) direct_.push_back({fallback, 0});
        if (!direct_.empty()) reference_ = direct_.front().keyframe;
        in_window_.resize(map.keyframes().size(), kNotMarked);
        const std::size_t stamp = ++stamp_;
        for (const CovisibleKeyFrame& c : direct_) {
            if (keyframes_.size() >= config_.max_keyframes) break;
            keyframes_.push_back(c.keyframe);
            in_window_[c.keyframe] = stamp;
        }
        const std::size_t direct_count = keyframes_.size();
        for (std::size_t k = 0; k < direct_count && keyframes_.size() < config_.max_keyframes; ++k) {
            covisible(map, keyframes_[k], neighbours_);
            std::size_t added = 0;
            for (const CovisibleKeyFrame& c : neighbours_) {
                if (added >= config_.neighbours_per_keyframe || keyframes_.size() >= config_.max_keyframes) break;
                if (in_window_[c.keyframe] == stamp) continue;
                in_window_[c.keyframe] = stamp;
                keyframes_.push_back(c.keyframe);
                ++added;
            }
        }
        for (const MapId kf : keyframes_)
            for (const MapId p : map.keyframe(kf).map_points) {
                if (p == kNoMapId) continue;
                MapPoint& point = map.point(p);
                if (point.bad || point.local_for_frame == frame.index) continue;
                point.local_for_frame = frame.index;
                points_.push_back(p);
            }
    }

    /// Local keyframes of the last collect(), the directly covisible ones first.
    [[nodiscard]] std::span<const MapId> keyframes() const noexcept { return keyframes_; }
    /// Local points of the last collect().
    [[nodiscard]] std::span<const MapId> points() const noexcept { return points_; }
    /// The keyframe sharing most points with the frame (kNoMapId for an empty map).
    [[nodiscard]] MapId reference() const noexcept { return reference_; }

private:
    static constexpr std::size_t kNotMarked = static_cast<std::size_t>(-1);

    void begin_count(const LocalMap& map) {
        counts_.resize(map.keyframes().size(), 0);
        touched_.clear();
    }
    void bump(MapId kf) {
        if (counts_[kf]++ == 0) touched_.push_back(kf);
    }
    void finish_count(std::vector<CovisibleKeyFrame>& out, std::uint32_t min_shared, MapId skip) {
        out.clear();
        for (const MapId kf : touched_) {
            if (kf != skip && counts_[kf] >= min_shared) out.push_back({kf, counts_[kf]});
            counts_[kf] = 0;
        }
        std::sort(out.begin(), out.end(), [](const CovisibleKeyFrame& a, const CovisibleKeyFrame& b) {
            return a.shared != b.shared ? a.shared > b.shared : a.keyframe < b.keyframe;
        });
    }

    LocalWindowConfig config_;
    std::vector<std::uint32_t> counts_;
    std::vector<MapId> touched_;
    std::vector<CovisibleKeyFrame> direct_, neighbours_;
    std::vector<std::size_t> in_window_;
    std::size_t stamp_ = 0;
    std::vector<MapId> keyframes_, points_;
    MapId reference_ = kNoMapId;
};

}  // namespace mlpslam
