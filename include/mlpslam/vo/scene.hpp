#pragma once
/// @file vo/scene.hpp
/// What a scene gives a tracker to work with, read from the points it matched (issue 22, item 4;
/// the reading in docs/local_map.md "What predicts the error"). Far points fix the rotation; only
/// points with a close stereo depth fix the translation, so a frame's close-point count and the
/// share of its matches that are far (or have no depth at all) say how well the street can hold
/// the track; the share of matches the ground truth puts on movers says how much there is to
/// filter. Counted per frame by run_sequence (RunFrame::scene), summarised per run
/// (SequenceRun::scene, `run --json` "scene"). Eigen only.

#include <mlpslam/statistics.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace mlpslam::vo {

/// The depth below which a point counts as close, in baselines: ORB-SLAM2's ThDepth (35 for
/// KITTI), the same rule as map::LocalMapConfig::close_depth_baselines.
inline constexpr double kSceneCloseDepthBaselines = 35.0;

/// One frame's matched points (its frame-to-frame correspondences) by stereo depth.
struct ScenePoints {
    std::size_t close = 0;  ///< with a stereo depth nearer than kSceneCloseDepthBaselines
    std::size_t far = 0;    ///< the rest: farther, or without a stereo depth
    [[nodiscard]] constexpr std::size_t matched() const noexcept { return close + far; }
};

/// Counts `points` by their previous-frame stereo depth against `close_depth_m` (> 0).
[[nodiscard]] inline ScenePoints count_scene_points(std::span<const Correspondence> points, double close_depth_m) noexcept {
    ScenePoints s;
    for (const Correspondence& c : points) {
        if (c.has_depth1() && c.depth1_m < close_depth_m)
            ++s.close;
        else
            ++s.far;
    }
    return s;
}

/// A run's scene in three numbers (NaN where there is nothing to count).
struct SceneSummary {
    std::size_t frames = 0;  ///< frames with matched points (frame 0 has none)
    double close_points_median = std::numeric_limits<double>::quiet_NaN();  ///< per frame
    std::size_t close_points_min = 0;  ///< the frame with the fewest
    /// Matched points that were far or without depth, over all of them (pooled over the run).
    double far_share = std::numeric_limits<double>::quiet_NaN();
    /// Matched points the 3-D-box rule labels dynamic (ambiguous ones left out), over all matched
    /// points of the scored frame pairs; NaN without ground-truth objects.
    double mover_share = std::numeric_limits<double>::quiet_NaN();
};

/// Summarises per-frame counts; `dynamic_points` is the run's count of matched points labelled
/// dynamic, or negative when the run was not scored.
[[nodiscard]] inline SceneSummary summarize_scene(std::span<const ScenePoints> frames, double dynamic_points) {
    SceneSummary s;
    std::vector<std::size_t> close;
    std::size_t matched = 0, far = 0;
    for (const ScenePoints& f : frames) {
        if (f.matched() == 0) continue;
        close.push_back(f.close);
        matched += f.matched();
        far += f.far;
    }
    s.frames = close.size();
    if (close.empty()) return s;
    s.close_points_min = *std::min_element(close.begin(), close.end());
    s.close_points_median = median_in_place(std::span<std::size_t>(close));
    s.far_share = static_cast<double>(far) / static_cast<double>(matched);
    if (dynamic_points >= 0) s.mover_share = dynamic_points / static_cast<double>(matched);
    return s;
}

}  // namespace mlpslam::vo
