// run_orbslam2: drives ORB-SLAM2 (stereo, no viewer) over a KITTI raw drive or a KITTI odometry
// sequence the way its stereo_kitti example does (images as given, paced at the frame rate), with
// mlpslam's filters inside it in a chosen mode, and writes the trajectory and a JSON summary
// (ATE by the library's evaluate_trajectory, ORB-SLAM2's tracking time per frame, lost frames,
// the filters' time per frame). Built by scripts/orbslam2_host.sh twice: against ORB-SLAM2 with
// the hooks (MLPSLAM_ORBSLAM2_HOOKS: every mode) and against the untouched ORB-SLAM2 (mode
// `unmodified` only).
//
//   run_orbslam2 --vocabulary V --settings S --kitti-raw DATE_DIR --drive D --mode full
//                --model data/models/default.txt --out DIR [--seed N] [--quiet]

#include <mlpslam/error.hpp>
#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/opencv/box_plot.hpp>
#include <mlpslam/opencv/draw.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/pipeline/modes.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/vo/sequence.hpp>

#ifdef MLPSLAM_ORBSLAM2_HOOKS
#include "orbslam2_filters.hpp"
#endif

#include "System.h"  // ORB-SLAM2

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;

namespace {

struct Options {
    std::string vocabulary, settings, kitti_raw, drive, odometry, sequence, labels, out;
    std::string mode = "none", model, fit_on;
    std::size_t first = 0, frames = 0;
    std::uint64_t seed = 0;
    double period_s = 0.1;
    bool quiet = false;
    bool no_probation = false;
    bool belief = false, no_belief = false;  // neither: the mode's default (on in full)

    /// --belief, --no-belief or neither (DynamicBeliefConfig::enabled).
    [[nodiscard]] std::optional<bool> belief_setting() const {
        return belief || no_belief ? std::optional<bool>(belief) : std::nullopt;
    }
};

nlohmann::json spread_json(std::vector<double> v) {
    if (v.empty()) return nullptr;
    const double mean = [&] {
        double s = 0;
        for (double x : v) s += x;
        return s / static_cast<double>(v.size());
    }();
    const double p90 = quantile_in_place(std::span<double>(v), 0.9);
    return {{"median", median_in_place(std::span<double>(v))}, {"p90", p90}, {"mean", mean}, {"frames", v.size()}};
}

int run(const Options& o) {
    const bool unmodified = o.mode == "unmodified";
    const std::optional<FilterMode> mode = unmodified ? std::nullopt : parse_filter_mode(o.mode);
    if (!unmodified && !mode) throw InvalidArgument("unknown mode '" + o.mode + "' (unmodified, " + filter_mode_names() + ")");
#ifndef MLPSLAM_ORBSLAM2_HOOKS
    if (!unmodified)
        throw InvalidArgument("this run_orbslam2 is built against the untouched ORB-SLAM2: mode 'unmodified' only");
#endif
    vo::StereoSequence seq = !o.kitti_raw.empty() ? vo::raw_sequence(o.kitti_raw, o.drive, true)
                                                   : vo::odometry_sequence(o.odometry, o.sequence, o.labels);
    if (o.kitti_raw.empty()) seq.name = fs::path(o.odometry).filename().string() + "/" + o.sequence;
    if (o.first > 0 || o.frames > 0) seq.restrict_frames(o.first, o.frames);
    if (mode && uses_boxes(*mode) && !seq.has_boxes())
        throw InvalidArgument("mode '" + o.mode + "' needs object boxes, and " + seq.name + " has none");
    fs::create_directories(o.out);

#ifdef MLPSLAM_ORBSLAM2_HOOKS
    std::optional<orbslam2::Filters> filters;
    if (mode) {
        orbslam2::FilterSettings settings{*mode, o.model, o.fit_on, o.seed, !o.no_probation};
        settings.belief.enabled = o.belief_setting();
        filters.emplace(settings);
        orbslam2::install_filters(&*filters);
    }
#endif
    // ORB-SLAM2 talks on stdout; keep ours apart
    ORB_SLAM2::System slam(o.vocabulary, o.settings, ORB_SLAM2::System::STEREO, false);
    std::vector<double> track_ms;
    std::size_t lost = 0, not_initialised = 0;
    opencv::StereoImages previous;
    for (std::size_t t = 0; t < seq.size(); ++t) {
        opencv::StereoImages images = seq.load_images(t);
#ifdef MLPSLAM_ORBSLAM2_HOOKS
        if (filters) {
            orbslam2::FrameInput in;
            in.index = t;
            if (seq.has_boxes()) in.boxes = seq.boxes[t], in.moving = seq.box_is_moving[t];
            in.left = opencv::gray_view(images.left);
            if (!previous.left.empty()) in.previous_left = opencv::gray_view(previous.left);
            filters->begin_frame(std::move(in));
        }
#endif
        const auto t1 = std::chrono::steady_clock::now();
        slam.TrackStereo(images.left, images.right, static_cast<double>(t) * o.period_s);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
        track_ms.push_back(ms);
        const int state = slam.GetTrackingState();
        lost += state == ORB_SLAM2::Tracking::LOST;
        not_initialised += state == ORB_SLAM2::Tracking::NOT_INITIALIZED;
        previous = std::move(images);
        if (!o.quiet && isatty(STDERR_FILENO))
            std::fprintf(stderr, "\r%s %s: frame %zu/%zu", seq.name.c_str(), o.mode.c_str(), t + 1, seq.size());
        const double wait_ms = o.period_s * 1000.0 - ms;  // stereo_kitti's pacing
        if (wait_ms > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(wait_ms));
    }
    if (!o.quiet && isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
    slam.Shutdown();
#ifdef MLPSLAM_ORBSLAM2_HOOKS
    orbslam2::install_filters(nullptr);
#endif
    const fs::path raw_trajectory = fs::path(o.out) / "CameraTrajectory.orbslam2.txt";
    slam.SaveTrajectoryKITTI(raw_trajectory.string());
    const std::vector<RigidMotion> poses = read_kitti_poses(raw_trajectory);
    fs::remove(raw_trajectory);
    write_kitti_poses(fs::path(o.out) / "trajectory.txt", poses);
    // ORB-SLAM2 writes one line per keyframe left in its map (culled ones are gone): its map's size
    const fs::path keyframe_trajectory = fs::path(o.out) / "KeyFrameTrajectory.orbslam2.txt";
    slam.SaveKeyFrameTrajectoryTUM(keyframe_trajectory.string());
    std::size_t keyframes = 0;
    {
        std::ifstream in(keyframe_trajectory);
        for (std::string line; std::getline(in, line);) keyframes += !line.empty();
    }
    fs::remove(keyframe_trajectory);

    nlohmann::json j;
    j["sequence"] = seq.name;
    j["mode"] = o.mode;
    if (!o.model.empty()) j["model"] = fs::path(o.model).filename().string();
    if (o.no_probation) j["probation"] = false;
    if (mode && uses_classifier(*mode)) j["belief"] = evidence_active(*mode, o.belief_setting());
    j["build"] =
#ifdef MLPSLAM_ORBSLAM2_HOOKS
        "orbslam2+mlpslam";
#else
        "orbslam2";
#endif
    j["frames"] = seq.size();
    j["poses"] = poses.size();
    j["lost_frames"] = lost;
    j["not_initialised_frames"] = not_initialised;
    j["keyframes"] = keyframes;
    j["tracking_ms"] = spread_json(track_ms);
    if (seq.has_ground_truth() && poses.size() == seq.size()) {
        const TrajectoryEvaluation e = evaluate_trajectory(seq.ground_truth, poses, TrajectoryEvaluationOptions{});
        j["ate_rmse_m"] = e.ate_rmse_m;
        j["rpe_trans_m"] = e.rpe.translation_rmse_m;
    } else {
        j["ate_rmse_m"] = nullptr;
        j["ate_missing_reason"] = seq.has_ground_truth() ? "ORB-SLAM2 saved " + std::to_string(poses.size()) +
                                                               " poses for " + std::to_string(seq.size()) + " frames"
                                                         : "no ground truth";
    }
#ifdef MLPSLAM_ORBSLAM2_HOOKS
    if (filters) {
        const auto& records = filters->records();
        // one FrameRecord member over every judged frame, as a spread
        const auto spread = [&](auto member) {
            std::vector<double> v;
            for (const auto& r : records) v.push_back(static_cast<double>(r.*member));
            return spread_json(std::move(v));
        };
        std::size_t coarse_failed = 0;
        for (const auto& r : records) coarse_failed += uses_classifier(*mode) && !r.coarse_ok;
        j["filters"] = {{"frames_judged", records.size()},
                        {"keyframes", filters->keyframes()},
                        {"ms", spread(&orbslam2::FrameRecord::ms)},
                        {"pipeline_ms", spread(&orbslam2::FrameRecord::pipeline_ms)},
                        {"correspondences", spread(&orbslam2::FrameRecord::correspondences)},
                        {"box_matches", spread(&orbslam2::FrameRecord::box_matches)},
                        {"refused", spread(&orbslam2::FrameRecord::refused)},
                        {"probation", spread(&orbslam2::FrameRecord::probation)},
                        {"local_map_refused", spread(&orbslam2::FrameRecord::local_map_refused)},
                        {"local_map_probation_kept", spread(&orbslam2::FrameRecord::local_map_probation_kept)},
                        {"refused_matched", spread(&orbslam2::FrameRecord::refused_matched)},
                        {"keypoints_in_boxes", spread(&orbslam2::FrameRecord::in_boxes)},
                        {"unjudged_in_boxes", spread(&orbslam2::FrameRecord::unjudged_in_boxes)},
                        {"unjudged_in_boxes_with_depth", spread(&orbslam2::FrameRecord::unjudged_with_depth)},
                        {"coarse_pose_failed_frames", coarse_failed}};
        if (const auto a = filters->rule_test_accuracy()) j["rule_test_accuracy"] = *a;
    }
#endif
    write_file_atomically(fs::path(o.out) / "run.json", [&](std::ostream& out) { out << j.dump(2) << "\n"; });
    std::cerr << seq.name << " " << o.mode << ": ATE "
              << (j["ate_rmse_m"].is_null() ? std::string("n/a") : std::to_string(j["ate_rmse_m"].get<double>()))
              << " m, lost " << lost << ", tracking median " << j["tracking_ms"]["median"].get<double>() << " ms\n";
    return 0;
}

// The median of a list of per-run values, null when empty.
nlohmann::json median_json(std::vector<double> v) {
    if (v.empty()) return nullptr;
    return median_in_place(std::span<double>(v));
}

// OUT/MODE/RUN/run.json -> OUT/summary.json and a table on stdout; the ATE of every run, one box
// per mode, as one panel of `panels`.
int summarise(const fs::path& out, std::vector<opencv::BoxPanel>& panels) {
    std::vector<std::string> order{"unmodified"};
    for (const FilterModeInfo& i : kFilterModes) order.emplace_back(i.name);
    std::vector<std::string> others;  // variants run by hand (e.g. full_no_probation), after the modes
    for (const auto& entry : fs::directory_iterator(out))
        if (entry.is_directory() && std::find(order.begin(), order.end(), entry.path().filename().string()) == order.end())
            others.push_back(entry.path().filename().string());
    std::sort(others.begin(), others.end());
    order.insert(order.end(), others.begin(), others.end());
    nlohmann::json summary = nlohmann::json::object();
    opencv::BoxPanel panel;
    std::size_t most_runs = 0;
    std::printf("%s\n\n", out.filename().string().c_str());
    std::printf("| mode | runs | ATE median (min-max) m | lost frames | tracking ms (median) | filters ms (median) |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (const std::string& mode : order) {
        const fs::path dir = out / mode;
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        std::vector<double> ate, track, filt, lost;
        std::size_t runs = 0, missing = 0;
        std::string sequence;
        for (const auto& entry : fs::directory_iterator(dir)) {
            const fs::path f = entry.path() / "run.json";
            if (!fs::exists(f, ec)) continue;
            std::ifstream in(f);
            nlohmann::json j;
            try {
                in >> j;
            } catch (const std::exception& e) {
                throw DataError(f.string(), 0, std::string("not a run summary: ") + e.what());
            }
            ++runs;
            sequence = j.value("sequence", "");
            if (j["ate_rmse_m"].is_number()) ate.push_back(j["ate_rmse_m"].get<double>());
            else ++missing;
            lost.push_back(j["lost_frames"].get<double>());
            if (j["tracking_ms"].is_object()) track.push_back(j["tracking_ms"]["median"].get<double>());
            if (j.contains("filters") && j["filters"]["ms"].is_object()) filt.push_back(j["filters"]["ms"]["median"].get<double>());
        }
        if (runs == 0) continue;
        nlohmann::json m;
        m["runs"] = runs;
        m["runs_without_ate"] = missing;
        m["ate_rmse_m"] = ate;
        if (!ate.empty()) {
            m["ate_median_m"] = median_json(ate);
            m["ate_min_m"] = *std::min_element(ate.begin(), ate.end());
            m["ate_max_m"] = *std::max_element(ate.begin(), ate.end());
        }
        m["lost_frames"] = lost;
        m["tracking_ms_median"] = median_json(track);
        m["filters_ms_median"] = median_json(filt);
        m["sequence"] = sequence;
        summary[mode] = m;
        panel.boxes.push_back({mode, opencv::plot_colour(panel.boxes.size()), ate});
        most_runs = std::max(most_runs, runs);
        char ate_text[96] = "n/a";
        if (!ate.empty())
            std::snprintf(ate_text, sizeof ate_text, "%.3f (%.3f-%.3f)%s", m["ate_median_m"].get<double>(),
                          m["ate_min_m"].get<double>(), m["ate_max_m"].get<double>(),
                          missing > 0 ? (" + " + std::to_string(missing) + " without").c_str() : "");
        double lost_sum = 0;
        for (double l : lost) lost_sum += l;
        std::printf("| %s | %zu | %s | %.0f | %.1f | %s |\n", mode.c_str(), runs, ate_text, lost_sum,
                    track.empty() ? 0.0 : m["tracking_ms_median"].get<double>(),
                    filt.empty() ? "-" : std::to_string(m["filters_ms_median"].get<double>()).substr(0, 5).c_str());
    }
    std::printf("\n");
    write_file_atomically(out / "summary.json", [&](std::ostream& o) { o << summary.dump(2) << "\n"; });
    panel.title = out.filename().string() + ": ORB-SLAM2, " + std::to_string(most_runs) + " runs a mode";
    if (!panel.boxes.empty()) panels.push_back(std::move(panel));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"ORB-SLAM2 (stereo) with mlpslam's filters over a KITTI sequence"};
    std::vector<std::string> summarise_dirs;
    std::string plot;
    app.add_option("--summarise", summarise_dirs, "only summarise the runs under these folders (MODE/RUN/run.json)");
    app.add_option("--plot", plot, "with --summarise: a PNG of the ATE per mode, a panel per folder");
    app.add_option("--vocabulary", o.vocabulary, "ORB-SLAM2 vocabulary (text)");
    app.add_option("--settings", o.settings, "ORB-SLAM2 settings YAML of the camera");
    auto* raw = app.add_option("--kitti-raw", o.kitti_raw, "KITTI raw date folder (holding calib_*.txt)");
    app.add_option("--drive", o.drive, "drive folder name, with --kitti-raw");
    auto* odo = app.add_option("--odometry", o.odometry, "KITTI odometry root (sequences/, poses/)")->excludes(raw);
    app.add_option("--sequence", o.sequence, "sequence name, with --odometry");
    app.add_option("--labels", o.labels, "KITTI tracking label file (default: the sequence's labels.txt)");
    app.add_option("--mode", o.mode, "unmodified (no filters) or a filter mode: " + filter_mode_names());
    app.add_option("--model", o.model, "MLP weights (modes mlp, full)");
    app.add_option("--fit-on", o.fit_on, "labelled CSV a rule mode fits its rule on");
    app.add_option("--first", o.first, "first frame");
    app.add_option("--frames", o.frames, "frames to run (0: all)");
    app.add_option("--seed", o.seed, "seed of the coarse pose's RANSAC");
    app.add_option("--period", o.period_s, "seconds between frames (pacing, as stereo_kitti)");
    app.add_option("--out", o.out, "output folder (trajectory.txt, run.json)");
    app.add_flag("--quiet", o.quiet, "no progress on stderr");
    auto* belief = app.add_flag("--belief", o.belief,
                                "evidence over time per map point and object in any classifier mode "
                                "(stages/dynamic_belief.hpp; the default in full only)");
    app.add_flag("--no-belief", o.no_belief, "each frame judged alone, in full too")->excludes(belief);
    app.add_flag("--no-probation", o.no_probation,
                 "full and the rules: refuse unjudged in-box keypoints from the map too (docs/frontend_adapter.md)");
    CLI11_PARSE(app, argc, argv);
    if (!summarise_dirs.empty()) {
        try {
            std::vector<opencv::BoxPanel> panels;
            for (const std::string& d : summarise_dirs) summarise(d, panels);
            if (!plot.empty() && !panels.empty()) {
                int width = 0;
                for (const auto& p : panels) width = std::max(width, opencv::box_plot_width(p.boxes.size()));
                opencv::write_png(plot, opencv::draw_box_plots(panels, width));
            }
            return 0;
        } catch (const std::exception& e) {
            std::cerr << "error: " << e.what() << "\n";
            return 1;
        }
    }
    if (o.vocabulary.empty() || o.settings.empty() || o.out.empty()) {
        std::cerr << "error: --vocabulary, --settings and --out are required\n";
        return 2;
    }
    if (raw->count() == 0 && odo->count() == 0) {
        std::cerr << "error: give --kitti-raw DIR --drive NAME or --odometry ROOT --sequence NAME\n";
        return 2;
    }
    try {
        return run(o);
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
}
