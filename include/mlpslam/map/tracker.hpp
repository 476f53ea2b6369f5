#pragma once
/// @file map/tracker.hpp
/// LocalMapTracker: tracks a frame against the local map and maintains the map, with the
/// filters' verdicts (MapFrame::excluded) deciding what is matched and what becomes a map point.
/// Per frame: the previous frame's map points carried over the frame-to-frame matches, the local
/// window, the projection search, PoseOptimizer from the predicted pose, retirement by dynamic
/// votes and by repeated pose outliers; then the keyframe decision, point creation, point
/// culling, point fusion with the neighbouring keyframes (map/point_fusion.hpp) and keyframe
/// culling (map/keyframe_culling.hpp), both off by default, and local bundle adjustment
/// through any LocalBundleAdjuster, inline, or on a BundleThread so that the tracker never waits
/// for it (map/bundle_thread.hpp). Its settings and report: map/tracker_report.hpp. Eigen only.
/// @note docs/local_map.md; ORB-SLAM2 Tracking::TrackLocalMap, CreateNewKeyFrame and
/// LocalMapping::Run (keyframe insertion and culling stay on the tracking thread: the map has one
/// writer).

#include <mlpslam/camera.hpp>
#include <mlpslam/map/bundle.hpp>
#include <mlpslam/map/bundle_thread.hpp>
#include <mlpslam/map/bundle_window.hpp>
#include <mlpslam/map/keyframe_culling.hpp>
#include <mlpslam/map/keyframe_policy.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/local_window.hpp>
#include <mlpslam/map/point_fusion.hpp>
#include <mlpslam/map/projection_search.hpp>
#include <mlpslam/map/tracker_report.hpp>
#include <mlpslam/map/types.hpp>
#include <mlpslam/pose/solver.hpp>

#include <Eigen/Geometry>

#include <chrono>
#include <concepts>
#include <cstddef>
#include <limits>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam {

namespace detail {

/// `m` with its rotation projected back onto SO(3) (a unit quaternion), so chained poses do not
/// drift away from orthonormality.
[[nodiscard]] inline RigidMotion orthonormalized(const RigidMotion& m) {
    return {Eigen::Quaterniond(m.rotation).normalized().toRotationMatrix(), m.translation};
}

}  // namespace detail

/// Tracks frames against a local map it builds. Poses are T_{camera<-world}; world = the first
/// frame's camera unless the first prediction says otherwise. Not thread-safe.
class LocalMapTracker {
public:
    /// @throws InvalidArgument for an invalid camera or configuration.
    LocalMapTracker(StereoCamera camera, LocalMapTrackerConfig config = {})
        : config_(config), map_(camera, config.map), window_(config.window), search_(config.search),
          optimizer_(config.pose), bundle_(config.bundle), fuser_(config.fusion), culler_(config.culling), far_check_(config.far_check) {
        config_.keyframes.validate();
        if (!(config_.max_motion_model_deviation_m > 0.0))
            throw InvalidArgument("LocalMapTrackerConfig: max_motion_model_deviation_m must be positive (infinity: no check)");
    }

    /// Tracks `frame` (keypoints and exclusions filled; map_points cleared): `from_previous`
    /// holds the (previous keypoint, current keypoint) pairs of the frame-to-frame matches,
    /// `predicted` the pose to start from, `motion_model` (optional) T_{camera<-world} of the
    /// measured constant-velocity model, against which the map's pose is checked
    /// (max_motion_model_deviation_m). Writes frame.map_points and frame.camera_from_world
    /// (the prediction when tracking fails). The first frame becomes the first keyframe with a
    /// point per admitted stereo keypoint. A failed frame becomes a keyframe that seeds new points,
    /// so the map recovers.
    /// With a BackgroundBundleAdjuster, a finished BA is written back first; a keyframe then
    /// hands its window over and the frame goes on without waiting; a new keyframe while one is
    /// still running interrupts it (or waits for it: interrupt_background_ba) and writes it back
    /// before inserting itself; and while one runs,
    /// mapping is not idle for the keyframe decision (KeyFramePolicy::mapping_idle), as ORB-SLAM2's.
    template <LocalBundleAdjuster Adjuster>
    const MapTrackReport& track(MapFrame& frame, std::span<const std::pair<int, int>> from_previous,
                                const RigidMotion& predicted, Adjuster& adjuster,
                                const RigidMotion* motion_model = nullptr) {
        report_ = MapTrackReport{};
        report_.far_stereo = map_.far_stereo_trusted();
        if constexpr (BackgroundBundleAdjuster<Adjuster>)
            if (adjuster.busy() && adjuster.finished()) collect_bundle(adjuster, false);
        const auto t0 = Clock::now();
        frame.camera_from_world = detail::orthonormalized(predicted);
        if (map_.empty()) {
            report_.ok = true;
            report_.track_ms = ms_since(t0);
            insert_keyframe(frame, true, adjuster);
            return report_;
        }
        carry_over(frame, from_previous);
        window_.collect(map_, frame, map_.last_keyframe());
        report_.local_keyframes = window_.keyframes().size();
        report_.local_points = window_.points().size();
        search_.index(frame);
        const ProjectionSearchStats stats = search_.search(map_, window_.points(), frame);
        report_.searched = stats.matched;
        report_.in_frustum = stats.in_frustum;
        report_.dynamic_votes += stats.dynamic_votes;
        solve_pose(frame, predicted, motion_model);
        retire_voted();
        KeyFramePolicy policy = config_.keyframes;
        if constexpr (BackgroundBundleAdjuster<Adjuster>) policy.mapping_idle = policy.mapping_idle && !adjuster.busy();
        const bool keyframe = report_.ok ? need_keyframe(policy, evidence(frame))
                                         : frame.index > map_.keyframe(map_.last_keyframe()).frame_index;
        report_.track_ms = ms_since(t0);
        if (keyframe) insert_keyframe(frame, !report_.ok, adjuster);
        else previous_map_points_.assign(frame.map_points.begin(), frame.map_points.end());
        return report_;
    }

    /// Waits for a background BA still running and writes it back, so the map is final. Returns
    /// whether there was one; last_report() then holds only that BA's fields. Nothing to do inline.
    template <LocalBundleAdjuster Adjuster>
    bool finish_mapping(Adjuster& adjuster) {
        if constexpr (BackgroundBundleAdjuster<Adjuster>)
            if (adjuster.busy()) {
                report_ = MapTrackReport{};
                collect_bundle(adjuster, false);
                return true;
            }
        return false;
    }

    [[nodiscard]] const LocalMap& map() const noexcept { return map_; }
    [[nodiscard]] const LocalMapTrackerConfig& config() const noexcept { return config_; }
    [[nodiscard]] const MapTrackReport& last_report() const noexcept { return report_; }
    /// The far-disparity check's state (its decision is the map's far_stereo_trusted()).
    [[nodiscard]] const FarStereoCheck& far_check() const noexcept { return far_check_; }

private:
    using Clock = std::chrono::steady_clock;
    [[nodiscard]] static double ms_since(Clock::time_point t) noexcept {
        return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
    }

    void vote(MapId id) {
        ++map_.point(id).dynamic_votes;
        ++report_.dynamic_votes;
        voted_.push_back(id);
    }

    // The previous frame's map points follow the frame-to-frame matches (ORB-SLAM2's motion-model
    // tracking); a match onto a refused keypoint is a dynamic vote instead.
    void carry_over(MapFrame& frame, std::span<const std::pair<int, int>> from_previous) {
        voted_.clear();
        for (const auto& [ip, ic] : from_previous) {
            if (ip < 0 || ic < 0 || static_cast<std::size_t>(ip) >= previous_map_points_.size() ||
                static_cast<std::size_t>(ic) >= frame.keypoints.size())
                continue;
            const MapId id = previous_map_points_[static_cast<std::size_t>(ip)];
            if (id == kNoMapId || map_.point(id).bad) continue;
            MapPoint& p = map_.point(id);
            const auto k = static_cast<std::size_t>(ic);
            if (frame.excluded[k] != 0) {
                vote(id);
                continue;
            }
            if (frame.map_points[k] != kNoMapId || p.matched_in_frame == frame.index) continue;
            frame.map_points[k] = id;
            p.matched_in_frame = frame.index;
            ++p.visible;
            ++report_.carried;
        }
    }

    // The camera centres of two T_{camera<-world} lie within max_motion_model_deviation_m.
    [[nodiscard]] bool agrees(const RigidMotion& a, const RigidMotion& b) const noexcept {
        return (camera_center_world(a) - camera_center_world(b)).norm() <= config_.max_motion_model_deviation_m;
    }

    // PoseOptimizer on the matched points, expressed in the predicted camera, from identity; a
    // pose that contradicts `motion_model` is solved again from the model's own inliers alone.
    void solve_pose(MapFrame& frame, const RigidMotion& predicted, const RigidMotion* motion_model) {
        const StereoCamera& cam = map_.camera();
        points_.clear();
        point_keypoint_.clear();
        for (std::size_t k = 0; k < frame.keypoints.size(); ++k) {
            const MapId id = frame.map_points[k];
            if (id == kNoMapId) continue;
            const Eigen::Vector3d x = predicted * map_.point(id).position_world;
            if (!(x.z() > 1e-3)) {
                frame.map_points[k] = kNoMapId;
                continue;
            }
            const MapKeypoint& kp = frame.keypoints[k];
            Correspondence c;
            const Eigen::Vector2d uv = cam.project(x);
            c.u1 = static_cast<float>(uv.x());
            c.v1 = static_cast<float>(uv.y());
            c.depth1_m = static_cast<float>(x.z());
            c.u2 = kp.u;
            c.v2 = kp.v;
            c.octave = kp.octave;
            c.right_u2 = map_.is_stereo_observation(kp) ? kp.right_u : std::numeric_limits<float>::quiet_NaN();
            points_.push_back(c);
            point_keypoint_.push_back(static_cast<std::uint32_t>(k));
        }
        use_.assign(points_.size(), 1);
        PoseEstimate e = optimizer_.solve(cam, points_, use_, RigidMotion::identity());
        if (motion_model != nullptr && e.ok && !agrees(e.motion * predicted, *motion_model)) {
            report_.refused_consensus = true;
            // the model in the predicted camera, as the points are
            e = optimizer_.solve_explained_by(cam, points_, use_, *motion_model * predicted.inverse());
            if (e.ok && !agrees(e.motion * predicted, *motion_model)) {
                e.ok = false;
                e.failure = PoseFailure::ContradictsMotionModel;
            }
        }
        if (!e.ok || e.inliers < config_.min_inliers) {
            report_.failure = !e.ok ? e.failure_text() : "too few local-map inliers";
            report_.inliers = e.ok ? e.inliers : 0;
            for (auto& m : frame.map_points) m = kNoMapId;
            // the prediction may be the contradicted consensus itself: the frame takes the model
            if (report_.refused_consensus) frame.camera_from_world = detail::orthonormalized(*motion_model);
            return;
        }
        report_.ok = true;
        report_.inliers = e.inliers;
        report_.translation_sigma_m = e.translation_sigma_m;
        frame.camera_from_world = detail::orthonormalized(e.motion * predicted);
        const auto inliers = optimizer_.inliers();
        for (std::size_t j = 0; j < points_.size(); ++j) {
            const std::size_t k = point_keypoint_[j];
            MapPoint& p = map_.point(frame.map_points[k]);
            if (inliers[j] != 0) {
                ++p.found;
                p.outlier_streak = 0;
                continue;
            }
            frame.map_points[k] = kNoMapId;
            if (++p.outlier_streak >= config_.outlier_streak_to_retire) {
                map_.retire(p.id);
                ++report_.retired_outliers;
            }
        }
    }

    void retire_voted() {
        auto check = [&](MapId id) {
            const MapPoint& p = map_.point(id);
            if (p.bad || p.dynamic_votes < config_.dynamic_votes_to_retire ||
                p.dynamic_votes < config_.dynamic_vote_ratio * p.found)
                return;
            map_.retire(id);
            ++report_.retired_dynamic;
        };
        for (const MapId id : voted_) check(id);
        for (const MapId id : window_.points()) check(id);
    }

    [[nodiscard]] KeyFrameEvidence evidence(const MapFrame& frame) const {
        KeyFrameEvidence e;
        e.frames_since_last = frame.index - map_.keyframe(map_.last_keyframe()).frame_index;
        e.keyframes = map_.live_keyframe_count();
        e.inliers = report_.inliers;
        if (window_.reference() != kNoMapId)
            e.reference_tracked = map_.tracked_points(window_.reference(), e.keyframes > 2 ? 3 : 2);
        const double close = map_.close_depth_m();
        for (std::size_t k = 0; k < frame.keypoints.size(); ++k) {
            const MapKeypoint& kp = frame.keypoints[k];
            if (!kp.has_depth() || kp.depth_m > close) continue;
            if (frame.map_points[k] != kNoMapId) ++e.close_tracked;
            else if (frame.excluded[k] == 0) ++e.close_untracked;
        }
        return e;
    }

    // Writes a BA result back into the map and the report.
    void write_back(const BundleResult& r) {
        report_.ba_finished = true;
        report_.bundle_adjusted = r.ok;
        report_.ba_interrupted = r.interrupted;
        report_.ba_solve_ms = r.solve_ms;
        if (!r.ok) report_.ba_failure = r.failure;
        report_.ba_outliers = bundle_.apply(map_, problem_, r);
        if (r.ok && map_.config().far_observations_mono) {
            report_.far_check = far_check_.measure(map_, bundle_.point_ids());
            map_.set_far_stereo_trusted(far_check_.trusted());
            report_.far_stereo = map_.far_stereo_trusted();
        }
    }

    // Takes the background BA back (asking it to stop early with `interrupt`) and writes it back.
    template <class Adjuster>
    void collect_bundle(Adjuster& adjuster, bool interrupt) {
        const auto t0 = Clock::now();
        double waited = 0;
        const BundleResult r = adjuster.collect(problem_, interrupt, &waited);
        write_back(r);
        report_.ba_wait_ms += waited;
        report_.ba_ms += ms_since(t0);
    }

    template <class Adjuster>
    void insert_keyframe(MapFrame& frame, bool all_stereo, Adjuster& adjuster) {
        if constexpr (BackgroundBundleAdjuster<Adjuster>)
            if (adjuster.busy()) collect_bundle(adjuster, config_.interrupt_background_ba);
        const auto t0 = Clock::now();
        const MapId kf = map_.add_keyframe(frame, all_stereo);
        report_.keyframe = true;
        report_.new_points = map_.last_created_points();
        report_.culled = map_.cull_recent_points(kf);
        report_.fusion = fuser_.fuse(map_, kf, window_);
        // A background BA still running was collected above, so no keyframe is in flight here.
        report_.culled_keyframes = culler_.cull(map_, kf, window_);
        report_.mapping_ms = ms_since(t0);
        if constexpr (BackgroundBundleAdjuster<Adjuster>) {
            const auto t1 = Clock::now();
            bundle_.fill(map_, kf, window_, problem_);
            adjuster.start(problem_);
            report_.ba_ms += ms_since(t1);
        } else if constexpr (kRunsBundleAdjustment<Adjuster>) {
            const auto t1 = Clock::now();
            bundle_.fill(map_, kf, window_, problem_);
            write_back(adjuster.adjust(problem_));
            report_.ba_ms = ms_since(t1);
        }
        const KeyFrame& k = map_.keyframe(kf);
        frame.camera_from_world = k.camera_from_world;
        frame.map_points.assign(k.map_points.begin(), k.map_points.end());
        previous_map_points_.assign(k.map_points.begin(), k.map_points.end());
    }

    LocalMapTrackerConfig config_;
    LocalMap map_;
    LocalWindow window_;
    ProjectionSearch search_;
    PoseOptimizer optimizer_;
    BundleWindow bundle_;
    PointFuser fuser_;
    KeyFrameCuller culler_;
    FarStereoCheck far_check_;
    BundleProblem problem_;
    MapTrackReport report_;
    std::vector<MapId> previous_map_points_, voted_;
    std::vector<Correspondence> points_;
    std::vector<std::uint32_t> point_keypoint_;
    std::vector<std::uint8_t> use_;
};

}  // namespace mlpslam
