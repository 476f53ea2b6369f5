#pragma once
/// @file map/local_map.hpp
/// LocalMap: keyframes and map points with ids, their observations, map-point creation from a
/// keyframe's stereo points (the filters' exclusions respected), retirement and culling of
/// points, the removal of a culled keyframe (which keyframes: map/keyframe_culling.hpp), and what
/// keeps a long drive's memory bounded: old keyframes' unused keypoints freed, retired points'
/// slots handed to new points. Eigen only.
/// @note ORB-SLAM2 Tracking::CreateNewKeyFrame and StereoInitialization, LocalMapping::
/// MapPointCulling, MapPoint::EraseObservation, KeyFrame::SetBadFlag.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/map/local_map_config.hpp>
#include <mlpslam/map/point_geometry.hpp>
#include <mlpslam/map/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace mlpslam {

/// Keyframes and map points. Ids are indices into the storage. A keyframe id is never reused: a
/// culled keyframe stays (flag `bad`, its vectors freed, its pose kept). A retired point stays
/// flagged `bad`, its observations freed, until the keyframe after next creates points: its slot
/// then holds a new point, so storage follows the points alive, not every point ever made (most
/// are culled within three keyframes). So hold a point id across keyframe insertions only while
/// the point is good; the tracker, the local window and local BA keep ids for one frame or one
/// BA (collected before the next insertion). No point observation refers to a culled keyframe.
/// Not thread-safe.
class LocalMap {
public:
    /// @throws InvalidArgument for an invalid camera or configuration.
    explicit LocalMap(StereoCamera camera, LocalMapConfig config = {}) : camera_(camera), config_(config) {
        if (!camera.is_valid()) throw InvalidArgument("LocalMap: invalid stereo camera");
        config_.validate();
    }

    [[nodiscard]] const StereoCamera& camera() const noexcept { return camera_; }
    [[nodiscard]] const LocalMapConfig& config() const noexcept { return config_; }
    /// Depth below which a stereo point is close: close_depth_baselines x baseline.
    [[nodiscard]] double close_depth_m() const noexcept { return config_.close_depth_baselines * camera_.baseline_m; }
    /// True when the pose and local BA use `k`'s right-image column: it has a stereo depth, and
    /// it is close, or far_observations_mono is off, or the far disparities were found unbiased in
    /// this run (far_stereo_trusted). The observation weight of culling still counts any stereo
    /// keypoint as stereo (ORB-SLAM2's nObs).
    [[nodiscard]] bool is_stereo_observation(const MapKeypoint& k) const noexcept {
        return k.has_depth() && !(config_.far_observations_mono && !far_stereo_trusted_ && k.depth_m > close_depth_m());
    }
    /// Far keypoints are stereo observations again although far_observations_mono is on: the
    /// run's far disparities agree with the depths the map triangulates from several keyframes
    /// (FarStereoCheck). False at the start of every map.
    [[nodiscard]] bool far_stereo_trusted() const noexcept { return far_stereo_trusted_; }
    void set_far_stereo_trusted(bool trusted) noexcept { far_stereo_trusted_ = trusted; }

    /// Every keyframe ever added, culled ones too (KeyFrame::bad): index = id.
    [[nodiscard]] std::span<const KeyFrame> keyframes() const noexcept { return keyframes_; }
    [[nodiscard]] std::span<const MapPoint> points() const noexcept { return points_; }
    [[nodiscard]] const KeyFrame& keyframe(MapId id) const { return keyframes_[id]; }
    [[nodiscard]] KeyFrame& keyframe(MapId id) { return keyframes_[id]; }
    [[nodiscard]] const MapPoint& point(MapId id) const { return points_[id]; }
    [[nodiscard]] MapPoint& point(MapId id) { return points_[id]; }
    [[nodiscard]] bool empty() const noexcept { return keyframes_.empty(); }
    /// The newest keyframe (kNoMapId when empty); never culled.
    [[nodiscard]] MapId last_keyframe() const noexcept {
        return keyframes_.empty() ? kNoMapId : static_cast<MapId>(keyframes_.size() - 1);
    }
    /// Map points not retired.
    [[nodiscard]] std::size_t good_point_count() const noexcept { return good_points_; }
    /// Points the last add_keyframe created.
    [[nodiscard]] std::size_t last_created_points() const noexcept { return last_created_; }
    /// Points retired so far, by any rule.
    [[nodiscard]] std::size_t retired_point_count() const noexcept { return retired_; }
    /// Keyframes culled so far (cull_keyframe), and those not culled.
    [[nodiscard]] std::size_t culled_keyframe_count() const noexcept { return culled_keyframes_; }
    [[nodiscard]] std::size_t live_keyframe_count() const noexcept { return keyframes_.size() - culled_keyframes_; }

    /// Adds `frame` as a keyframe. Its matched points (frame.map_points) gain an observation;
    /// then new points come from its stereo keypoints that are unmatched and not excluded:
    /// every one when `all_stereo` (the first keyframe), otherwise the close ones, nearest first,
    /// then farther ones until the keyframe observes min_keyframe_points points.
    /// Returns the keyframe's id.
    MapId add_keyframe(const MapFrame& frame, bool all_stereo) {
        const auto id = static_cast<MapId>(keyframes_.size());
        KeyFrame& kf = keyframes_.emplace_back();
        kf.id = id;
        kf.frame_index = frame.index;
        kf.width = frame.width;
        kf.height = frame.height;
        kf.camera_from_world = frame.camera_from_world;
        kf.keypoints = frame.keypoints;
        kf.excluded = frame.excluded;
        kf.map_points.assign(frame.keypoints.size(), kNoMapId);
        std::size_t observed = 0;
        for (std::size_t i = 0; i < frame.keypoints.size(); ++i) {
            const MapId p = frame.map_points[i];
            if (p == kNoMapId || points_[p].bad) continue;
            add_observation(p, id, static_cast<std::uint32_t>(i));
            update_point(p);
            ++observed;
        }
        // New points: unmatched, admitted stereo keypoints, nearest first (ties by index).
        order_.clear();
        for (std::size_t i = 0; i < kf.keypoints.size(); ++i)
            if (kf.map_points[i] == kNoMapId && kf.excluded[i] == 0 && kf.keypoints[i].has_depth())
                order_.emplace_back(kf.keypoints[i].depth_m, static_cast<std::uint32_t>(i));
        std::sort(order_.begin(), order_.end());
        // recent_ forgets retired points before their slots are handed out again
        std::erase_if(recent_, [&](MapId p) { return points_[p].bad; });
        last_created_ = 0;
        const RigidMotion world_from_camera = kf.camera_from_world.inverse();
        for (const auto& [depth, i] : order_) {
            if (!all_stereo && !config_.far_points && depth > close_depth_m() && observed > config_.min_keyframe_points)
                break;
            const MapKeypoint& k = kf.keypoints[i];
            MapPoint& p = new_point();
            p.position_world = world_from_camera * camera_.back_project(k.u, k.v, k.depth_m);
            p.first_keyframe = id;
            p.first_frame = frame.index;
            add_observation(p.id, id, i);
            update_point(p.id);
            recent_.push_back(p.id);
            ++good_points_;
            ++last_created_;
            ++observed;
        }
        // points retired up to now may take the slots of the next keyframe's new points
        free_slots_.insert(free_slots_.end(), retired_slots_.begin(), retired_slots_.end());
        retired_slots_.clear();
        if (config_.release_keypoints_after_keyframes > 0 && id >= config_.release_keypoints_after_keyframes)
            release_unobserved_keypoints(id - static_cast<MapId>(config_.release_keypoints_after_keyframes));
        return id;
    }

    /// Frees keyframe `kf`'s keypoints that observe no map point: the others move down in their
    /// order and their points' observations are renumbered. Afterwards the keyframe can gain no
    /// new observation (KeyFrame::keypoints_released). Returns the keypoints freed; 0 for a culled
    /// keyframe or one already released.
    std::size_t release_unobserved_keypoints(MapId kf) {
        KeyFrame& k = keyframes_[kf];
        if (k.bad || k.keypoints_released) return 0;
        std::size_t kept = 0;
        for (std::size_t i = 0; i < k.keypoints.size(); ++i) {
            const MapId p = k.map_points[i];
            if (p == kNoMapId || points_[p].bad) continue;
            if (kept != i) {
                for (MapObservation& o : points_[p].observations)
                    if (o.keyframe == kf && o.keypoint == i) {
                        o.keypoint = static_cast<std::uint32_t>(kept);
                        break;
                    }
                k.keypoints[kept] = k.keypoints[i];
                k.map_points[kept] = p;
                k.excluded[kept] = k.excluded[i];
            }
            ++kept;
        }
        const std::size_t freed = k.keypoints.size() - kept;
        std::vector<MapKeypoint>(k.keypoints.begin(), k.keypoints.begin() + static_cast<std::ptrdiff_t>(kept)).swap(k.keypoints);
        std::vector<MapId>(k.map_points.begin(), k.map_points.begin() + static_cast<std::ptrdiff_t>(kept)).swap(k.map_points);
        std::vector<std::uint8_t>(k.excluded.begin(), k.excluded.begin() + static_cast<std::ptrdiff_t>(kept)).swap(k.excluded);
        k.keypoints_released = true;
        return freed;
    }

    /// Records that keypoint `keypoint` of keyframe `kf` observes point `p`.
    void add_observation(MapId p, MapId kf, std::uint32_t keypoint) {
        MapPoint& point = points_[p];
        point.observations.push_back({kf, keypoint});
        point.observation_weight += keyframes_[kf].keypoints[keypoint].has_depth() ? 2 : 1;
        keyframes_[kf].map_points[keypoint] = p;
    }

    /// Removes keyframe `kf`'s observation of `p` (a BA outlier); a point left with a weight of
    /// 2 or less (one stereo view) is retired (ORB-SLAM2's EraseObservation).
    void erase_observation(MapId p, MapId kf) {
        MapPoint& point = points_[p];
        for (std::size_t k = 0; k < point.observations.size(); ++k) {
            if (point.observations[k].keyframe != kf) continue;
            const std::uint32_t kp = point.observations[k].keypoint;
            point.observation_weight -= keyframes_[kf].keypoints[kp].has_depth() ? 2 : 1;
            keyframes_[kf].map_points[kp] = kNoMapId;
            point.observations.erase(point.observations.begin() + static_cast<std::ptrdiff_t>(k));
            break;
        }
        if (point.observation_weight <= 2) retire(p);
        else update_point(p);
    }

    /// Merges point `from` into `into` (one point created twice; ORB-SLAM2's MapPoint::Replace):
    /// each keyframe that observed `from` observes `into` instead on the same keypoint, unless it
    /// already observes `into` (that keypoint then observes nothing); the frame counts add up;
    /// `from` is retired and `into` gets its descriptor and viewing geometry anew.
    void merge_point(MapId from, MapId into) {
        if (from == into || points_[from].bad || points_[into].bad) return;
        std::vector<MapObservation> moved;
        moved.swap(points_[from].observations);
        for (const MapObservation& o : moved) {
            if (points_[into].observed_by(o.keyframe)) keyframes_[o.keyframe].map_points[o.keypoint] = kNoMapId;
            else add_observation(into, o.keyframe, o.keypoint);
        }
        MapPoint& a = points_[from];
        MapPoint& b = points_[into];
        b.visible += a.visible;
        b.found += a.found;
        b.dynamic_votes += a.dynamic_votes;
        retire(from);
        update_point(into);
    }

    /// Retires `p`: its keyframes forget it, its observations are freed, `bad` is set; its slot
    /// takes a new point from the keyframe insertion after next on.
    void retire(MapId p) {
        MapPoint& point = points_[p];
        if (point.bad) return;
        point.bad = true;
        for (const MapObservation& o : point.observations) keyframes_[o.keyframe].map_points[o.keypoint] = kNoMapId;
        std::vector<MapObservation>().swap(point.observations);
        point.observation_weight = 0;
        retired_slots_.push_back(p);
        --good_points_;
        ++retired_;
    }

    /// Culls keyframe `kf` (ORB-SLAM2's KeyFrame::SetBadFlag): its observations are erased from
    /// its points (erase_observation: a point left with one stereo view is retired), it is
    /// flagged `bad`, and its keypoints, map points and exclusions are freed; its pose stays.
    /// The first and the newest keyframe are never culled: returns false for them and for a
    /// keyframe already culled.
    bool cull_keyframe(MapId kf) {
        if (kf == 0 || kf >= keyframes_.size() || kf == last_keyframe() || keyframes_[kf].bad) return false;
        KeyFrame& k = keyframes_[kf];
        for (const MapId p : k.map_points)
            if (p != kNoMapId && !points_[p].bad) erase_observation(p, kf);
        k.bad = true;
        std::vector<MapKeypoint>().swap(k.keypoints);
        std::vector<MapId>().swap(k.map_points);
        std::vector<std::uint8_t>().swap(k.excluded);
        ++culled_keyframes_;
        return true;
    }

    /// Recomputes a point's descriptor, viewing direction and distance range.
    void update_point(MapId p) { update_point_geometry(points_[p], keyframes_, config_.pyramid, scratch_); }

    /// ORB-SLAM2's MapPointCulling, run after keyframe `current` was added: a recently created
    /// point is retired when found / visible < min_found_ratio, or when two keyframes after its
    /// creation its observation weight is at most max_culled_observation_weight; after
    /// recent_keyframes keyframes it leaves the list. Returns the points retired.
    std::size_t cull_recent_points(MapId current) {
        std::size_t culled = 0;
        std::size_t kept = 0;
        for (const MapId id : recent_) {
            MapPoint& p = points_[id];
            if (p.bad) continue;
            const std::size_t age = current - p.first_keyframe;
            if (p.found_ratio() < config_.min_found_ratio ||
                (age >= 2 && p.observation_weight <= config_.max_culled_observation_weight)) {
                retire(id);
                ++culled;
                continue;
            }
            if (age >= config_.recent_keyframes) continue;
            recent_[kept++] = id;
        }
        recent_.resize(kept);
        return culled;
    }

    /// Points of keyframe `kf` with an observation weight of at least `min_weight` (ORB-SLAM2's
    /// TrackedMapPoints). 0 for a culled keyframe.
    [[nodiscard]] std::size_t tracked_points(MapId kf, int min_weight) const noexcept {
        std::size_t n = 0;
        for (const MapId p : keyframes_[kf].map_points)
            n += p != kNoMapId && !points_[p].bad && points_[p].observation_weight >= min_weight;
        return n;
    }

private:
    // A fresh point in a retired point's slot (the most recently freed first), else at the end.
    MapPoint& new_point() {
        MapId id = static_cast<MapId>(points_.size());
        if (!free_slots_.empty()) {
            id = free_slots_.back();
            free_slots_.pop_back();
            points_[id] = MapPoint{};
        } else {
            points_.emplace_back();
        }
        MapPoint& p = points_[id];
        p.id = id;
        return p;
    }

    StereoCamera camera_;
    LocalMapConfig config_;
    std::vector<KeyFrame> keyframes_;
    std::vector<MapPoint> points_;
    std::vector<MapId> recent_;
    std::vector<MapId> retired_slots_;  // retired since the last keyframe insertion
    std::vector<MapId> free_slots_;     // retired before it: new points take these first
    std::vector<std::pair<float, std::uint32_t>> order_;
    DescriptorScratch scratch_;
    std::size_t good_points_ = 0;
    std::size_t last_created_ = 0;
    std::size_t retired_ = 0;
    std::size_t culled_keyframes_ = 0;
    bool far_stereo_trusted_ = false;
};

}  // namespace mlpslam
