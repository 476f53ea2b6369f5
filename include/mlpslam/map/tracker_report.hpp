#pragma once
/// @file map/tracker_report.hpp
/// LocalMapTracker's settings (LocalMapTrackerConfig) and what it reports per frame
/// (MapTrackReport). Eigen only.
/// @note docs/local_map.md.

#include <mlpslam/map/bundle_window.hpp>
#include <mlpslam/map/far_stereo_check.hpp>
#include <mlpslam/map/keyframe_culling.hpp>
#include <mlpslam/map/keyframe_policy.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/local_window.hpp>
#include <mlpslam/map/point_fusion.hpp>
#include <mlpslam/map/projection_search.hpp>
#include <mlpslam/pose/solver.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace mlpslam {

/// Settings of LocalMapTracker.
struct LocalMapTrackerConfig {
    LocalMapConfig map;
    LocalWindowConfig window;
    ProjectionSearchConfig search;
    KeyFramePolicy keyframes;
    BundleWindowConfig bundle;
    /// A new keyframe's points fused with its neighbours' (off by default): what lets culling find
    /// redundant keyframes.
    PointFusionConfig fusion;
    KeyFrameCullingConfig culling;  ///< redundant keyframes culled after each new one (off by default)
    /// The per-run check of the far disparities after each local BA (on by default; it only acts
    /// while map.far_observations_mono is on).
    FarStereoCheckConfig far_check;
    /// With a background BA (BundleThread): a new keyframe interrupts a BA still running (true,
    /// ORB-SLAM2's behaviour: a live feed cannot wait) or waits for it to finish (false: the map of
    /// inline BA, reached sooner; what an offline run wants).
    bool interrupt_background_ba = true;
    PoseOptimizerConfig pose;
    /// Fewer pose inliers than this and tracking the map failed (ORB-SLAM2: 30).
    std::size_t min_inliers = 30;
    /// A point is retired once it has this many dynamic votes (its match landed on a keypoint
    /// the filters refused) and the votes reach dynamic_vote_ratio of the frames it was found in.
    std::uint32_t dynamic_votes_to_retire = 3;
    double dynamic_vote_ratio = 0.5;
    /// A point that is a pose outlier in this many consecutive frames it was matched in is
    /// retired (its reprojection error against the tracked poses keeps growing).
    std::uint32_t outlier_streak_to_retire = 3;
    /// With a motion model (track()'s `motion_model`), a map pose whose camera centre lies
    /// further than this from the model's, metres, contradicts it (kMaxMotionModelDeviationM:
    /// 1.5 g at 10 Hz). The matched map points the model explains are then solved alone, from
    /// the model (PoseOptimizer::solve_explained_by); with min_inliers inliers and
    /// no contradiction it is the pose, else tracking the map fails ("contradicts the motion
    /// model") and the frame takes the model's pose. Infinity: nothing contradicts.
    double max_motion_model_deviation_m = kMaxMotionModelDeviationM;
};

/// What LocalMapTracker::track did with one frame.
struct MapTrackReport {
    bool ok = false;                ///< the pose came from the map (else it is the prediction)
    std::string_view failure;       ///< why not, when !ok
    std::size_t carried = 0;        ///< matches carried over from the previous frame
    std::size_t searched = 0;       ///< matches of the projection search
    std::size_t in_frustum = 0;
    std::size_t local_keyframes = 0;
    std::size_t local_points = 0;
    std::size_t inliers = 0;        ///< map points the pose kept
    /// PoseEstimate::translation_sigma_m of the map pose (NaN when it failed)
    double translation_sigma_m = std::numeric_limits<double>::quiet_NaN();
    /// The map's consensus contradicted the motion model and was refused (the pose, if ok, is
    /// the solve from the model's own inliers)
    bool refused_consensus = false;
    std::size_t dynamic_votes = 0;  ///< votes cast this frame
    std::size_t retired_dynamic = 0;   ///< points retired by their votes
    std::size_t retired_outliers = 0;  ///< points retired as repeated pose outliers
    bool keyframe = false;          ///< the frame became a keyframe
    std::size_t new_points = 0;     ///< points it created
    std::size_t culled = 0;         ///< recent points culled after it
    FusionStats fusion;             ///< what fusing its points with its neighbours' did (PointFuser)
    std::size_t culled_keyframes = 0;  ///< redundant keyframes culled after it (KeyFrameCuller)
    /// A local BA's result was written back in this frame: inline, the keyframe's own; in the
    /// background, the one that finished since the last frame (or that a new keyframe collected).
    bool ba_finished = false;
    bool bundle_adjusted = false;   ///< ... and it succeeded
    bool ba_interrupted = false;    ///< ... and a new keyframe cut it short (BundleResult::interrupted)
    std::size_t ba_outliers = 0;    ///< observations it dropped
    std::string ba_failure;         ///< the adjuster's reason when it failed
    double ba_solve_ms = 0;         ///< its solve time (BundleResult::solve_ms), wherever it ran
    /// ... and what the far-disparity check measured on its window (points = 0: not measured)
    FarStereoMeasurement far_check;
    /// Far keypoints are stereo observations after this frame (LocalMap::far_stereo_trusted).
    bool far_stereo = false;
    double track_ms = 0;            ///< carrying, window, search, pose, retirement, decision
    double mapping_ms = 0;          ///< keyframe insertion and culling
    /// Local BA's time on the tracking thread in this frame: inline, filling, solving and writing
    /// back; in the background, filling, handing over, writing back and any wait for the worker.
    double ba_ms = 0;
    double ba_wait_ms = 0;          ///< background: of ba_ms, the time spent waiting for the worker
};

}  // namespace mlpslam
