// LocalMapVo on the first frames of the shared KITTI raw drive and on a simulated junction: it
// tracks, the filters' refused keypoints never become map points, and it is deterministic.

#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/kitti/sim_writer.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pose.hpp>
#include <mlpslam/sim/sequence.hpp>
#include <mlpslam/vo/local_map_vo.hpp>
#include <mlpslam/vo/run.hpp>
#include <mlpslam/vo/sequence.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;

namespace {

vo::StereoSequence drive_frames(std::size_t first, std::size_t count) {
    require_drive();
    vo::StereoSequence s = vo::raw_sequence(kDateDir, kDrive, true);
    s.restrict_frames(first, count);
    return s;
}

// Simulates `frames` frames of a scenario into ROOT (emptied first) and reads them back.
vo::StereoSequence simulated_sequence(const fs::path& root, sim::Scenario scenario, std::uint64_t seed, std::size_t frames) {
    fs::remove_all(root);
    sim::SimConfig config;
    config.scenario = scenario, config.seed = seed, config.frames = frames;
    sim::StereoSimulator simulator(config);
    (void)kitti::write_simulated_sequence(simulator, root, "00");
    return vo::odometry_sequence(root, "00");
}

auto make_vo(const StereoCamera& camera, FilterMode mode) {
    PipelineConfig pc;
    pc.mode = mode;
    FilterPipeline pipeline(pc, NoClassifier{}, RobustPoseSolver(RobustPoseSolverConfig{}));
    return vo::LocalMapVo(camera, vo::LocalMapVoConfig{}, std::move(pipeline));
}

/// Runs the VO over `s`, checking on every frame that no refused keypoint holds a map point and,
/// with `refused_box`, that no keypoint inside such a box of its frame does (the mode's rule).
template <class Vo, class RefusedBox>
vo::SequenceRun run_checked(const vo::StereoSequence& s, Vo& vo, RefusedBox refused_box) {
    std::size_t violations = 0, in_box_keypoints = 0;
    vo::RunOptions options;
    options.score_labels = false;
    options.on_frame = [&](std::size_t t, const opencv::StereoImages&, const FrameData&) {
        const MapFrame& f = vo.map_frame();
        for (std::size_t k = 0; k < f.keypoints.size(); ++k) {
            if (f.excluded[k] != 0 && f.map_points[k] != kNoMapId) ++violations;
            for (std::size_t b = 0; b < s.boxes[t].size(); ++b)
                if (refused_box(t, b) && s.boxes[t][b].box.contains(f.keypoints[k].u, f.keypoints[k].v)) {
                    ++in_box_keypoints;
                    if (f.map_points[k] != kNoMapId) ++violations;
                }
        }
    };
    vo::SequenceRun run = vo::run_sequence(s, vo, options);
    CHECK(violations == 0);
    // Every keyframe's map points sit on admitted keypoints.
    for (const KeyFrame& kf : vo.map().keyframes())
        for (std::size_t k = 0; k < kf.keypoints.size(); ++k)
            if (kf.excluded[k] != 0) CHECK(kf.map_points[k] == kNoMapId);
    (void)in_box_keypoints;
    return run;
}

}  // namespace

TEST_CASE("LocalMapVo tracks the first frames of the shared drive against its map", "[localmap][real]") {
    const vo::StereoSequence s = drive_frames(0, 10);
    auto vo = make_vo(s.camera, FilterMode::BoxDrop);
    const vo::SequenceRun run = run_checked(s, vo, [&](std::size_t t, std::size_t b) {
        return is_potentially_dynamic(s.boxes[t][b].object_class);
    });
    REQUIRE(run.frames.size() == 10);
    CHECK(run.local_map);
    CHECK_FALSE(run.bundle_adjustment);  // NoBundleAdjustment
    CHECK(run.failures.empty());
    CHECK(run.map_failures.empty());
    for (std::size_t t = 1; t < run.frames.size(); ++t) {
        CHECK(run.frames[t].map_tracked);
        CHECK(run.frames[t].map_inliers > 200);
    }
    CHECK(run.frames.back().keyframes >= 2);
    CHECK(run.frames.back().map_points > 1000);
    const TrajectoryEvaluation e = evaluate_trajectory(s.ground_truth, run.poses, TrajectoryEvaluationOptions{});
    // The drive's first frames are its hardest (about 5 cm a frame frame to frame, too).
    CHECK(e.ate_rmse_m < 0.08);
    CHECK(e.rpe.translation_rmse_m < 0.1);
}

TEST_CASE("LocalMapVo gives the same trajectory twice", "[localmap][real]") {
    const vo::StereoSequence s = drive_frames(20, 6);
    std::vector<std::vector<RigidMotion>> poses;
    for (int k = 0; k < 2; ++k) {
        auto vo = make_vo(s.camera, FilterMode::None);
        vo::RunOptions options;
        options.score_labels = false;
        poses.push_back(vo::run_sequence(s, vo, options).poses);
    }
    REQUIRE(poses[0].size() == poses[1].size());
    for (std::size_t t = 0; t < poses[0].size(); ++t) {
        CHECK(poses[0][t].rotation == poses[1][t].rotation);
        CHECK(poses[0][t].translation == poses[1][t].translation);
    }
}

TEST_CASE("LocalMapVo on a simulated junction: tracks, movers never become map points", "[localmap][sim]") {
    const fs::path root = fs::temp_directory_path() / "mlpslam_test_local_map_vo";
    // Seed 1, the junction the measurements use (docs/local_map.md): 3 mm over 10 frames here.
    const vo::StereoSequence s = simulated_sequence(root, sim::Scenario::Junction, 1, 10);
    REQUIRE(s.has_boxes());
    auto vo = make_vo(s.camera, FilterMode::Oracle);
    const vo::SequenceRun run =
        run_checked(s, vo, [&](std::size_t t, std::size_t b) { return s.box_is_moving[t][b] != 0; });
    CHECK(run.failures.empty());
    std::size_t map_tracked = 0;
    for (const auto& f : run.frames) map_tracked += f.map_tracked;
    CHECK(map_tracked >= run.frames.size() - 1);
    const TrajectoryEvaluation e = evaluate_trajectory(s.ground_truth, run.poses, TrajectoryEvaluationOptions{});
    CHECK(e.ate_rmse_m < 0.02);
    fs::remove_all(root);
}

TEST_CASE("StereoVo hands each correspondence its feature track: one id per point, carried from frame to frame",
          "[localmap][sim][belief]") {
    const fs::path root = fs::temp_directory_path() / "mlpslam_test_local_map_vo_tracks";
    const vo::StereoSequence s = simulated_sequence(root, sim::Scenario::Junction, 1, 6);
    auto vo = make_vo(s.camera, FilterMode::Oracle);
    vo::RunOptions options;
    options.score_labels = false;
    std::vector<std::vector<std::uint64_t>> ids(s.size());
    options.on_frame = [&](std::size_t t, const opencv::StereoImages&, const FrameData& frame) {
        CHECK(frame.point_ids.size() == frame.correspondences.size());
        ids[t].assign(frame.point_ids.begin(), frame.point_ids.end());
    };
    (void)vo::run_sequence(s, vo, options);
    for (std::size_t t = 1; t < s.size(); ++t) {
        INFO("frame " << t);
        REQUIRE(ids[t].size() > 100);
        std::vector<std::uint64_t> sorted = ids[t];
        std::sort(sorted.begin(), sorted.end());
        CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());  // one feature, one id
        CHECK(sorted.front() != kNoPointId);
        if (t >= 2) {  // frame t-1's tracked features go on into frame t (46 % of them on this street)
            std::size_t carried = 0;
            for (std::uint64_t id : ids[t - 1]) carried += std::binary_search(sorted.begin(), sorted.end(), id);
            CHECK(carried * 3 > ids[t - 1].size());
        }
    }
    fs::remove_all(root);
}

TEST_CASE("LocalMapVo: the first frame pair is matched without a motion prior, so near points fix its translation",
          "[localmap][sim]") {
    // The parked street of seed 3: at 10 m/s the near parked cars move beyond the projection
    // search window of an identity prior; matched through it, the first step came out 0.6 m short
    // (docs/local_map.md, "the first frames").
    const fs::path root = fs::temp_directory_path() / "mlpslam_test_local_map_vo_first";
    const vo::StereoSequence s = simulated_sequence(root, sim::Scenario::Parked, 3, 4);
    auto vo = make_vo(s.camera, FilterMode::None);
    vo::RunOptions options;
    options.score_labels = false;
    const vo::SequenceRun run = vo::run_sequence(s, vo, options);
    REQUIRE(run.poses.size() == 4);
    CHECK(run.frames[1].descriptor_fallback);  // the first pair: by descriptor
    for (std::size_t t = 1; t < 4; ++t) {
        const Eigen::Vector3d step = (run.poses[t - 1].inverse() * run.poses[t]).translation;
        const Eigen::Vector3d truth = (s.ground_truth[t - 1].inverse() * s.ground_truth[t]).translation;
        INFO("frame " << t << ": step " << step.transpose() << ", truth " << truth.transpose());
        CHECK((step - truth).norm() < 0.03);
    }
    fs::remove_all(root);
}

TEST_CASE("LocalMapVo: buses crossing in front of a standing car are refused as the world's motion", "[localmap][sim]") {
    // The crossing street of seed 2 (the suite's): the ego stands at the stop line from frame 55;
    // from frame 57 a truck and then a bus covering most of the view make the points' largest
    // consensus a lateral step. Without the motion-model check the track follows them sideways.
    const fs::path root = fs::temp_directory_path() / "mlpslam_test_local_map_vo_crossing";
    const vo::StereoSequence s = simulated_sequence(root, sim::Scenario::Crossing, 2, 150);
    auto run = [&](double bound_m) {
        RobustPoseSolverConfig sc;
        sc.max_motion_model_deviation_m = bound_m;
        vo::LocalMapVoConfig vc;
        vc.map.max_motion_model_deviation_m = bound_m;
        PipelineConfig pc;
        pc.mode = FilterMode::None;
        vo::LocalMapVo vo(s.camera, vc, FilterPipeline(pc, NoClassifier{}, RobustPoseSolver(sc)));
        vo::RunOptions options;
        options.score_labels = false;
        return vo::run_sequence(s, vo, options);
    };
    const double inf = std::numeric_limits<double>::infinity();
    const vo::SequenceRun unchecked = run(inf), checked = run(RobustPoseSolverConfig{}.max_motion_model_deviation_m);
    auto error = [&](const vo::SequenceRun& r, std::size_t t) {
        return (r.poses[t].translation - s.ground_truth[t].translation).norm() -
               (r.poses[60].translation - s.ground_truth[60].translation).norm();
    };
    INFO("growth of the error from frame 60 to 72: unchecked " << error(unchecked, 72) << " m, checked " << error(checked, 72) << " m");
    std::size_t first_refused = 0;
    while (first_refused < checked.frames.size() && !checked.frames[first_refused].refused_consensus) ++first_refused;
    std::string refused;
    for (std::size_t t = 0; t < checked.frames.size(); ++t)
        if (checked.frames[t].refused_consensus) refused += " " + std::to_string(t);
    INFO("refused frames" << refused);
    CHECK(unchecked.refused_consensus_frames() == 0);
    CHECK(error(unchecked, 72) > 1.0);
    CHECK(first_refused >= 55);  // while the ego stands and the vehicles cross
    CHECK(first_refused <= 70);
    CHECK(checked.refused_consensus_frames() >= 3);
    CHECK(error(checked, 72) < 0.3);
    // before the bus, and on the rest of the approach, the same frames
    for (std::size_t t = 0; t < first_refused; ++t) CHECK(checked.poses[t].translation == unchecked.poses[t].translation);
    fs::remove_all(root);
}
