#pragma once
/// @file detection/sort_tracker.hpp
/// SortTracker: SORT (Bewley et al. 2016) on Detection's: a BoxKalmanFilter per track, Hungarian
/// assignment on 1 - IoU between detections and predicted tracks, track birth, confirmation and
/// death; gives ObjectBox'es with stable track ids.

#include <mlpslam/detection/assignment.hpp>
#include <mlpslam/detection/box_kalman.hpp>
#include <mlpslam/detection/noisy_detector.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Settings of SortTracker. Defaults are for KITTI at 10 Hz (SORT's own, 30 Hz MOT: IoU 0.3,
/// max_age 1, min_hits 3).
struct SortConfig {
    double iou_threshold = 0.3;  ///< a detection-track pair with a lower IoU is not a match (SORT's value)
    /// Frames a track lives on without a matched detection. 2 at 10 Hz (0.2 s): independent misses
    /// at the default 10 % rate rarely come three in a row (0.1 %), and an object's image motion
    /// over 0.2 s is still predictable at constant velocity.
    int max_age = 2;
    /// Matched detections that confirm a track (it is output from then on). 1 (since session 19;
    /// was 2): a new object is masked from its first detection. For a SLAM system an object left
    /// unmasked for one frame is not one frame's error: its points enter the map, and in the
    /// first frames they become the map (on the suite's `overtake` with the stand-in's boxes, a
    /// truck ahead confirmed only at frame 2 had every mode with boxes follow it, 7-42 m; with 1,
    /// 0.11-0.26 m, docs/detection.md). A false positive shows instead, for its frame and the
    /// max_age frames it coasts: a few static points refused three times. Tried and not kept: a
    /// track coasting only from its second hit (the false positive shown once) left a truck
    /// detected at frame 0 and missed at frame 1 unmasked, and `full` followed it (35 m).
    /// 2 keeps most false positives out (SORT's 3 at 30 Hz).
    int min_hits = 1;
    /// Output a confirmed track's predicted box in the frames it is coasting (missed, at most
    /// max_age): a missed mover stays masked. SORT outputs only tracks matched in the frame.
    bool output_coasting = true;
    BoxKalmanConfig kalman;

    /// @throws InvalidArgument naming the first bad field.
    void validate() const {
        if (!(std::isfinite(iou_threshold) && iou_threshold >= 0.0 && iou_threshold < 1.0))
            throw InvalidArgument("SortConfig: iou_threshold must be in [0, 1)");
        if (max_age < 0) throw InvalidArgument("SortConfig: max_age must be >= 0");
        if (min_hits < 1) throw InvalidArgument("SortConfig: min_hits must be >= 1");
        kalman.validate();
    }
};

/// One output box of the tracker.
struct TrackedBox {
    ObjectBox object;                ///< the track's box (Kalman estimate), majority class, last score, track id
    /// Moving flag for the Oracle mode: that of the ground-truth box the track's detection of
    /// this frame came from (its last detection's when coasting); 0 for a false positive.
    std::uint8_t moving = 0;
    int truth_index = -1;            ///< ground-truth box of this frame's detection; -1 (false positive or coasting)
    bool coasting = false;           ///< no detection this frame: the predicted box
};

/// SORT on one stream of frames (call update once per frame, in order).
/// @note Bewley, Ge, Ott, Ramos, Upcroft, "Simple Online and Realtime Tracking", ICIP 2016.
/// Two departures, both for a 10 Hz stream with misses: a track once confirmed stays confirmed
/// (DeepSORT's rule; SORT hides a track again until min_hits new hits in a row after any miss),
/// and coasting tracks are output (SortConfig::output_coasting). No warm-up exception (SORT
/// outputs every track in the first min_hits frames): with min_hits 1 there is nothing to except.
class SortTracker {
public:
    /// @throws InvalidArgument from SortConfig::validate().
    explicit SortTracker(const SortConfig& config = {}) : config_(config) { config_.validate(); }

    /// Advances to the next frame with its detections; returns the confirmed tracks' boxes,
    /// clipped to a `width_px` x `height_px` image (empty boxes left out), in track-id order.
    /// The span is valid until the next call.
    std::span<const TrackedBox> update(std::span<const Detection> detections, int width_px, int height_px) {
        for (auto& t : tracks_) t.filter.predict();
        // cost 1 - IoU, detections x tracks
        cost_.resize(static_cast<Eigen::Index>(detections.size()), static_cast<Eigen::Index>(tracks_.size()));
        predicted_.clear();
        for (const auto& t : tracks_) predicted_.push_back(t.filter.box());
        for (std::size_t d = 0; d < detections.size(); ++d)
            for (std::size_t k = 0; k < tracks_.size(); ++k)
                cost_(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(k)) =
                    1.0 - box_iou(detections[d].object.box, predicted_[k]);
        const std::span<const int> match = solver_.solve(cost_);
        track_matched_.assign(tracks_.size(), -1);
        for (std::size_t d = 0; d < detections.size(); ++d) {
            const int k = match[d];
            if (k < 0 || 1.0 - cost_(static_cast<Eigen::Index>(d), k) < config_.iou_threshold) continue;
            track_matched_[static_cast<std::size_t>(k)] = static_cast<int>(d);
        }
        detection_used_.assign(detections.size(), 0);
        for (std::size_t k = 0; k < tracks_.size(); ++k) {
            Track& t = tracks_[k];
            const int d = track_matched_[k];
            if (d < 0) {
                ++t.frames_since_update;
                t.truth_index = -1;
                continue;
            }
            const Detection& det = detections[static_cast<std::size_t>(d)];
            detection_used_[static_cast<std::size_t>(d)] = 1;
            t.filter.update(det.object.box);
            t.observe(det);
        }
        // tracks past max_age die; unmatched valid detections start tracks
        std::erase_if(tracks_, [&](const Track& t) { return t.frames_since_update > config_.max_age; });
        for (std::size_t d = 0; d < detections.size(); ++d) {
            if (detection_used_[d] || !detections[d].object.box.is_valid()) continue;
            Track t{BoxKalmanFilter(detections[d].object.box, config_.kalman)};
            t.id = next_id_++;
            t.observe(detections[d]);
            tracks_.push_back(t);
        }
        out_.clear();
        for (const auto& t : tracks_) {
            if (t.hits < config_.min_hits) continue;
            if (t.frames_since_update > 0 && !config_.output_coasting) continue;
            TrackedBox b;
            b.object.object_class = t.majority_class();
            b.object.track_id = t.id;
            b.object.score = t.score;
            b.object.box = t.filter.box().clipped(static_cast<float>(width_px), static_cast<float>(height_px));
            if (!b.object.box.is_valid()) continue;
            b.moving = t.moving;
            b.truth_index = t.truth_index;
            b.coasting = t.frames_since_update > 0;
            out_.push_back(b);
        }
        return out_;
    }

    /// Live tracks (confirmed or not).
    [[nodiscard]] std::size_t track_count() const noexcept { return tracks_.size(); }
    /// Tracks started so far (the next id).
    [[nodiscard]] int tracks_started() const noexcept { return next_id_; }

private:
    static constexpr std::size_t kClasses = 10;  // ObjectClass values
    struct Track {
        BoxKalmanFilter filter;
        int id = 0;
        int hits = 0;
        int frames_since_update = 0;
        float score = 0.0f;
        std::uint8_t moving = 0;
        int truth_index = -1;
        ObjectClass last_class = ObjectClass::Unknown;
        std::array<int, kClasses> class_votes{};

        void observe(const Detection& d) noexcept {
            ++hits;
            frames_since_update = 0;
            score = d.object.score;
            moving = d.truth_moving;
            truth_index = d.truth_index;
            last_class = d.object.object_class;
            ++class_votes[static_cast<std::size_t>(d.object.object_class)];
        }
        // The most voted class; ties go to the last detection's class, then to the lower value.
        [[nodiscard]] ObjectClass majority_class() const noexcept {
            std::size_t best = static_cast<std::size_t>(last_class);
            for (std::size_t c = 0; c < kClasses; ++c)
                if (class_votes[c] > class_votes[best]) best = c;
            return static_cast<ObjectClass>(best);
        }
    };

    SortConfig config_;
    std::vector<Track> tracks_;
    int next_id_ = 0;
    AssignmentSolver solver_;
    Eigen::MatrixXd cost_;
    std::vector<BoundingBox> predicted_;
    std::vector<int> track_matched_;
    std::vector<unsigned char> detection_used_;
    std::vector<TrackedBox> out_;
};

}  // namespace mlpslam
