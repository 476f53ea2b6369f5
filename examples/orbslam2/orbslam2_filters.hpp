#pragma once
/// @file examples/orbslam2/orbslam2_filters.hpp
/// mlpslam's filters inside ORB-SLAM2: `Filters` judges each tracked frame with a FilterPipeline
/// and answers the hooks ORB-SLAM2's code calls (mlpslam_orbslam2_hooks.h) from it. The program
/// that drives ORB-SLAM2 (run_orbslam2.cpp) makes one, installs it, and hands it each frame's
/// boxes and images before System::TrackStereo. Implemented in orbslam2_hooks.cpp, which is built
/// into libORB_SLAM2 (scripts/orbslam2_host.sh).

#include <mlpslam/image.hpp>
#include <mlpslam/pipeline/modes.hpp>
#include <mlpslam/stages/dynamic_belief.hpp>
#include <mlpslam/types.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace ORB_SLAM2 {
class Frame;
class KeyFrame;
}  // namespace ORB_SLAM2

namespace mlpslam::orbslam2 {

/// Which filters run inside ORB-SLAM2 (as `mlpslam run`'s --mode, --model, --fit-on).
struct FilterSettings {
    FilterMode mode = FilterMode::Full;
    std::filesystem::path model;   ///< MLP weights for mlp and full
    std::filesystem::path fit_on;  ///< labelled CSV a rule mode fits its rule on
    std::uint64_t seed = 0;        ///< seed of the coarse pose's RANSAC
    /// In the classifier modes with boxes, an unjudged in-box keypoint goes on probation: it may
    /// become a map point (which the next frame pairs and judges), and a map point ORB-SLAM2
    /// matched to it stays unless the filters refused that map point in the last 30 frames.
    /// Off, it is refused from the pose and the map, as in the modes that drop boxes
    /// (docs/frontend_adapter.md).
    bool probation = true;
    /// Evidence over time (stages/dynamic_belief.hpp), per ORB-SLAM2 map point (MapPoint::mnId + 1)
    /// and per object track; unset, on in full only (FilterModeInfo::evidence_by_default); true
    /// needs a mode with a classifier.
    DynamicBeliefConfig belief;
};

/// What the driver knows of the frame it is about to hand to System::TrackStereo.
struct FrameInput {
    std::size_t index = 0;               ///< frame of the sequence
    std::vector<ObjectBox> boxes;        ///< the left image's boxes
    std::vector<std::uint8_t> moving;    ///< per box: 1 when it truly moves (ground truth; oracle only)
    GrayImageView left;                  ///< this frame's left image (e_I); must outlive the TrackStereo call
    GrayImageView previous_left;         ///< the previous frame's left image; may be empty
};

/// What the filters did on one frame they judged.
struct FrameRecord {
    std::size_t frame = 0;           ///< FrameInput::index
    double ms = 0.0;                 ///< the hook's whole time: pairing, the pipeline, the marking
    double pipeline_ms = 0.0;        ///< FilterPipeline::process alone
    std::size_t correspondences = 0; ///< pairs judged (shared map points + box matches)
    std::size_t box_matches = 0;     ///< of them, in-box keypoints matched by projection
    std::size_t candidates = 0;      ///< points the classifier judged
    std::size_t refused_matched = 0; ///< map points ORB-SLAM2 had matched that the filters took away (refused or on probation)
    std::size_t refused = 0;         ///< keypoints refused from the pose and the map (matched or not)
    std::size_t probation = 0;       ///< unjudged in-box keypoints out of the pose but free to become map points
    std::size_t in_boxes = 0;        ///< keypoints in a box of a potentially dynamic class
    std::size_t unjudged_in_boxes = 0;  ///< of them, keypoints no correspondence judged
    std::size_t unjudged_with_depth = 0;  ///< of those, with a stereo depth (could become map points)
    std::size_t local_map_refused = 0;  ///< local-map matches taken away after SearchLocalPoints
    /// local-map matches of keypoints on probation kept (their map point has no recent refusal)
    std::size_t local_map_probation_kept = 0;
    bool coarse_ok = false;          ///< the coarse pose solved (classifier modes)
};

/// The filters of one ORB-SLAM2 system. The tracking hooks run on ORB-SLAM2's tracking thread
/// (the caller's); keyframe_refuses also on the local mapping thread (it locks).
class Filters {
public:
    /// Builds the mode's classifier (vo::with_mode_classifier) and pipeline; the final pose is
    /// ORB-SLAM2's own Optimizer::PoseOptimization (PipelineConfig::final_pose = Host).
    /// @throws InvalidArgument / DataError as vo::with_mode_classifier.
    explicit Filters(const FilterSettings& settings);
    ~Filters();
    Filters(const Filters&) = delete;
    Filters& operator=(const Filters&) = delete;

    /// The frame about to be tracked.
    void begin_frame(FrameInput input);

    // The hooks (mlpslam_orbslam2_hooks.h forwards to the installed instance).
    void filter_tracked_frame(const ORB_SLAM2::Frame& last, ORB_SLAM2::Frame& current);
    void refuse_local_map_matches(ORB_SLAM2::Frame& current);
    [[nodiscard]] bool refuses_keypoint(const ORB_SLAM2::Frame& frame, int index);
    void remember_keyframe(const ORB_SLAM2::Frame& frame, const ORB_SLAM2::KeyFrame* keyframe);
    [[nodiscard]] bool keyframe_refuses(const ORB_SLAM2::KeyFrame* keyframe, int index) const;

    /// One record per frame the filters judged, in order.
    [[nodiscard]] const std::vector<FrameRecord>& records() const noexcept;
    /// A rule mode's accuracy on the test split of its CSV.
    [[nodiscard]] std::optional<double> rule_test_accuracy() const noexcept;
    [[nodiscard]] FilterMode mode() const noexcept;
    /// Keyframes ORB-SLAM2 made while the filters were installed (remember_keyframe calls).
    [[nodiscard]] std::size_t keyframes() const noexcept;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Makes `filters` the instance the hooks call (nullptr: the hooks do nothing again). The
/// caller keeps it alive until ORB-SLAM2 has shut down.
void install_filters(Filters* filters) noexcept;

}  // namespace mlpslam::orbslam2
