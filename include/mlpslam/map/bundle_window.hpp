#pragma once
/// @file map/bundle_window.hpp
/// BundleWindow: the local bundle-adjustment window of a new keyframe as a BundleProblem (the
/// keyframe and its best covisible neighbours free, the other keyframes that see their points
/// fixed as anchors), and the result written back (poses, points, outlier observations
/// dropped). NoBundleAdjustment is the adjuster of a build without one. Eigen only.
/// @note ORB-SLAM2 Optimizer::LocalBundleAdjustment (which keyframes move, which anchor).

#include <mlpslam/map/bundle.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/local_window.hpp>
#include <mlpslam/map/types.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace mlpslam {

/// The adjuster of a build without a bundle adjuster (no Ceres): a configuration, not a stub.
/// A VO given it skips local BA altogether (kRunsBundleAdjustment is false) and says so; called
/// directly it changes nothing and returns ok = false with the reason.
struct NoBundleAdjustment {
    BundleResult adjust(BundleProblem&) const {
        BundleResult r;
        r.failure = "no bundle adjustment in this configuration (built without an adjuster such as Ceres)";
        return r;
    }
};

/// False for NoBundleAdjustment: the VO runs without local BA.
template <class A>
inline constexpr bool kRunsBundleAdjustment = !std::same_as<A, NoBundleAdjustment>;

static_assert(LocalBundleAdjuster<NoBundleAdjustment>);

/// Settings of BundleWindow.
struct BundleWindowConfig {
    /// Keyframes that move: the new one and its best covisible neighbours (ORB-SLAM2 takes every
    /// covisible keyframe; a fixed count bounds the time per keyframe). 5 and 5 halve the time on
    /// the drive; its ATE then moves with the scale error (docs/local_map.md).
    std::size_t free_keyframes = 10;
    /// Fixed anchor keyframes at most: those that see the window's points most.
    std::size_t max_fixed_keyframes = 10;
};

/// Builds a local BA problem from the map and writes the result back. Keeps its scratch.
class BundleWindow {
public:
    explicit BundleWindow(BundleWindowConfig config = {}) : config_(config) {}

    [[nodiscard]] const BundleWindowConfig& config() const noexcept { return config_; }

    /// Fills `problem` for keyframe `current`: free keyframes (current first), the fixed ones,
    /// every good point of the free keyframes and each of its observations by a keyframe of the
    /// problem. The first keyframe of the map is always fixed; without any fixed keyframe the
    /// oldest free one is fixed (the gauge).
    void fill(const LocalMap& map, MapId current, LocalWindow& window, BundleProblem& problem) {
        problem.clear();
        problem.camera = map.camera();
        problem.scale_factor = map.config().pyramid.scale_factor;
        keyframe_ids_.clear();
        point_ids_.clear();
        slot_.resize(map.keyframes().size(), kNone);
        point_stamp_.resize(map.points().size(), 0);
        ++stamp_;
        keyframe_ids_.push_back(current);
        window.covisible(map, current, covisible_);
        for (const CovisibleKeyFrame& c : covisible_) {
            if (keyframe_ids_.size() >= config_.free_keyframes) break;
            keyframe_ids_.push_back(c.keyframe);
        }
        const std::size_t free_count = keyframe_ids_.size();
        for (std::size_t k = 0; k < free_count; ++k) slot_[keyframe_ids_[k]] = static_cast<std::uint32_t>(k);
        for (std::size_t k = 0; k < free_count; ++k)
            for (const MapId p : map.keyframe(keyframe_ids_[k]).map_points) {
                if (p == kNoMapId || map.point(p).bad || point_stamp_[p] == stamp_) continue;
                point_stamp_[p] = stamp_;
                point_ids_.push_back(p);
            }
        // Anchors: keyframes outside the window ranked by how many window points they see.
        anchor_count_.resize(map.keyframes().size(), 0);
        anchors_.clear();
        for (const MapId p : point_ids_)
            for (const MapObservation& o : map.point(p).observations)
                if (slot_[o.keyframe] == kNone && anchor_count_[o.keyframe]++ == 0) anchors_.push_back({o.keyframe, 0});
        for (CovisibleKeyFrame& a : anchors_) a.shared = anchor_count_[a.keyframe], anchor_count_[a.keyframe] = 0;
        std::sort(anchors_.begin(), anchors_.end(), [](const CovisibleKeyFrame& a, const CovisibleKeyFrame& b) {
            return a.shared != b.shared ? a.shared > b.shared : a.keyframe < b.keyframe;
        });
        for (std::size_t k = 0; k < anchors_.size() && k < config_.max_fixed_keyframes; ++k) {
            slot_[anchors_[k].keyframe] = static_cast<std::uint32_t>(keyframe_ids_.size());
            keyframe_ids_.push_back(anchors_[k].keyframe);
        }
        for (std::size_t k = 0; k < keyframe_ids_.size(); ++k) {
            problem.keyframe_poses.push_back(map.keyframe(keyframe_ids_[k]).camera_from_world);
            problem.keyframe_fixed.push_back(k >= free_count || keyframe_ids_[k] == 0 ? 1 : 0);
        }
        if (std::find(problem.keyframe_fixed.begin(), problem.keyframe_fixed.end(), 1) == problem.keyframe_fixed.end()) {
            const auto oldest = std::min_element(keyframe_ids_.begin(), keyframe_ids_.end()) - keyframe_ids_.begin();
            problem.keyframe_fixed[static_cast<std::size_t>(oldest)] = 1;
        }
        observation_keyframe_.clear();
        for (std::size_t j = 0; j < point_ids_.size(); ++j) {
            const MapPoint& p = map.point(point_ids_[j]);
            problem.points_world.push_back(p.position_world);
            for (const MapObservation& o : p.observations) {
                if (slot_[o.keyframe] == kNone) continue;
                const MapKeypoint& k = map.keyframe(o.keyframe).keypoints[o.keypoint];
                BundleObservation b;
                b.keyframe = slot_[o.keyframe];
                b.point = static_cast<std::uint32_t>(j);
                b.u = k.u;
                b.v = k.v;
                b.right_u = map.is_stereo_observation(k) ? static_cast<double>(k.right_u) : std::numeric_limits<double>::quiet_NaN();
                b.octave = k.octave;
                problem.observations.push_back(b);
                observation_keyframe_.push_back(o.keyframe);
            }
        }
        for (const MapId kf : keyframe_ids_) slot_[kf] = kNone;
    }

    /// Writes an ok result back: free keyframes' poses, points' positions; outlier observations
    /// are erased (a point left with one stereo view is retired). Returns the observations
    /// erased; nothing changes when !result.ok.
    std::size_t apply(LocalMap& map, const BundleProblem& problem, const BundleResult& result) {
        if (!result.ok || problem.keyframe_poses.size() != keyframe_ids_.size() ||
            problem.points_world.size() != point_ids_.size())
            return 0;
        for (std::size_t k = 0; k < keyframe_ids_.size(); ++k)
            if (problem.keyframe_fixed[k] == 0) map.keyframe(keyframe_ids_[k]).camera_from_world = {
                    Eigen::Quaterniond(problem.keyframe_poses[k].rotation).normalized().toRotationMatrix(),
                    problem.keyframe_poses[k].translation};
        for (std::size_t j = 0; j < point_ids_.size(); ++j) map.point(point_ids_[j]).position_world = problem.points_world[j];
        std::size_t erased = 0;
        if (result.observation_inlier.size() == problem.observations.size())
            for (std::size_t o = 0; o < problem.observations.size(); ++o) {
                if (result.observation_inlier[o] != 0) continue;
                const MapId p = point_ids_[problem.observations[o].point];
                if (map.point(p).bad) continue;
                map.erase_observation(p, observation_keyframe_[o]);
                ++erased;
            }
        for (const MapId p : point_ids_)
            if (!map.point(p).bad) map.update_point(p);
        return erased;
    }

    /// Map ids of the problem's keyframes (free ones first) and points, from the last fill().
    [[nodiscard]] const std::vector<MapId>& keyframe_ids() const noexcept { return keyframe_ids_; }
    [[nodiscard]] const std::vector<MapId>& point_ids() const noexcept { return point_ids_; }

private:
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

    BundleWindowConfig config_;
    std::vector<MapId> keyframe_ids_, point_ids_, observation_keyframe_;
    std::vector<std::uint32_t> slot_, anchor_count_;
    std::vector<std::size_t> point_stamp_;
    std::size_t stamp_ = 0;
    std::vector<CovisibleKeyFrame> covisible_, anchors_;
};

}  // namespace mlpslam
