#pragma once
/// @file detection/stand_in.hpp
/// The detector stand-in of a whole sequence: ground-truth boxes of every frame through
/// NoisyDetector and SortTracker, in frame order, deterministic in the seed. What
/// `mlpslam run --detector noisy` feeds the pipeline instead of the tracklet boxes.

#include <mlpslam/detection/noisy_detector.hpp>
#include <mlpslam/detection/sort_tracker.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/types.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// Where a run's boxes come from.
enum class DetectorKind : std::uint8_t {
    Ideal,  ///< the ground-truth boxes as they are (ids and flags from the labels)
    Noisy,  ///< NoisyDetector then SortTracker
};

/// "ideal" or "noisy".
[[nodiscard]] constexpr std::string_view to_string(DetectorKind k) noexcept { return k == DetectorKind::Ideal ? "ideal" : "noisy"; }

/// Parses "ideal" or "noisy"; nullopt otherwise.
[[nodiscard]] constexpr std::optional<DetectorKind> parse_detector_kind(std::string_view s) noexcept {
    if (s == "ideal") return DetectorKind::Ideal;
    if (s == "noisy") return DetectorKind::Noisy;
    return std::nullopt;
}

/// Settings of the stand-in.
struct DetectorStandInConfig {
    DetectorKind kind = DetectorKind::Ideal;
    std::uint64_t seed = 1;       ///< the detector noise's seed (Noisy only)
    DetectorNoiseConfig noise;
    SortConfig tracker;
    double camera_height_m = 1.65;  ///< for the false positives' ground plane (KITTI's rig)

    /// @throws InvalidArgument from the parts' validate().
    void validate() const {
        noise.validate();
        tracker.validate();
        if (!(std::isfinite(camera_height_m) && camera_height_m > 0.0))
            throw InvalidArgument("DetectorStandInConfig: camera_height_m must be > 0");
    }
};

/// Counts over a sequence, to report with a run.
struct DetectorStandInStats {
    std::size_t truth_boxes = 0;        ///< valid ground-truth boxes in
    std::size_t detections = 0;         ///< detector output (true + false)
    std::size_t missed = 0;             ///< ground-truth boxes with no detection (missed or clipped away)
    std::size_t false_positives = 0;    ///< detections from no ground-truth box
    std::size_t output_boxes = 0;       ///< tracker output
    std::size_t output_false = 0;       ///< tracker output on a false-positive detection
    std::size_t output_coasting = 0;    ///< tracker output without a detection in the frame
    std::size_t tracks = 0;             ///< track ids handed out
};

/// Per frame, the boxes and moving flags a run uses.
struct DetectedSequence {
    std::vector<std::vector<ObjectBox>> boxes;
    std::vector<std::vector<std::uint8_t>> box_is_moving;
    DetectorStandInStats stats;
};

/// Runs the stand-in over every frame's ground-truth boxes (`truth[t]`) and moving flags
/// (`truth_moving[t]`: one per box, or no frames at all). Ideal returns the input unchanged;
/// Noisy detects frame t with noise seeded by (seed, t) and tracks the frames in order, so the
/// same inputs and seed give the same boxes.
/// @note The moving flag of a tracked box is that of the ground-truth box its detection came
/// from in the frame (its last detection's while coasting), 0 for a false positive: the Oracle
/// mode then knows what the detector's boxes truly are, and nothing about what it missed.
/// @throws InvalidArgument on a bad config, or when the flags do not match the boxes.
[[nodiscard]] inline DetectedSequence detect_sequence(std::span<const std::vector<ObjectBox>> truth,
                                                      std::span<const std::vector<std::uint8_t>> truth_moving,
                                                      const DetectorGeometry& geometry,
                                                      const DetectorStandInConfig& config) {
    config.validate();
    if (!truth_moving.empty() && truth_moving.size() != truth.size())
        throw InvalidArgument("detect_sequence: moving flags for " + std::to_string(truth_moving.size()) +
                              " frames, boxes for " + std::to_string(truth.size()));
    DetectedSequence out;
    for (std::size_t t = 0; t < truth.size(); ++t)
        for (const auto& b : truth[t]) out.stats.truth_boxes += b.box.is_valid();
    if (config.kind == DetectorKind::Ideal) {
        out.boxes.assign(truth.begin(), truth.end());
        out.box_is_moving.assign(truth_moving.begin(), truth_moving.end());
        for (const auto& f : out.boxes) out.stats.detections += f.size(), out.stats.output_boxes += f.size();
        return out;
    }
    NoisyDetector detector(config.noise, geometry, config.seed);
    SortTracker tracker(config.tracker);
    out.boxes.resize(truth.size());
    out.box_is_moving.resize(truth.size());
    std::vector<unsigned char> seen;
    for (std::size_t t = 0; t < truth.size(); ++t) {
        const std::span<const std::uint8_t> moving =
            truth_moving.empty() ? std::span<const std::uint8_t>{} : std::span<const std::uint8_t>(truth_moving[t]);
        const std::span<const Detection> detections = detector.detect(t, truth[t], moving);
        seen.assign(truth[t].size(), 0);
        for (const auto& d : detections) {
            ++out.stats.detections;
            if (d.truth_index < 0) ++out.stats.false_positives;
            else seen[static_cast<std::size_t>(d.truth_index)] = 1;
        }
        for (std::size_t i = 0; i < truth[t].size(); ++i) out.stats.missed += truth[t][i].box.is_valid() && !seen[i];
        for (const auto& b : tracker.update(detections, geometry.width_px, geometry.height_px)) {
            out.boxes[t].push_back(b.object);
            out.box_is_moving[t].push_back(b.moving);
            ++out.stats.output_boxes;
            out.stats.output_coasting += b.coasting;
            out.stats.output_false += !b.coasting && b.truth_index < 0;
        }
    }
    out.stats.tracks = static_cast<std::size_t>(tracker.tracks_started());
    return out;
}

}  // namespace mlpslam
