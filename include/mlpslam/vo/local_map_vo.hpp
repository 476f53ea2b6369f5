#pragma once
/// @file vo/local_map_vo.hpp
/// LocalMapVo: stereo VO that tracks a local map, on the example frontend with a FilterPipeline
/// in the loop. Each frame goes through StereoVo first (frame-to-frame matching, the pipeline's
/// labels and fine pose); the labels then mark the frame's keypoints the filters refused, and
/// LocalMapTracker (map/tracker.hpp) refines the pose against the local map from the pipeline's
/// pose, decides keyframes, creates map points from admitted stereo keypoints only, culls, and
/// runs local BA through the Adjuster, inline or on a thread of its own (LocalMapVoConfig::
/// background_bundle_adjustment). Part of mlpslam::opencv. See docs/local_map.md.

#include <mlpslam/map/bundle_thread.hpp>
#include <mlpslam/map/bundle_window.hpp>
#include <mlpslam/map/tracker.hpp>
#include <mlpslam/types.hpp>
#include <mlpslam/vo/stereo_vo.hpp>

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstring>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam::vo {

/// Settings of LocalMapVo.
struct LocalMapVoConfig {
    StereoVoConfig vo;            ///< the frame-to-frame part (frontend, fallbacks)
    LocalMapTrackerConfig map;    ///< the local map (its pyramid is set from vo.frontend)
    /// Local BA runs on a BundleThread of its own: the tracker hands each keyframe's window over
    /// and goes on; a new keyframe interrupts a BA still running (ORB-SLAM2's behaviour) or waits
    /// for it (map.interrupt_background_ba). The
    /// trajectory then depends on how the two threads meet, so it varies from run to run. false
    /// (default): local BA runs inline after each keyframe, the same bytes every run.
    bool background_bundle_adjustment = false;
};

/// What LocalMapVo did with one frame: StereoVo's fields, then the map's.
struct LocalMapVoFrame : StereoVoFrame {
    bool map_tracked = false;          ///< the pose came from the local map
    std::string_view map_failure;      ///< why not (empty when map_tracked or frame 0)
    bool keyframe = false;             ///< the frame became a keyframe
    bool bundle_adjustment = false;    ///< the VO runs local BA (false with NoBundleAdjustment)
    std::size_t keyframes = 0;         ///< live keyframes in the map after this frame (culled ones left out)
    std::size_t culled_keyframes = 0;  ///< keyframes culled so far (LocalMapTrackerConfig::culling)
    std::size_t map_points = 0;        ///< good map points after this frame
    std::size_t map_matches = 0;       ///< map points matched (carried + searched)
    std::size_t map_inliers = 0;       ///< map points the pose kept
    std::size_t excluded = 0;          ///< keypoints the filters refused
    MapTrackReport map;                ///< the tracker's full report
};

/// Local-map stereo VO. `Pipeline` is a FilterPipeline, `Adjuster` a LocalBundleAdjuster (the
/// Ceres one of mlpslam/ceres/local_ba.hpp) or NoBundleAdjustment (no local BA; the frames say
/// so in bundle_adjustment). Poses are T_{world<-camera}, world = the first camera. Not movable
/// (a background BA thread holds the adjuster's address); destroying it stops that thread.
template <class Pipeline, class Adjuster = NoBundleAdjustment>
    requires LocalBundleAdjuster<Adjuster>
class LocalMapVo {
public:
    /// @throws InvalidArgument when the camera or the settings cannot be used.
    LocalMapVo(StereoCamera camera, LocalMapVoConfig config, Pipeline pipeline, Adjuster adjuster = {})
        : vo_(camera, config.vo, std::move(pipeline)), tracker_(camera, with_pyramid(config)),
          adjuster_(std::move(adjuster)) {
        if constexpr (kRunsBundleAdjustment<Adjuster>)
            if (config.background_bundle_adjustment) background_.emplace(adjuster_);
    }
    LocalMapVo(const LocalMapVo&) = delete;
    LocalMapVo& operator=(const LocalMapVo&) = delete;

    /// Tracks the next stereo pair, as StereoVo::track.
    const LocalMapVoFrame& track(const cv::Mat& left, const cv::Mat& right, std::span<const ObjectBox> boxes,
                                 std::span<const std::uint8_t> box_is_moving = {}) {
        const StereoVoFrame& f = vo_.track(left, right, boxes, box_is_moving);
        result_ = LocalMapVoFrame{};
        static_cast<StereoVoFrame&>(result_) = f;
        fill_map_frame(left.cols, left.rows, f.index, boxes, box_is_moving);
        const auto& poses = vo_.poses();
        const RigidMotion predicted = poses.back().inverse();
        // the measured constant-velocity model as T_{camera<-world}: the map's pose is checked against it
        std::optional<RigidMotion> model;
        if (f.index > 0 && vo_.frame().motion_prior_measured && poses.size() >= 2)
            model = vo_.frame().motion_prior * poses[poses.size() - 2].inverse();
        const RigidMotion* motion_model = model ? &*model : nullptr;
        const MapTrackReport& r = background_
                                      ? tracker_.track(frame_, vo_.keypoint_pairs(), predicted, *background_, motion_model)
                                      : tracker_.track(frame_, vo_.keypoint_pairs(), predicted, adjuster_, motion_model);
        vo_.correct_last_pose(frame_.camera_from_world.inverse(), r.ok);
        result_.map = r;
        result_.map_tracked = r.ok;
        if (!r.ok) result_.map_failure = r.failure;
        result_.tracked = f.tracked || r.ok;
        if (result_.tracked) result_.failure = {};
        result_.keyframe = r.keyframe;
        result_.bundle_adjustment = kRunsBundleAdjustment<Adjuster>;
        result_.keyframes = tracker_.map().live_keyframe_count();
        result_.culled_keyframes = tracker_.map().culled_keyframe_count();
        result_.map_points = tracker_.map().good_point_count();
        result_.map_matches = r.carried + r.searched;
        result_.map_inliers = r.inliers;
        return result_;
    }

    /// T_{world<-camera} of every frame tracked so far.
    [[nodiscard]] const std::vector<RigidMotion>& poses() const noexcept { return vo_.poses(); }
    /// The last frame handed to the pipeline.
    [[nodiscard]] const FrameData& frame() const noexcept { return vo_.frame(); }
    /// The last frame's frame-to-frame correspondences.
    [[nodiscard]] const std::vector<Correspondence>& correspondences() const noexcept { return vo_.correspondences(); }
    /// The last frame's result.
    [[nodiscard]] const LocalMapVoFrame& last() const noexcept { return result_; }
    /// The last frame as the map saw it (keypoints, exclusions, matched map points).
    [[nodiscard]] const MapFrame& map_frame() const noexcept { return frame_; }
    [[nodiscard]] const LocalMap& map() const noexcept { return tracker_.map(); }
    [[nodiscard]] Pipeline& pipeline() noexcept { return vo_.pipeline(); }
    [[nodiscard]] const StereoCamera& camera() const noexcept { return vo_.camera(); }
    /// The adjuster; with a background BA, only between finish_mapping() and the next track().
    [[nodiscard]] Adjuster& adjuster() noexcept { return adjuster_; }
    /// Local BA runs on its own thread.
    [[nodiscard]] bool background_bundle_adjustment() const noexcept { return background_.has_value(); }
    /// Waits for a background BA still running and writes it back, so map() is final; returns
    /// whether there was one (LocalMapTracker::finish_mapping).
    bool finish_mapping() { return background_ && tracker_.finish_mapping(*background_); }

private:
    static LocalMapTrackerConfig with_pyramid(const LocalMapVoConfig& config) {
        LocalMapTrackerConfig c = config.map;
        c.map.pyramid.scale_factor = config.vo.frontend.scale_factor;
        c.map.pyramid.levels = config.vo.frontend.levels;
        c.pose.scale_factor = config.vo.frontend.scale_factor;
        return c;
    }

    // The pipeline's verdict on a keypoint no correspondence judged (a pipeline type without
    // one refuses none).
    [[nodiscard]] bool refused_unjudged(float u, float v, std::span<const ObjectBox> boxes,
                                        std::span<const std::uint8_t> box_is_moving) {
        if constexpr (requires { vo_.pipeline().refuses_unjudged(u, v, boxes, box_is_moving); })
            return vo_.pipeline().refuses_unjudged(u, v, boxes, box_is_moving);
        else
            return false;
    }

    // Whether the pipeline refuses a point it labelled `label` (every non-static label for a
    // pipeline type that does not say).
    [[nodiscard]] bool refused(PointLabel label) {
        if constexpr (requires { vo_.pipeline().refuses(label); })
            return vo_.pipeline().refuses(label);
        else
            return !is_static(label);
    }

    void fill_map_frame(int width, int height, std::size_t index, std::span<const ObjectBox> boxes,
                        std::span<const std::uint8_t> box_is_moving) {
        const opencv::StereoFrame& s = vo_.last_frame();
        frame_.index = index;
        frame_.width = width;
        frame_.height = height;
        frame_.keypoints.resize(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            MapKeypoint& k = frame_.keypoints[i];
            k.u = s.keypoints[i].pt.x;
            k.v = s.keypoints[i].pt.y;
            k.octave = s.keypoints[i].octave;
            k.right_u = s.right_u[i];
            k.depth_m = s.depth_m[i];
            std::memcpy(k.descriptor.data(), s.descriptors.ptr<std::uint8_t>(static_cast<int>(i)), k.descriptor.size());
        }
        frame_.reset_matches();
        judged_.assign(s.size(), 0);
        const auto& pairs = vo_.keypoint_pairs();
        const auto& labels = vo_.frame().labels;
        if (index > 0)
            for (std::size_t j = 0; j < pairs.size() && j < labels.size(); ++j) {
                const auto k = static_cast<std::size_t>(pairs[j].second);
                judged_[k] = 1;
                frame_.excluded[k] = refused(labels[j]) ? 1 : 0;
            }
        for (std::size_t k = 0; k < s.size(); ++k) {
            if (judged_[k] == 0 && refused_unjudged(frame_.keypoints[k].u, frame_.keypoints[k].v, boxes, box_is_moving))
                frame_.excluded[k] = 1;
            result_.excluded += frame_.excluded[k];
        }
    }

    StereoVo<Pipeline> vo_;
    LocalMapTracker tracker_;
    Adjuster adjuster_;
    std::optional<BundleThread<Adjuster>> background_;  // after adjuster_: stopped before it goes
    MapFrame frame_;
    std::vector<std::uint8_t> judged_;
    LocalMapVoFrame result_;
};

}  // namespace mlpslam::vo
