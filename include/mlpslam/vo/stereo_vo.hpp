#pragma once
/// @file vo/stereo_vo.hpp
/// StereoVo: a frame-to-frame stereo visual odometry on the example frontend with a
/// FilterPipeline in the loop. Each frame is matched to the previous one by projection with the
/// constant-velocity motion model (descriptor matching as the fallback), the pipeline labels the
/// points and solves the pose, and the camera pose is chained. Part of mlpslam::opencv.

#include <mlpslam/frame.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam::vo {

/// Settings of StereoVo.
struct StereoVoConfig {
    opencv::OrbFrontendConfig frontend;  ///< extraction and matching
    /// Fewer matches by projection than this, or a failed pose after them, and the frame is
    /// matched again by descriptor (ORB-SLAM2 falls back from the motion model to the reference
    /// keyframe in the same situation).
    std::size_t min_projection_matches = 100;
    /// The velocity of the tracked frames is a measured motion model (FrameData::
    /// motion_prior_measured), so the pose solver refuses a consensus that contradicts it (a
    /// large mover taken for the world: PoseFailure::ContradictsMotionModel, the frame goes on
    /// from the model). After this many such frames in a row with no other measurement of the
    /// pose (a map that tracked it: correct_last_pose), the model is no longer trusted and the
    /// points' consensus is taken again: a model must not hold the track forever. 0: the
    /// velocity is never handed over as measured.
    std::size_t max_frames_on_motion_model = 10;
};

/// What StereoVo did with one frame.
struct StereoVoFrame {
    std::size_t index = 0;            ///< frame number from 0
    bool tracked = false;             ///< the pipeline's fine pose succeeded (frame 0: true)
    bool descriptor_fallback = false; ///< matched by descriptor (no or a failed projection match)
    std::size_t matches = 0;          ///< correspondences handed to the pipeline
    /// Why the pose failed (empty when tracked); the pose then comes from the motion model.
    std::string_view failure;
    opencv::FrontendTimings frontend;         ///< extraction, stereo matching, temporal matching (all attempts)
    FrameReport report;               ///< the pipeline's report (default for frame 0)
};

/// Frame-to-frame stereo VO. `Pipeline` is a FilterPipeline (or anything with the same
/// process(FrameData&) -> const FrameReport&). Poses are T_{world<-camera}, world = the first
/// camera.
template <class Pipeline>
class StereoVo {
public:
    /// @throws InvalidArgument when the camera or the frontend settings cannot be used.
    StereoVo(StereoCamera camera, StereoVoConfig config, Pipeline pipeline)
        : camera_(camera), config_(config), frontend_(camera, config.frontend), pipeline_(std::move(pipeline)) {}

    /// Tracks the next stereo pair (8-bit grey or BGR, same size); `boxes` are the detections in
    /// its left image, `box_is_moving` their ground-truth moving flags (Oracle mode only; may be
    /// empty otherwise). The images are copied: the caller may reuse its buffers.
    /// @throws InvalidArgument from the frontend for empty or mismatched images, and from the
    /// pipeline for Oracle without flags.
    const StereoVoFrame& track(const cv::Mat& left, const cv::Mat& right, std::span<const ObjectBox> boxes,
                               std::span<const std::uint8_t> box_is_moving = {}) {
        result_ = StereoVoFrame{};
        result_.index = poses_.size();
        opencv::StereoFrame current = frontend_.process(left, right);
        result_.frontend = frontend_.last_timings();
        to_gray(left, current_left_);
        current_ids_.assign(current.size(), kNoPointId);
        if (poses_.empty()) {
            poses_.push_back(RigidMotion::identity());
            result_.tracked = true;
        } else {
            // No motion model before the first tracked pair: the identity prior would find only
            // the far points (near ones move beyond the search window) and pull the translation to
            // zero (docs/local_map.md, "the first frames"), so the first pair matches by descriptor.
            const bool by_projection = match(current, !motion_model_);
            const FrameReport* report = &run_pipeline(boxes, box_is_moving, false);
            if (by_projection && !report->fine.ok) {
                match(current, true);
                report = &run_pipeline(boxes, box_is_moving, true);
            }
            result_.report = *report;
            result_.tracked = report->fine.ok;
            if (!result_.tracked) result_.failure = failure_reason(report->fine);
            frames_on_motion_model_ =
                report->fine.failure == PoseFailure::ContradictsMotionModel ? frames_on_motion_model_ + 1 : 0;
            // A failed frame goes on from the motion model; the runner reports it.
            const RigidMotion current_from_previous = result_.tracked ? frame_.fine_motion : velocity_;
            velocity_ = current_from_previous;
            motion_model_ = motion_model_ || result_.tracked;
            poses_.push_back(poses_.back() * current_from_previous.inverse());
        }
        // every keypoint not matched to the previous frame starts a feature track of its own
        for (std::uint64_t& id : current_ids_)
            if (id == kNoPointId) id = next_point_id_++;
        std::swap(previous_ids_, current_ids_);
        previous_ = std::move(current);
        std::swap(previous_left_, current_left_);
        return result_;
    }

    /// T_{world<-camera} of every frame tracked so far.
    [[nodiscard]] const std::vector<RigidMotion>& poses() const noexcept { return poses_; }
    /// The last frame handed to the pipeline (its labels, errors and motions), valid until the
    /// next track().
    [[nodiscard]] const FrameData& frame() const noexcept { return frame_; }
    /// The last frame's correspondences.
    [[nodiscard]] const std::vector<Correspondence>& correspondences() const noexcept { return matches_; }
    /// The last frame's result.
    [[nodiscard]] const StereoVoFrame& last() const noexcept { return result_; }
    /// The last frame's keypoints, descriptors and stereo depths (valid until the next track()).
    [[nodiscard]] const opencv::StereoFrame& last_frame() const noexcept { return previous_; }
    /// The (previous, current) keypoint indices of the last frame's correspondences, in the
    /// same order as correspondences().
    [[nodiscard]] const std::vector<std::pair<int, int>>& keypoint_pairs() const noexcept { return pairs_; }
    /// Replaces the last frame's pose T_{world<-camera} by a better one (a tracker that refines
    /// it against a map); the motion model follows, so the next frame is predicted from it.
    /// `measured`: the pose was measured (the map tracked it), which also measures the model.
    void correct_last_pose(const RigidMotion& world_from_camera, bool measured = true) {
        if (poses_.empty()) return;
        if (measured) frames_on_motion_model_ = 0;
        poses_.back() = world_from_camera;
        if (poses_.size() >= 2) velocity_ = world_from_camera.inverse() * poses_[poses_.size() - 2];
    }
    [[nodiscard]] Pipeline& pipeline() noexcept { return pipeline_; }
    [[nodiscard]] const StereoCamera& camera() const noexcept { return camera_; }

private:
    static void to_gray(const cv::Mat& image, cv::Mat& out) {
        if (image.type() == CV_8UC1)
            image.copyTo(out);
        else
            cv::cvtColor(image, out, cv::COLOR_BGR2GRAY);
    }

    template <class Estimate>
    static std::string_view failure_reason(const Estimate& e) {
        if constexpr (requires { e.failure_text(); }) {
            return e.failure_text();
        } else {
            return "pose solver failed";
        }
    }

    // Matches previous_ to `current`: by projection with the motion model unless `by_descriptor`
    // or too few matches. Returns true when the projection matches were kept.
    bool match(const opencv::StereoFrame& current, bool by_descriptor) {
        double temporal_ms = 0;
        if (!by_descriptor) {
            frontend_.match(previous_, current, &velocity_, matches_, &pairs_);
            temporal_ms += frontend_.last_timings().temporal_ms;
        }
        const bool keep = !by_descriptor && matches_.size() >= config_.min_projection_matches;
        if (!keep) {
            frontend_.match(previous_, current, nullptr, matches_, &pairs_);
            temporal_ms += frontend_.last_timings().temporal_ms;
            result_.descriptor_fallback = true;
        }
        result_.frontend.temporal_ms += temporal_ms;
        result_.matches = matches_.size();
        return keep;
    }

    // Hands the matches to the pipeline; `repeat`: the second attempt at the same frame.
    const FrameReport& run_pipeline(std::span<const ObjectBox> boxes, std::span<const std::uint8_t> box_is_moving,
                                    bool repeat) {
        // each correspondence carries its previous keypoint's feature track on
        std::fill(current_ids_.begin(), current_ids_.end(), kNoPointId);
        point_ids_.resize(pairs_.size());
        for (std::size_t j = 0; j < pairs_.size(); ++j) {
            const std::uint64_t id = previous_ids_[static_cast<std::size_t>(pairs_[j].first)];
            current_ids_[static_cast<std::size_t>(pairs_[j].second)] = id;
            point_ids_[j] = id;
        }
        frame_.point_ids = point_ids_;
        frame_.repeat_of_last_frame = repeat;
        frame_.camera = camera_;
        frame_.correspondences = matches_;
        frame_.boxes = boxes;
        frame_.box_is_moving = box_is_moving;
        frame_.previous_left = opencv::gray_view(previous_left_);
        frame_.current_left = opencv::gray_view(current_left_);
        frame_.motion_prior = velocity_;
        frame_.motion_prior_measured = motion_model_ && frames_on_motion_model_ < config_.max_frames_on_motion_model;
        return pipeline_.process(frame_);
    }

    StereoCamera camera_;
    StereoVoConfig config_;
    opencv::StereoOrbFrontend frontend_;
    Pipeline pipeline_;
    opencv::StereoFrame previous_;
    cv::Mat previous_left_, current_left_;
    std::vector<Correspondence> matches_;
    std::vector<std::pair<int, int>> pairs_;
    // feature-track identities (FrameData::point_ids): of the previous frame's keypoints, of the
    // current frame's, and of each correspondence
    std::vector<std::uint64_t> previous_ids_, current_ids_, point_ids_;
    std::uint64_t next_point_id_ = 1;
    FrameData frame_;
    RigidMotion velocity_ = RigidMotion::identity();
    bool motion_model_ = false;  ///< velocity_ was measured (a frame pair was tracked)
    /// frames in a row whose pose came from the model because the points contradicted it
    std::size_t frames_on_motion_model_ = 0;
    std::vector<RigidMotion> poses_;
    StereoVoFrame result_;
};

}  // namespace mlpslam::vo
