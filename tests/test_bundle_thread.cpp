// Local BA on a thread of its own (map/bundle_thread.hpp): BundleThread hands a problem over and
// back without copying it, gives what the adjuster gives inline, rethrows its errors, interrupts an
// InterruptibleBundleAdjuster (Ceres included) and stops cleanly with a job in flight; LocalMapVo
// with background_bundle_adjustment tracks a simulated street as well as inline BA does.
#include "bundle_scene.hpp"
#include "map_world.hpp"

// Ceres' headers bring glog, whose CHECK macro would replace Catch's: include them first and
// let Catch define CHECK (docs/local_ba.md).
#include <mlpslam/ceres/local_ba.hpp>
#undef CHECK

#include <catch2/catch.hpp>

#include <mlpslam/error.hpp>
#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/kitti/sim_writer.hpp>
#include <mlpslam/map/bundle_thread.hpp>
#include <mlpslam/map/tracker.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pose.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/sim/sequence.hpp>
#include <mlpslam/vo/local_map_vo.hpp>
#include <mlpslam/vo/run.hpp>
#include <mlpslam/vo/sequence.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <sstream>
#include <stop_token>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;

namespace {

// Moves every point by +1 m in x and records on which thread it ran.
struct ShiftingAdjuster {
    std::thread::id ran_on;
    BundleResult adjust(BundleProblem& p) {
        ran_on = std::this_thread::get_id();
        for (auto& x : p.points_world) x.x() += 1.0;
        BundleResult r;
        r.ok = true;
        r.observation_inlier.assign(p.observations.size(), 1);
        r.solve_ms = 1.0;
        return r;
    }
};

struct ThrowingAdjuster {
    BundleResult adjust(BundleProblem&) { throw InvalidArgument("bundle problem: observation 3 names keyframe 9"); }
};

// Runs until asked to stop (never on its own): only an interruption ends it.
struct UntilStoppedAdjuster {
    std::atomic<bool> started{false};
    BundleResult adjust(BundleProblem& p) { return adjust(p, std::stop_token{}); }
    BundleResult adjust(BundleProblem&, std::stop_token stop) {
        started = true;
        while (!stop.stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        BundleResult r;
        r.ok = true;
        r.interrupted = true;
        return r;
    }
};
static_assert(InterruptibleBundleAdjuster<UntilStoppedAdjuster>);
static_assert(!InterruptibleBundleAdjuster<ShiftingAdjuster>);
static_assert(BackgroundBundleAdjuster<BundleThread<ShiftingAdjuster>>);
static_assert(!BackgroundBundleAdjuster<CeresLocalBundleAdjuster>);

BundleProblem two_point_problem() {
    BundleProblem p;
    p.keyframe_poses = {RigidMotion::identity(), RigidMotion::identity()};
    p.keyframe_fixed = {1, 0};
    p.points_world = {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 6)};
    p.observations.resize(4);
    return p;
}

}  // namespace

TEST_CASE("BundleThread runs the adjuster on its worker and hands the problem back", "[map][bundle_thread]") {
    ShiftingAdjuster adjuster;
    BundleThread thread(adjuster);
    CHECK_FALSE(thread.busy());
    BundleProblem p = two_point_problem();
    thread.start(p);
    CHECK(thread.busy());
    CHECK(p.points_world.empty());  // swapped over, not copied
    double waited = -1;
    const BundleResult r = thread.collect(p, false, &waited);
    CHECK_FALSE(thread.busy());
    CHECK(waited >= 0);
    REQUIRE(r.ok);
    CHECK(r.observation_inlier.size() == 4);
    REQUIRE(p.points_world.size() == 2);
    CHECK(p.points_world[0].x() == 1.0);
    CHECK(p.points_world[1].x() == 2.0);
    CHECK(adjuster.ran_on != std::this_thread::get_id());
    // As a LocalBundleAdjuster: start and collect in one call, again and again.
    for (int k = 0; k < 3; ++k) CHECK(thread.adjust(p).ok);
    CHECK(p.points_world[0].x() == 4.0);
}

TEST_CASE("BundleThread rethrows the adjuster's error on the caller's thread", "[map][bundle_thread]") {
    ThrowingAdjuster adjuster;
    BundleThread thread(adjuster);
    BundleProblem p = two_point_problem();
    thread.start(p);
    CHECK_THROWS_WITH(thread.collect(p, false), Catch::Contains("observation 3 names keyframe 9"));
    CHECK_FALSE(thread.busy());
    CHECK(p.points_world.size() == 2);  // the problem came back
    // The worker goes on after an error.
    CHECK_THROWS_AS(thread.adjust(p), InvalidArgument);
}

TEST_CASE("BundleThread interrupts an interruptible adjuster and stops with a job in flight", "[map][bundle_thread]") {
    UntilStoppedAdjuster adjuster;
    {
        BundleThread thread(adjuster);
        BundleProblem p = two_point_problem();
        thread.start(p);
        while (!adjuster.started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        CHECK_FALSE(thread.finished());
        const BundleResult r = thread.collect(p, true);
        CHECK(r.interrupted);
        CHECK(r.ok);
    }
    adjuster.started = false;
    {
        BundleThread thread(adjuster);
        BundleProblem p = two_point_problem();
        thread.start(p);
        while (!adjuster.started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }  // the destructor interrupts the job and joins: reaching here is the check
    SUCCEED("destroyed with a job in flight");
}

TEST_CASE("CeresLocalBundleAdjuster asked to stop ends early with a usable estimate", "[local_ba][bundle_thread]") {
    Rng rng(2026);
    BundleSceneOptions options;
    options.point_perturbation_m = 0.3;
    BundleScene scene = make_bundle_scene(rng, options);
    BundleProblem full_problem = scene.problem;
    CeresLocalBundleAdjuster adjuster;
    const BundleResult full = adjuster.adjust(full_problem);
    REQUIRE(full.ok);
    CHECK_FALSE(full.interrupted);

    std::stop_source stop;
    stop.request_stop();  // asked before it starts: one iteration of the first pass, no second pass
    const BundleResult cut = adjuster.adjust(scene.problem, stop.get_token());
    REQUIRE(cut.ok);
    CHECK(cut.interrupted);
    CHECK(cut.iterations < full.iterations);
    CHECK_FALSE(adjuster.last_report().passes[1].ran);
    CHECK(cut.observation_inlier.size() == scene.problem.observations.size());
    CHECK(cut.final_cost <= cut.initial_cost);
}

TEST_CASE("LocalMapTracker with a background BA: no frame waits for it, and it still adjusts the map",
          "[map][bundle_thread]") {
    // map_world.hpp's synthetic street, keyframes every few frames, as test_local_map_ba.cpp drives it.
    const SyntheticWorld world(1500, 11);
    LocalMapTrackerConfig config;
    config.keyframes.reference_ratio_first = config.keyframes.reference_ratio = 0.9;
    LocalMapTracker tracker(kCamera, config);
    CeresLocalBundleAdjuster ba;
    BundleThread background(ba);
    std::vector<std::size_t> previous, current;
    MapFrame f;
    std::size_t keyframes = 0, finished = 0, adjusted = 0;
    std::ostringstream log;
    constexpr std::size_t kFrames = 30;
    for (std::size_t t = 0; t < kFrames; ++t) {
        f = world.frame(t, SyntheticWorld::pose(t), current);
        RigidMotion predicted = SyntheticWorld::pose(t);
        if (t > 0) predicted.translation += Eigen::Vector3d(0.02, -0.01, 0.05);
        const MapTrackReport& r = tracker.track(f, pairs_of(previous, current), predicted, background);
        CHECK(r.ok);
        keyframes += r.keyframe;
        finished += r.ba_finished;
        adjusted += r.bundle_adjusted;
        if (r.ba_finished)
            log << "frame " << t << ": BA " << (r.bundle_adjusted ? "ok" : r.ba_failure)
                << (r.ba_interrupted ? " (interrupted)" : "") << "; ";
        CHECK(r.ba_wait_ms <= r.ba_ms);
        previous = current;
    }
    if (tracker.finish_mapping(background)) {
        ++finished;
        adjusted += tracker.last_report().bundle_adjusted;
    }
    CHECK_FALSE(background.busy());
    CHECK_FALSE(tracker.finish_mapping(background));
    INFO(log.str());
    INFO(keyframes << " keyframes, " << finished << " BAs written back, " << adjusted << " succeeded");
    CHECK(keyframes >= 3);
    CHECK(finished == keyframes);  // every keyframe's BA came back, in the frames after or at the end
    CHECK(adjusted == keyframes - 1);  // the first keyframe alone has no free keyframe to move
    const Eigen::Vector3d estimated = f.camera_from_world.inverse().translation;
    const Eigen::Vector3d truth = SyntheticWorld::pose(kFrames - 1).inverse().translation;
    CHECK((estimated - truth).norm() < 0.05);
}

TEST_CASE("LocalMapVo with background BA tracks a simulated junction as inline BA does", "[localmap][bundle_thread][sim]") {
    const fs::path root = fs::temp_directory_path() / "mlpslam_test_bundle_thread_vo";
    fs::remove_all(root);
    sim::SimConfig sc;
    sc.scenario = sim::Scenario::Junction, sc.seed = 1, sc.frames = 30;
    sim::StereoSimulator simulator(sc);
    (void)kitti::write_simulated_sequence(simulator, root, "00");
    const vo::StereoSequence s = vo::odometry_sequence(root, "00");
    double ate[2] = {0, 0};
    for (int background = 0; background < 2; ++background) {
        PipelineConfig pc;
        pc.mode = FilterMode::Oracle;
        FilterPipeline pipeline(pc, NoClassifier{}, RobustPoseSolver(RobustPoseSolverConfig{}));
        vo::LocalMapVoConfig config;
        config.background_bundle_adjustment = background != 0;
        vo::LocalMapVo vo(s.camera, config, std::move(pipeline), CeresLocalBundleAdjuster{});
        CHECK(vo.background_bundle_adjustment() == (background != 0));
        vo::RunOptions options;
        options.score_labels = false;
        const vo::SequenceRun run = vo::run_sequence(s, vo, options);
        vo.finish_mapping();
        CHECK(run.failures.empty());
        CHECK(run.map_failures.empty());
        CHECK(run.local_ba_count() > 0);
        for (const auto& frame : run.frames) CHECK(frame.ms[static_cast<std::size_t>(vo::RunModule::Latency)] > 0);
        ate[background] = evaluate_trajectory(s.ground_truth, run.poses, TrajectoryEvaluationOptions{}).ate_rmse_m;
    }
    INFO("ATE inline " << ate[0] << " m, background " << ate[1] << " m");
    CHECK(ate[0] < 0.03);
    CHECK(ate[1] < 0.03);
    fs::remove_all(root);
}
