// mlpslam run (--kitti-raw DATE_DIR --drive DRIVE | --kitti-odom ROOT --seq NN) --mode MODE --out TRAJ
//             [--model MODEL] [--features N] [--first N --frames N] [--seed S] [--json]:
// frame-to-frame stereo VO on the example frontend with the filter pipeline in the loop; writes the
// trajectory (KITTI pose file), reports failures, per-module times, the trajectory errors against
// the ground truth and, on a raw drive with tracklets, the live labels scored against the 3-D boxes.

#include "mlpslam/cli.hpp"
#include "mlpslam/detector_options.hpp"
#include "mlpslam/default_model.hpp"

#include <mlpslam/detection/stand_in.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/opencv/draw.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/vo/run.hpp>
#include <mlpslam/vo/run_frames.hpp>
#include <mlpslam/vo/sequence.hpp>
#include <mlpslam/vo/vo_run.hpp>
#ifdef MLPSLAM_HAVE_CERES
#include <mlpslam/ceres/local_ba.hpp>
#endif

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace mlpslam::cli {
namespace {


struct RunCommandOptions {
    std::string kitti_raw, drive, kitti_odom, seq;
    std::string mode = "full";
    std::string tracker = "map";
    std::string out;
    std::string model;
    std::string boxes;
    std::string fit_on;
    int features = 2000;
    double max_depth_m = 0.0;
    std::size_t first = 0;
    std::size_t frames = 0;
    std::uint64_t seed = 0;
    int threads = 2;
    double rate_hz = 0.0;
    long figure_frame = -1;
    std::string figure_out;
    std::string frames_csv;
    bool json = false;
    bool cull_keyframes = false;
    bool fuse_points = false;
    std::string far_observations = "auto";
    DynamicBeliefConfig belief;  // enabled: unset, --belief or --no-belief
    bool belief_on = false, belief_off = false;
    DetectorOptions detector;
};

nlohmann::json confusion_json(const ConfusionMatrix& c) {
    return {{"points", c.total()},       {"accuracy", c.accuracy()},   {"f1", c.f1()},
            {"precision", c.precision()}, {"recall", c.recall()},       {"tp", c.true_positive},
            {"fp", c.false_positive},     {"tn", c.true_negative},      {"fn", c.false_negative}};
}

void report(Context& context, const RunCommandOptions& o, const vo::StereoSequence& sequence,
            const vo::SequenceRun& run, const DetectorStandInStats& detector) {
    const auto times = run.module_times();
    std::optional<TrajectoryEvaluation> eval, eval_image_time;
    if (sequence.has_ground_truth() && run.poses.size() >= 2)
        eval = evaluate_trajectory(sequence.ground_truth, run.poses, TrajectoryEvaluationOptions{});
    if (!sequence.ground_truth_at_image_times.empty() && run.poses.size() >= 2)
        eval_image_time = evaluate_trajectory(sequence.ground_truth_at_image_times, run.poses, TrajectoryEvaluationOptions{});
    std::size_t fallbacks = 0, fine_inliers = 0;
    for (const auto& f : run.frames) fallbacks += f.descriptor_fallback, fine_inliers += f.fine_inliers;
    const double mean_inliers =
        run.frames.size() > 1 ? static_cast<double>(fine_inliers) / static_cast<double>(run.frames.size() - 1) : 0.0;
    if (o.json) {
        nlohmann::json j{{"sequence", sequence.name}, {"mode", o.mode}, {"tracker", o.tracker}, {"threads", o.threads}, {"rate_hz", o.rate_hz},
                         {"frames", run.frames.size()}, {"wall_s", run.wall_s},
                         {"out", o.out},              {"failures", nlohmann::json::array()},
                         {"descriptor_fallbacks", fallbacks}, {"mean_fine_inliers", mean_inliers},
                         {"detector", o.detector.json(detector)}};
        for (const auto& f : run.failures) j["failures"].push_back({{"frame", f.frame}, {"reason", f.reason}});
        nlohmann::json ms;
        for (std::size_t m = 0; m < vo::kRunModuleCount; ++m)
            ms[std::string(vo::kRunModuleNames[m])] = {{"median", times[m].median_ms}, {"p90", times[m].p90_ms}};
        j["ms"] = ms;
        j["peak_rss_mb"] = run.peak_rss_mb;
        const vo::FrameSpread sigma = run.translation_sigma();
        j["translation_sigma_m"] = {{"frames", sigma.frames}, {"median", sigma.median}, {"p90", sigma.p90}, {"max", sigma.max}};
        j["translation_unobservable_frames"] = run.translation_unobservable_frames();
        j["refused_consensus_frames"] = run.refused_consensus_frames();
        const vo::SceneSummary scene = run.scene();
        auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
        j["scene"] = {{"frames", scene.frames}, {"close_points_median", number(scene.close_points_median)},
                      {"close_points_min", scene.close_points_min}, {"far_share", number(scene.far_share)},
                      {"mover_share", number(scene.mover_share)}};
        const bool belief = evidence_active(parse_filter_mode(o.mode).value_or(FilterMode::None), o.belief.enabled);
        j["belief"] = {{"enabled", belief}, {"decay", o.belief.decay}, {"cap", o.belief.cap},
                       {"threshold", o.belief.threshold}, {"object_weight", o.belief.object_weight},
                       {"forget_frames", o.belief.forget_frames}, {"keep_frame_refusals", o.belief.keep_frame_refusals},
                       {"overruled", run.belief_overruled()}};
        if (run.local_map) {
            const auto ba = run.local_ba_per_keyframe();
            const auto& last = run.frames.back();
            j["local_map"] = {{"keyframes", last.keyframes}, {"map_points", last.map_points},
                              {"bundle_adjustment", run.bundle_adjustment},
                              {"local_ba_ms_per_keyframe", {{"median", ba.median_ms}, {"p90", ba.p90_ms}}},
                              {"local_ba_runs", run.local_ba_count()},
                              {"local_ba_interrupted", run.local_ba_interrupted()},
                              {"map_failures", nlohmann::json::array()}};
            const auto far = run.far_stereo();
            j["local_map"]["far_stereo"] = {
                {"setting", o.far_observations}, {"measurements", far.measurements}, {"median_bias_px", far.median_bias_px},
                {"median_relative_depth_error", far.median_relative_depth_error},
                {"frames_trusted", far.frames_trusted},
                {"first_trusted_frame", far.frames_trusted > 0 ? nlohmann::json(far.first_trusted_frame) : nlohmann::json(nullptr)}};
            if (run.map_memory) {
                const MapMemory& m = *run.map_memory;
                j["local_map"]["memory"] = {{"map_mb", m.total_mb()},
                                            {"keyframe_mb", static_cast<double>(m.keyframe_bytes) / (1024.0 * 1024.0)},
                                            {"point_mb", static_cast<double>(m.point_bytes) / (1024.0 * 1024.0)},
                                            {"keyframes_stored", m.keyframes}, {"keypoints_held", m.keypoints},
                                            {"point_slots", m.point_slots}, {"observations", m.observations}};
                j["local_map"]["culled_keyframes"] = m.keyframes - last.keyframes;
            }
            for (const auto& f : run.map_failures)
                j["local_map"]["map_failures"].push_back({{"frame", f.frame}, {"reason", f.reason}});
        }
        if (eval) {
            j["ate_rmse_m"] = eval->ate_rmse_m;
            j["rpe_trans_m"] = eval->rpe.translation_rmse_m;
            j["rpe_rot_deg"] = eval->rpe.rotation_rmse_deg;
            j["t_err_pct"] = eval->kitti ? nlohmann::json(eval->kitti->translation_pct) : nlohmann::json(nullptr);
            j["r_err_deg_per_100m"] =
                eval->kitti ? nlohmann::json(eval->kitti->rotation_deg_per_100m) : nlohmann::json(nullptr);
        }
        if (eval_image_time) {
            j["ground_truth_at_image_times"] = {{"ate_rmse_m", eval_image_time->ate_rmse_m},
                                                {"rpe_trans_m", eval_image_time->rpe.translation_rmse_m},
                                                {"rpe_rot_deg", eval_image_time->rpe.rotation_rmse_deg}};
        }
        if (run.score) {
            j["live_labels"] = {{"in_box", confusion_json(run.score->in_box)},
                                {"candidates", confusion_json(run.score->candidates)},
                                {"observable", confusion_json(run.score->observable)},
                                {"ambiguous_left_out", run.score->ambiguous},
                                {"static_point_loss", run.score->static_point_loss()}};
            nlohmann::json by_class = nlohmann::json::object(), by_depth = nlohmann::json::array();
            for (std::size_t c = 0; c < eval::kObjectClassCount; ++c)
                if (run.score->in_box_by_class[c].total() > 0)
                    by_class[std::string(to_string(static_cast<ObjectClass>(c)))] =
                        confusion_json(run.score->in_box_by_class[c]);
            for (std::size_t b = 0; b < eval::kLiveScoreDepthBins; ++b) {
                nlohmann::json bin = confusion_json(run.score->in_box_by_depth[b]);
                bin["from_m"] = b == 0 ? 0.0 : eval::kLiveScoreDepthEdgesM[b - 1];
                bin["to_m"] = b < eval::kLiveScoreDepthEdgesM.size() ? nlohmann::json(eval::kLiveScoreDepthEdgesM[b])
                                                                     : nlohmann::json(nullptr);
                by_depth.push_back(std::move(bin));
            }
            j["live_labels"]["in_box_by_class"] = std::move(by_class);
            j["live_labels"]["in_box_by_depth"] = std::move(by_depth);
        }
        print_json(context, j);
        return;
    }
    auto& out = context.out;
    out << "sequence: " << sequence.name << "  mode: " << o.mode << "  frames: " << run.frames.size()
        << "  threads: " << o.threads << "  wall time: " << run.wall_s << " s\n";
    out << "trajectory: " << o.out << '\n';
    out << "detector: " << o.detector.json(detector).dump() << '\n';
    out << "failed frames: " << run.failures.size();
    for (const auto& f : run.failures) out << "  [" << f.frame << ": " << f.reason << "]";
    if (const std::size_t n = run.translation_unobservable_frames(); n > 0)
        out << "\nframes whose translation the scene could not constrain (went on from the motion model): " << n;
    if (const std::size_t n = run.refused_consensus_frames(); n > 0)
        out << "\nframes whose points' consensus contradicted the motion model (a mover taken for the world, refused): " << n;
    if (const vo::SceneSummary scene = run.scene(); scene.frames > 0) {
        out << "\nscene: " << scene.close_points_median << " close matched points per frame (fewest "
            << scene.close_points_min << "), " << std::lround(100 * scene.far_share) << " % of the matches far or without depth";
        if (std::isfinite(scene.mover_share)) out << ", " << std::lround(100 * scene.mover_share) << " % on movers";
    }
    out << "\ndescriptor fallbacks: " << fallbacks << "  mean fine-pose inliers: " << mean_inliers << '\n';
    if (run.local_map)
        out << "local map: " << run.frames.back().keyframes << " keyframes, " << run.frames.back().map_points
            << " map points, " << run.map_failures.size() << " frames not tracked on the map, local BA "
            << (run.bundle_adjustment ? "on" : "off (no adjuster in this build)");
    if (run.local_map && run.bundle_adjustment)
        out << " (" << run.local_ba_count() << " adjustments, " << run.local_ba_interrupted()
            << " cut short by a new keyframe, " << (o.threads > 1 ? "on their own thread" : "inline") << ")";
    if (run.local_map) out << '\n';
    if (run.peak_rss_mb > 0) out << "peak resident memory: " << std::lround(run.peak_rss_mb) << " MB\n";
    if (run.map_memory)
        out << "map memory: " << std::lround(run.map_memory->total_mb()) << " MB (" << run.map_memory->keypoints
            << " keypoints in " << run.map_memory->keyframes << " keyframes, " << run.map_memory->point_slots
            << " point slots)\n";
    if (eval) {
        out << "ate_rmse_m: " << eval->ate_rmse_m << "  rpe_trans_m: " << eval->rpe.translation_rmse_m
            << "  rpe_rot_deg: " << eval->rpe.rotation_rmse_deg;
        if (eval->kitti) out << "  t_err_pct: " << eval->kitti->translation_pct;
        out << '\n';
    }
    if (eval_image_time)
        out << "against the ground truth at the image times: ate_rmse_m: " << eval_image_time->ate_rmse_m
            << "  rpe_trans_m: " << eval_image_time->rpe.translation_rmse_m << '\n';
    out << "ms per frame (median / p90):\n";
    for (std::size_t m = 0; m < vo::kRunModuleCount; ++m)
        out << "  " << vo::kRunModuleNames[m] << ": " << times[m].median_ms << " / " << times[m].p90_ms << '\n';
    if (run.score) {
        auto line = [&](const char* name, const ConfusionMatrix& c) {
            out << "  " << name << ": " << c.total() << " points, accuracy " << 100.0 * c.accuracy() << " %, F1 "
                << 100.0 * c.f1() << " %\n";
        };
        out << "live labels against the 3-D boxes (ambiguous left out: " << run.score->ambiguous << "):\n";
        line("in-box points", run.score->in_box);
        line("classifier candidates", run.score->candidates);
        line("observable candidates", run.score->observable);
        out << "  static in-box points refused (lost to the map): " << 100.0 * run.score->static_point_loss() << " %\n";
    }
}

void run_command(Context& context, const RunCommandOptions& o) {
    const bool raw = !o.kitti_raw.empty();
    if (raw == !o.kitti_odom.empty())
        throw InvalidArgument("give either --kitti-raw DATE_DIR --drive DRIVE or --kitti-odom ROOT --seq NN");
    if (raw && o.drive.empty()) throw InvalidArgument("--kitti-raw needs --drive");
    if (!raw && o.seq.empty()) throw InvalidArgument("--kitti-odom needs --seq");
    if (raw && !o.boxes.empty()) throw InvalidArgument("--boxes is for --kitti-odom (a raw drive has its tracklets)");
    vo::VoRunConfig config;
    const std::optional<FilterMode> mode = parse_filter_mode(o.mode);
    if (!mode) throw InvalidArgument("unknown mode '" + o.mode + "' (" + filter_mode_names() + ")");
    const std::optional<vo::TrackerKind> tracker = vo::parse_tracker_kind(o.tracker);
    if (!tracker) throw InvalidArgument("unknown tracker '" + o.tracker + "' (map, frame)");
    config.mode = *mode;
    config.tracker = *tracker;
    config.model = o.model;
    if (o.model.empty() && uses_mlp(*mode)) {
        // no --model: the shipped default, embedded in the program
        config.weights = default_model();
        if (!uses_boxes(*mode) && config.weights->input_names().size() > kErrorFeatureCount)
            throw InvalidArgument("mode '" + o.mode + "' runs without boxes, and the default model (" +
                                  kDefaultModelName + ") reads box context: give --model, e.g. "
                                  "data/models/mlp_kitti_0001_k1.txt");
    }
    config.fit_on = o.fit_on;
    config.features = o.features;
    config.max_depth_m = o.max_depth_m;
    config.seed = o.seed;
    config.threads = o.threads;
    config.cull_keyframes = o.cull_keyframes;
    config.fuse_points = o.fuse_points;
    const std::optional<vo::FarObservations> far = vo::parse_far_observations(o.far_observations);
    if (!far) throw InvalidArgument("unknown --far-stereo '" + o.far_observations + "' (auto, mono, stereo)");
    config.far_observations = *far;
    config.belief = o.belief;
    config.detector = o.detector.config;
    config.validate();
    check_output(o.out, "--out");
    if (!o.figure_out.empty()) check_output(o.figure_out, "--figure-out");
    if (!o.frames_csv.empty()) check_output(o.frames_csv, "--frames-csv");
    vo::StereoSequence sequence =
        raw ? vo::raw_sequence(o.kitti_raw, o.drive, true) : vo::odometry_sequence(o.kitti_odom, o.seq, o.boxes);
    if (o.first > 0 || o.frames > 0) sequence.restrict_frames(o.first, o.frames);
    if (!o.figure_out.empty() && (o.figure_frame < 1 || static_cast<std::size_t>(o.figure_frame) >= sequence.size()))
        throw InvalidArgument("--figure " + std::to_string(o.figure_frame) + " is not a tracked frame (1.." +
                              std::to_string(sequence.size() - 1) + ")");
    Progress progress(context, "run " + o.mode, sequence.size());
    vo::RunOptions ro;
    ro.rate_hz = o.rate_hz;
    ro.progress = [&](std::size_t done, std::size_t) { progress.update(done); };
    if (!o.figure_out.empty()) {
        ro.on_frame = [&](std::size_t t, const opencv::StereoImages& images, const FrameData& frame) {
            if (static_cast<long>(t) != o.figure_frame) return;
            const std::string title = sequence.name + " frame " + std::to_string(t) + ", mode " + o.mode;
            opencv::write_png(o.figure_out, opencv::draw_labelled_points(images.left, frame.correspondences, frame.labels,
                                                                        frame.boxes, frame.box_is_moving, title));
        };
    }
#ifdef MLPSLAM_HAVE_CERES
    const vo::VoRun result = vo::run_vo(sequence, config, ro, CeresLocalBundleAdjuster{});
#else
    const vo::VoRun result = vo::run_vo(sequence, config, ro);
#endif
    progress.finish();
    if (result.rule_test_accuracy && !context.quiet)
        context.err << "mlpslam run: " << o.mode << " fitted on " << o.fit_on << " (test split accuracy "
                    << 100.0 * *result.rule_test_accuracy << " %)\n";
    write_kitti_poses(o.out, result.run.poses);
    if (!o.frames_csv.empty()) vo::write_frames_csv(o.frames_csv, result.run);
    report(context, o, sequence, result.run, result.detector);
}

const Register run_registration{"run", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<RunCommandOptions>();
    auto* cmd = app.add_subcommand("run", "Stereo VO with the dynamic-point filters in the loop; writes the trajectory");
    cmd->add_option("--kitti-raw", o->kitti_raw, "KITTI raw date folder (holding the calib_*.txt files)");
    cmd->add_option("--drive", o->drive, "Drive folder name or number (0001)");
    cmd->add_option("--kitti-odom", o->kitti_odom, "KITTI odometry root (holding sequences/ and poses/)");
    cmd->add_option("--seq", o->seq, "Odometry sequence name (00, 01, ...)");
    cmd->add_option("--mode", o->mode, filter_mode_names() + " (pipeline/modes.hpp; the rules are full with that rule)")->capture_default_str();
    cmd->add_option("--tracker", o->tracker, "map (local map, keyframes, local BA) or frame (frame to frame)")
        ->capture_default_str();
    cmd->add_option("--out", o->out, "Trajectory to write (KITTI poses, camera-to-world)")->required();
    cmd->add_option("--model", o->model,
                    std::string("MLP weights for the modes mlp and full (default: the shipped ") + kDefaultModelName + ")");
    cmd->add_option("--fit-on", o->fit_on, "Labelled CSV whose training split fits the rule of epipolar, pointslot, cfp");
    cmd->add_option("--boxes", o->boxes,
                    "KITTI tracking label file for --kitti-odom (default: sequences/NN/labels.txt when it exists)");
    cmd->add_option("--features", o->features, "ORB features per image")
        ->check(CLI::Range(100, 100000))
        ->capture_default_str();
    cmd->add_option("--max-depth", o->max_depth_m, "Farthest stereo depth the frontend accepts, m (0: a disparity of 1 px)")
        ->check(finite_non_negative())
        ->capture_default_str();
    cmd->add_option("--first", o->first, "First frame to run")->capture_default_str();
    cmd->add_option("--frames", o->frames, "Frames to run (0: all)")->capture_default_str();
    cmd->add_option("--seed", o->seed, "Seed of the RANSAC initialiser")->capture_default_str();
    cmd->add_option("--threads", o->threads,
                    "2: right image extracted on a second thread, local BA on its own (no frame waits for it; "
                    "runs vary a little); 1: one thread, the same trajectory every run")
        ->check(CLI::Range(1, 2))
        ->capture_default_str();
    cmd->add_option("--rate", o->rate_hz,
                    "Hand the frames over at this many per second, as a camera would (KITTI: 10); 0: as fast as it goes")
        ->check(finite_non_negative())
        ->capture_default_str();
    cmd->add_option("--figure", o->figure_frame, "Frame to draw with its labels (static blue, dynamic yellow)");
    cmd->add_option("--figure-out", o->figure_out, "PNG of the --figure frame");
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->add_option("--frames-csv", o->frames_csv,
                    "CSV of every frame: times per module and latency (ms), map size, local BA written back");
    cmd->add_flag("--cull-keyframes", o->cull_keyframes, "Cull redundant keyframes (ORB-SLAM2's rule; off by default)");
    cmd->add_flag("--fuse-points", o->fuse_points,
                  "Fuse each new keyframe's points with its neighbours' (ORB-SLAM2's SearchInNeighbors; off by default)");
    cmd->add_option("--far-stereo", o->far_observations,
                    "Stereo keypoints beyond 35 baselines in the map's pose and BA: auto (mono until the map finds "
                    "this run's far disparities unbiased), mono, stereo (docs/local_map.md)")
        ->capture_default_str();
    auto& bc = o->belief;
    auto* on = cmd->add_flag("--belief", o->belief_on,
                             "Evidence over time in any classifier mode: label candidates from their feature track's "
                             "and object's accumulated log-odds (docs/belief.md; the default in full only)");
    cmd->add_flag("--no-belief", o->belief_off, "Each frame judged alone, in full too (the single-frame pipeline)")
        ->excludes(on);
    cmd->add_option("--belief-decay", bc.decay, "Per-frame decay of the beliefs, (0, 1]")->capture_default_str();
    cmd->add_option("--belief-cap", bc.cap, "Largest |belief|, log-odds")->capture_default_str();
    cmd->add_option("--belief-threshold", bc.threshold, "Dynamic above this combined log-odds")->capture_default_str();
    cmd->add_option("--belief-object-weight", bc.object_weight, "Weight of the object's belief")->capture_default_str();
    cmd->add_flag("--belief-overrule{false}", bc.keep_frame_refusals,
                  "Let the beliefs take back refusals of the classifier too (better labels, a worse pose: "
                  "docs/belief.md); default: they only add refusals");
    o->detector.add(cmd, "seeded detector noise + SORT tracker");
    cmd->callback([&context, o] {
        o->detector.resolve();
        if (o->belief_on || o->belief_off) o->belief.enabled = o->belief_on;
        run_command(context, *o);
    });
}};

}  // namespace
}  // namespace mlpslam::cli
