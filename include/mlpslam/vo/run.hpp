#pragma once
/// @file vo/run.hpp
/// Over 300 lines: a run's per-frame record, its summaries and the one loop that fills them.
/// Runs a visual odometry (vo::StereoVo, vo::LocalMapVo, or anything with the same track()) over a
/// StereoSequence: every frame's stage timings and counts, the failed frames with their reason,
/// the trajectory, and, for a raw drive with tracklets, the live labels scored against the
/// 3-D-box rule. What `mlpslam run` prints comes from here. Part of mlpslam::opencv.

#include <mlpslam/eval/live_score.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/map/map_memory.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/vo/scene.hpp>
#include <mlpslam/vo/sequence.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace mlpslam::vo {

/// The modules whose time a run reports, in Table 3's order.
enum class RunModule : std::uint8_t {
    Extraction,
    StereoMatching,
    TemporalMatching,
    DepthFilter,
    CoarsePose,
    ErrorFeatures,
    BoxContext,
    Classifier,
    FinePose,
    TrackLocalMap,   ///< local-map VO: window, projection search, pose, keyframe insertion, culling
    /// local-map VO: local bundle adjustment on the tracking thread (inline: the whole BA, on
    /// keyframes; with a background BA: filling, handing over, writing back, waiting)
    LocalBa,
    FilterOverhead,  ///< depth filter + error features + box context + classifier + fine pose
    Tracking,        ///< everything but local BA: the tracking step
    Total,           ///< tracking + local_ba: everything the frame cost the tracking thread
    /// The VO's track() by the wall clock: images in, pose out (image decoding excluded). With a
    /// parallel extraction or a background BA it is less than `total`'s sum of stages.
    Latency,
};
inline constexpr std::size_t kRunModuleCount = 15;
inline constexpr std::array<std::string_view, kRunModuleCount> kRunModuleNames{
    "extraction",  "stereo_matching", "temporal_matching", "depth_filter",    "coarse_pose",
    "error_features", "box_context", "classifier",      "fine_pose",         "track_local_map",
    "local_ba",    "filter_overhead", "tracking",        "total",             "latency"};

/// One frame of a run.
struct RunFrame {
    std::size_t index = 0;
    bool tracked = false;
    bool descriptor_fallback = false;
    std::size_t matches = 0;
    std::size_t coarse_inliers = 0;
    std::size_t fine_inliers = 0;
    std::size_t candidates = 0;
    std::size_t dynamic = 0;
    std::size_t belief_overruled = 0;  ///< candidates whose label evidence over time changed (FrameReport::belief_overruled)
    bool map_tracked = false;      ///< local-map VO: the pose came from the map
    bool keyframe = false;         ///< local-map VO: the frame became a keyframe
    std::size_t map_inliers = 0;   ///< local-map VO: map points the pose kept
    std::size_t keyframes = 0;     ///< local-map VO: keyframes after the frame
    std::size_t map_points = 0;    ///< local-map VO: good map points after the frame
    /// How well the frame's points constrained its translation (PoseEstimate::translation_sigma_m)
    /// of the pose the frame kept: the map's when map_tracked, else the pipeline's fine pose; NaN
    /// when neither solved.
    double translation_sigma_m = std::numeric_limits<double>::quiet_NaN();
    /// The pipeline's pose failed because the points did not constrain the translation
    /// (PoseFailure::TranslationUnobservable): the frame went on from the motion model.
    bool translation_unobservable = false;
    /// The pipeline refused a consensus of the points that contradicted the measured motion model
    /// (PoseEstimate::refused_contradicting_consensus, coarse or fine pose): a mover taken for
    /// the world, kept out. The frame failed only if nothing else tracked it (the map did, or the
    /// pose came from the model: RunFailure "contradicts the motion model").
    bool refused_consensus = false;
    /// local-map VO: a local BA was written back in this frame (MapTrackReport::ba_finished),
    /// its solve time wherever it ran, and whether a new keyframe cut it short
    bool ba_finished = false;
    double ba_solve_ms = 0;
    bool ba_interrupted = false;
    /// local-map VO: the far-disparity check on that BA's window (MapTrackReport::far_check): far
    /// points measured (0: not measured) and their median disparity bias, pixels
    std::size_t far_check_points = 0;
    double far_bias_px = std::numeric_limits<double>::quiet_NaN();
    double far_relative_depth_error = std::numeric_limits<double>::quiet_NaN();  ///< its FarStereoMeasurement::relative_depth_error
    double far_evidence_px = std::numeric_limits<double>::quiet_NaN();  ///< FarStereoMeasurement::evidence_px
    /// local-map VO: far keypoints were stereo observations after the frame (the check trusted them)
    bool far_stereo = false;
    /// The frame's matched points by stereo depth (vo/scene.hpp): what the street gave the tracker.
    ScenePoints scene;
    std::array<double, kRunModuleCount> ms{};  ///< by RunModule
};

/// A frame whose pose failed (the run went on from the motion model).
struct RunFailure {
    std::size_t frame = 0;
    std::string reason;
};

/// Median and 90th percentile of one module's time per frame, milliseconds.
struct ModuleTime {
    double median_ms = 0;
    double p90_ms = 0;
};

/// Median, 90th percentile and largest value of a per-frame quantity over the frames that have it.
struct FrameSpread {
    std::size_t frames = 0;  ///< frames with a value
    double median = std::numeric_limits<double>::quiet_NaN();
    double p90 = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
};

/// The peak resident memory of this process so far, megabytes (Linux: VmHWM of
/// /proc/self/status); 0 where it cannot be read.
[[nodiscard]] inline double peak_resident_memory_mb() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) {
            std::istringstream in(line.substr(6));
            double kb = 0;
            if (in >> kb) return kb / 1024.0;
        }
    return 0.0;
}

/// The result of run_sequence.
struct SequenceRun {
    std::vector<RigidMotion> poses;  ///< T_{world<-camera} per frame, first identity
    std::vector<RunFrame> frames;    ///< every frame (frame 0 included: extraction only)
    std::vector<RunFailure> failures;
    std::optional<eval::LiveScore> score;  ///< raw drives with tracklets only
    bool local_map = false;          ///< the VO tracked a local map (LocalMapVo)
    bool bundle_adjustment = false;  ///< ... and ran local BA
    /// Frames whose local-map tracking failed (the pose came from the pipeline or the motion
    /// model), with the reason.
    std::vector<RunFailure> map_failures;
    /// The process's peak resident memory at the end of the run, MB (peak_resident_memory_mb; 0
    /// where unknown): what the map and the buffers cost, with everything else the process holds.
    double peak_rss_mb = 0.0;
    /// Local-map VO: what the map held at the end of the run (map_memory).
    std::optional<MapMemory> map_memory;

    /// The run by the wall clock, image decoding included, seconds.
    double wall_s = 0.0;

    /// Median and 90th percentile of the local BAs' solve times (RunFrame::ba_solve_ms, inline or
    /// in the background), over the BAs written back.
    [[nodiscard]] ModuleTime local_ba_per_keyframe() const {
        std::vector<double> v;
        for (const RunFrame& f : frames)
            if (f.ba_finished) v.push_back(f.ba_solve_ms);
        if (v.empty()) return {};
        return {median_in_place(std::span<double>(v)), quantile_in_place(std::span<double>(v), 0.9)};
    }

    /// Candidates whose label evidence over time changed, over the run (RunFrame::belief_overruled).
    [[nodiscard]] std::size_t belief_overruled() const noexcept {
        std::size_t n = 0;
        for (const RunFrame& f : frames) n += f.belief_overruled;
        return n;
    }

    /// Local BAs written back, and of them those a new keyframe cut short.
    [[nodiscard]] std::size_t local_ba_count() const noexcept {
        return static_cast<std::size_t>(std::count_if(frames.begin(), frames.end(), [](const RunFrame& f) { return f.ba_finished; }));
    }
    [[nodiscard]] std::size_t local_ba_interrupted() const noexcept {
        return static_cast<std::size_t>(
            std::count_if(frames.begin(), frames.end(), [](const RunFrame& f) { return f.ba_interrupted; }));
    }

    /// The far-disparity check over the run (local-map VO): how often it measured, the median of
    /// its measured biases, and when far keypoints were stereo observations.
    struct FarStereoSummary {
        std::size_t measurements = 0;     ///< BAs whose window had far points to measure
        double median_bias_px = std::numeric_limits<double>::quiet_NaN();  ///< over those
        double median_relative_depth_error = std::numeric_limits<double>::quiet_NaN();  ///< over those
        std::size_t frames_trusted = 0;   ///< frames after which far keypoints were stereo
        /// The first such frame; frames.size() when never.
        std::size_t first_trusted_frame = 0;
    };
    [[nodiscard]] FarStereoSummary far_stereo() const {
        FarStereoSummary s;
        s.first_trusted_frame = frames.size();
        std::vector<double> bias, relative;
        for (const RunFrame& f : frames) {
            if (f.far_check_points > 0) bias.push_back(f.far_bias_px), relative.push_back(f.far_relative_depth_error);
            if (!f.far_stereo) continue;
            if (s.frames_trusted++ == 0) s.first_trusted_frame = f.index;
        }
        s.measurements = bias.size();
        if (!bias.empty()) {
            s.median_bias_px = upper_median_in_place(std::span<double>(bias));
            s.median_relative_depth_error = upper_median_in_place(std::span<double>(relative));
        }
        return s;
    }

    /// RunFrame::translation_sigma_m over the frames after the first that solved a pose: how well
    /// the scene constrained the translation (a tracker that cannot see it shows large values).
    [[nodiscard]] FrameSpread translation_sigma() const {
        std::vector<double> v;
        for (std::size_t f = 1; f < frames.size(); ++f)
            if (std::isfinite(frames[f].translation_sigma_m)) v.push_back(frames[f].translation_sigma_m);
        FrameSpread s;
        s.frames = v.size();
        if (v.empty()) return s;
        s.max = *std::max_element(v.begin(), v.end());
        s.median = median_in_place(std::span<double>(v));
        s.p90 = quantile_in_place(std::span<double>(v), 0.9);
        return s;
    }

    /// The run's scene (vo/scene.hpp): close points per frame, the far share of the matches and,
    /// when the run was scored, the share of matches on movers.
    [[nodiscard]] SceneSummary scene() const {
        std::vector<ScenePoints> points;
        points.reserve(frames.size());
        for (const RunFrame& f : frames) points.push_back(f.scene);
        const double dynamic = score ? static_cast<double>(score->in_box.true_positive + score->in_box.false_negative) : -1.0;
        return summarize_scene(points, dynamic);
    }

    /// Frames whose translation the scene could not constrain (RunFrame::translation_unobservable).
    [[nodiscard]] std::size_t translation_unobservable_frames() const noexcept {
        std::size_t n = 0;
        for (const RunFrame& f : frames) n += f.translation_unobservable;
        return n;
    }

    /// Frames whose points' consensus contradicted the motion model and was refused
    /// (RunFrame::refused_consensus).
    [[nodiscard]] std::size_t refused_consensus_frames() const noexcept {
        std::size_t n = 0;
        for (const RunFrame& f : frames) n += f.refused_consensus;
        return n;
    }

    /// Median and 90th percentile of each module over the frames after the first (frame 0 only
    /// extracts features).
    [[nodiscard]] std::array<ModuleTime, kRunModuleCount> module_times() const {
        std::array<ModuleTime, kRunModuleCount> out{};
        std::vector<double> v;
        for (std::size_t m = 0; m < kRunModuleCount; ++m) {
            v.clear();
            for (std::size_t f = 1; f < frames.size(); ++f) v.push_back(frames[f].ms[m]);
            if (v.empty()) continue;
            out[m].median_ms = median_in_place(std::span<double>(v));
            out[m].p90_ms = quantile_in_place(std::span<double>(v), 0.9);
        }
        return out;
    }
};

/// Settings of run_sequence.
struct RunOptions {
    bool score_labels = true;  ///< score live labels when the sequence has 3-D objects
    /// Frames per second at which frames are handed to the VO, as a camera would (frame t not
    /// before t / rate_hz after the first; its images are read before that); 0: as fast as it
    /// goes. At the camera's rate, `latency` is what a live system sees: a background thread then
    /// works while the tracker waits for the next image, not against it.
    double rate_hz = 0.0;
    /// Called after each frame with (frames done, frames in all).
    std::function<void(std::size_t, std::size_t)> progress;
    /// Called after each frame with its index, its images and the frame the pipeline labelled
    /// (for figures; the frame's spans are valid during the call only).
    std::function<void(std::size_t, const opencv::StereoImages&, const FrameData&)> on_frame;
};

/// Tracks every frame of `sequence` with `vo` (a fresh vo::StereoVo or vo::LocalMapVo).
/// @throws DataError from the image readers; InvalidArgument from the VO.
template <class Vo>
[[nodiscard]] SequenceRun run_sequence(const StereoSequence& sequence, Vo& vo, const RunOptions& options = {}) {
    using Clock = std::chrono::steady_clock;
    const auto run_start = Clock::now();
    SequenceRun run;
    if (options.score_labels && sequence.objects && sequence.has_ground_truth()) run.score.emplace();
    static const std::vector<ObjectBox> no_boxes;
    static const std::vector<std::uint8_t> no_flags;
    for (std::size_t t = 0; t < sequence.size(); ++t) {
        const opencv::StereoImages images = sequence.load_images(t);
        if (options.rate_hz > 0)
            std::this_thread::sleep_until(run_start + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(static_cast<double>(t) / options.rate_hz)));
        const auto& boxes = sequence.has_boxes() ? sequence.boxes[t] : no_boxes;
        const auto& moving = sequence.has_boxes() ? sequence.box_is_moving[t] : no_flags;
        const auto track_start = Clock::now();
        const auto& r = vo.track(images.left, images.right, boxes, moving);
        const double latency_ms = std::chrono::duration<double, std::milli>(Clock::now() - track_start).count();
        RunFrame f;
        f.index = t;
        f.tracked = r.tracked;
        f.descriptor_fallback = r.descriptor_fallback;
        f.matches = r.matches;
        f.coarse_inliers = r.report.coarse.inliers;
        f.fine_inliers = r.report.fine.inliers;
        f.candidates = r.report.candidates;
        f.dynamic = r.report.dynamic;
        f.belief_overruled = r.report.belief_overruled;
        if (r.report.fine.ok) f.translation_sigma_m = r.report.fine.translation_sigma_m;
        f.refused_consensus = r.report.fine.refused_contradicting_consensus || r.report.coarse.refused_contradicting_consensus;
        f.scene = count_scene_points(vo.correspondences(), kSceneCloseDepthBaselines * sequence.camera.baseline_m);
        const auto& s = r.report.timings;
        auto set = [&](RunModule m, double v) { f.ms[static_cast<std::size_t>(m)] = v; };
        set(RunModule::Extraction, r.frontend.extraction_ms);
        set(RunModule::StereoMatching, r.frontend.stereo_ms);
        set(RunModule::TemporalMatching, r.frontend.temporal_ms);
        set(RunModule::DepthFilter, s.depth_filter_ms);
        set(RunModule::CoarsePose, s.coarse_pose_ms);
        set(RunModule::ErrorFeatures, s.error_features_ms);
        set(RunModule::BoxContext, s.box_context_ms);
        set(RunModule::Classifier, s.classifier_ms);
        set(RunModule::FinePose, s.fine_pose_ms);
        set(RunModule::FilterOverhead, s.filter_overhead_ms());
        double map_ms = 0, ba_ms = 0;
        if constexpr (requires { r.map.track_ms; }) {
            run.local_map = true;
            run.bundle_adjustment = r.bundle_adjustment;
            map_ms = r.map.track_ms + r.map.mapping_ms;
            ba_ms = r.map.ba_ms;
            f.map_tracked = r.map_tracked;
            f.keyframe = r.keyframe;
            f.map_inliers = r.map_inliers;
            f.keyframes = r.keyframes;
            f.map_points = r.map_points;
            f.ba_finished = r.map.ba_finished;
            f.ba_solve_ms = r.map.ba_solve_ms;
            f.ba_interrupted = r.map.ba_interrupted;
            f.far_check_points = r.map.far_check.points;
            f.far_bias_px = r.map.far_check.bias_px;
            f.far_relative_depth_error = r.map.far_check.relative_depth_error;
            f.far_evidence_px = r.map.far_check.evidence_px;
            f.far_stereo = r.map.far_stereo;
            f.refused_consensus = f.refused_consensus || r.map.refused_consensus;
            if (r.map_tracked) f.translation_sigma_m = r.map.translation_sigma_m;
            if (t > 0 && !r.map_tracked) run.map_failures.push_back({t, std::string(r.map_failure)});
        }
        set(RunModule::TrackLocalMap, map_ms);
        set(RunModule::LocalBa, ba_ms);
        const double tracking = r.frontend.extraction_ms + r.frontend.stereo_ms + r.frontend.temporal_ms + s.total_ms + map_ms;
        set(RunModule::Tracking, tracking);
        set(RunModule::Total, tracking + ba_ms);
        set(RunModule::Latency, latency_ms);
        if (!r.tracked) {
            std::string reason(r.failure);
            if (r.report.fine.failure == PoseFailure::TranslationUnobservable) {
                f.translation_unobservable = true;
                char sigma[64];
                std::snprintf(sigma, sizeof sigma, " (weakest direction %.3f m at 1 px)", r.report.fine.translation_sigma_m);
                reason += sigma;
            }
            run.failures.push_back({t, std::move(reason)});
        }
        run.frames.push_back(f);
        if (run.score && t > 0) {
            const RigidMotion motion = sequence.ground_truth[t].inverse() * sequence.ground_truth[t - 1];
            run.score->add(sequence.camera, motion, sequence.objects->by_frame[t - 1], sequence.objects->by_frame[t],
                           vo.correspondences(), vo.frame().labels);
        }
        if (options.on_frame) options.on_frame(t, images, vo.frame());
        if (options.progress) options.progress(t + 1, sequence.size());
    }
    run.poses = vo.poses();
    run.peak_rss_mb = peak_resident_memory_mb();
    if constexpr (requires { map_memory(vo.map()); }) run.map_memory = map_memory(vo.map());
    run.wall_s = std::chrono::duration<double>(Clock::now() - run_start).count();
    return run;
}

}  // namespace mlpslam::vo
