#pragma once
/// @file vo/demo.hpp
/// The whole system on data it makes itself: simulates short street sequences of two of the
/// evidence suite's scenarios (by default `jam`, where movers hurt, and `depot`, where dropping
/// every box hurts: docs/suite.md) at three seeds each in the KITTI odometry layout, runs the
/// visual odometry in several filter modes on each (vo::run_vo, with the given MLP for the
/// classifier modes), scores every trajectory (ATE after SE(3) alignment) and the live labels
/// against the exact 3-D boxes, summarises each scenario and mode over its seeds (median and
/// range: one run is not a result), and draws a trajectory plot (the first seed of each scenario)
/// and a Figure-1-style frame (static points blue, dynamic yellow). `mlpslam demo` is this
/// function and a printout. Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/eval/live_score.hpp>
#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/kitti/sim_writer.hpp>
#include <mlpslam/mlp/model.hpp>
#include <mlpslam/opencv/draw.hpp>
#include <mlpslam/opencv/plot.hpp>
#include <mlpslam/sim/sequence.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/vo/sequence.hpp>
#include <mlpslam/vo/vo_run.hpp>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace mlpslam::vo {

/// One scenario of the demo, simulated at each of its seeds.
struct DemoSequence {
    sim::Scenario scenario = sim::Scenario::Jam;
    std::vector<std::uint64_t> seeds{1, 2, 3};
    std::size_t frames = 100;
};

/// What the demo runs and where it writes.
struct DemoConfig {
    /// The scenarios (each at most once, at least one seed each); a sequence is named
    /// SCENARIO_sSEED.
    std::vector<DemoSequence> sequences{{sim::Scenario::Jam, {1, 2, 3}, 100}, {sim::Scenario::Depot, {1, 2, 3}, 100}};
    /// Filter modes (not the rules, which need a CSV to fit on).
    std::vector<FilterMode> modes{FilterMode::None, FilterMode::Oracle, FilterMode::BoxDrop, FilterMode::Full};
    MlpModel model;                      ///< the classifier of the modes mlp and full
    int features = 2000;                 ///< ORB features per image
    /// VoRunConfig::threads of every run: 2 (default) extracts the right image and runs local BA on
    /// threads of their own, as a live system would (the numbers then vary a little from one demo
    /// to the next); 1 gives the same bytes every time.
    int threads = 2;
    std::filesystem::path out_dir;       ///< the trajectory plot and the figure go here (created)
    /// Where the sequences are simulated; empty: a new folder under the system's temporary folder.
    std::filesystem::path data_dir;
    bool keep_data = false;              ///< keep the simulated sequences (otherwise the demo removes them)
    std::size_t figure_sequence = 1;     ///< index of the scenario whose first seed's `full` run the figure shows
    std::size_t figure_frame = 0;        ///< frame of the figure (0: the middle frame)
    /// Called as the work goes on with a stage name ("simulate junction", "junction full") and
    /// the frames done of that stage.
    std::function<void(const std::string& stage, std::size_t done, std::size_t total)> progress;
};

/// One run of the demo.
struct DemoRow {
    std::string sequence;              ///< SCENARIO_sSEED
    std::string scenario;
    std::uint64_t seed = 0;
    FilterMode mode = FilterMode::None;
    std::size_t frames = 0;
    double ate_rmse_m = 0.0;           ///< after SE(3) alignment
    double rpe_translation_m = 0.0;    ///< per frame
    std::size_t failures = 0;          ///< frames whose pose failed
    double mean_fine_inliers = 0.0;
    double median_total_ms = 0.0;      ///< tracking time per frame
    std::optional<eval::LiveScore> score;    ///< live labels against the simulator's exact 3-D boxes
};

/// One scenario and mode over its seeds.
struct DemoSummaryRow {
    std::string scenario;
    FilterMode mode = FilterMode::None;
    std::size_t runs = 0;
    double median_ate_m = 0, min_ate_m = 0, max_ate_m = 0;
    std::optional<double> median_candidate_f1;  ///< the classifier modes: live F1 of the judged points
};

/// Median, min and max ATE (and the median live F1 of the classifier modes) of every scenario
/// and mode of `rows`, in the order they first appear.
[[nodiscard]] inline std::vector<DemoSummaryRow> summarise_demo(const std::vector<DemoRow>& rows) {
    std::vector<DemoSummaryRow> out;
    std::vector<std::vector<double>> ates, f1s;
    for (const DemoRow& r : rows) {
        std::size_t k = 0;
        while (k < out.size() && (out[k].scenario != r.scenario || out[k].mode != r.mode)) ++k;
        if (k == out.size()) {
            out.push_back({r.scenario, r.mode, 0, 0, 0, 0, std::nullopt});
            ates.emplace_back(), f1s.emplace_back();
        }
        ates[k].push_back(r.ate_rmse_m);
        if (uses_classifier(r.mode) && r.score && r.score->candidates.total() > 0) f1s[k].push_back(r.score->candidates.f1());
    }
    for (std::size_t k = 0; k < out.size(); ++k) {
        const SampleStats ate = sample_stats(std::move(ates[k]));
        out[k].runs = ate.n;
        out[k].median_ate_m = ate.median, out[k].min_ate_m = ate.min, out[k].max_ate_m = ate.max;
        if (!f1s[k].empty()) out[k].median_candidate_f1 = median_of(f1s[k]);
    }
    return out;
}

/// What the demo measured and wrote.
struct DemoResult {
    std::vector<DemoRow> rows;             ///< scenario by scenario, seed by seed, mode by mode
    std::vector<DemoSummaryRow> summary;   ///< scenario by scenario, mode by mode: over the seeds
    std::filesystem::path trajectory_plot; ///< PNG: per sequence a top view and the position error per frame
    std::filesystem::path figure;          ///< PNG: the labelled frame (empty without mode full)
    std::filesystem::path data_dir;        ///< where the sequences were simulated
    bool data_kept = false;                ///< whether data_dir is still there
    double seconds = 0.0;                  ///< wall time of the whole demo
};

namespace detail {
// Removes a folder the demo created when it goes out of scope, unless told to keep it.
struct DemoFolder {
    std::filesystem::path path;
    bool remove = false;
    DemoFolder() = default;
    DemoFolder(const DemoFolder&) = delete;
    DemoFolder& operator=(const DemoFolder&) = delete;
    ~DemoFolder() {
        std::error_code ec;
        if (remove) std::filesystem::remove_all(path, ec);
    }
};

// A new folder under the temporary folder, named from the clock (no two demos share one).
inline std::filesystem::path make_demo_folder() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path base = fs::temp_directory_path(ec);
    if (ec) throw DataError("(temporary folder)", 0, "no temporary folder: " + ec.message());
    auto stamp = static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
    for (int attempt = 0; attempt < 100; ++attempt, ++stamp) {
        const fs::path p = base / ("mlpslam-demo-" + std::to_string(stamp));
        if (fs::create_directory(p, ec)) return p;
    }
    throw DataError(base.string(), 0, "cannot create a folder for the demo's sequences");
}
}  // namespace detail

/// Runs the demo (see the file comment). The simulated data go to `config.data_dir` or a new
/// temporary folder, removed at the end (also when something fails) unless `keep_data`.
/// @throws InvalidArgument for no sequence, a scenario twice or without seeds, no mode, a rule mode,
/// a figure sequence out of range, or an empty out_dir; DataError from writing and reading the
/// files; InvalidArgument from run_vo (a model whose inputs the pipeline cannot feed).
/// `Adjuster` is the local bundle adjuster of every run, a fresh one per run (as run_vo's:
/// CeresLocalBundleAdjuster in a build with Ceres, as `mlpslam run` uses it; NoBundleAdjustment: none).
template <LocalBundleAdjuster Adjuster = NoBundleAdjustment>
[[nodiscard]] DemoResult run_demo(const DemoConfig& config) {
    namespace fs = std::filesystem;
    const auto start = std::chrono::steady_clock::now();
    if (config.sequences.empty()) throw InvalidArgument("demo: no sequence");
    if (config.modes.empty()) throw InvalidArgument("demo: no mode");
    if (config.out_dir.empty()) throw InvalidArgument("demo: no output folder");
    if (config.figure_sequence >= config.sequences.size())
        throw InvalidArgument("demo: figure sequence " + std::to_string(config.figure_sequence) + " of " +
                              std::to_string(config.sequences.size()));
    for (std::size_t i = 0; i < config.sequences.size(); ++i) {
        if (config.sequences[i].seeds.empty())
            throw InvalidArgument("demo: scenario '" + std::string(sim::to_string(config.sequences[i].scenario)) +
                                  "' has no seed");
        for (std::size_t j = 0; j < i; ++j)
            if (config.sequences[i].scenario == config.sequences[j].scenario)
                throw InvalidArgument("demo: scenario '" + std::string(sim::to_string(config.sequences[i].scenario)) +
                                      "' twice");
    }
    std::vector<VoRunConfig> runs;
    for (const FilterMode m : config.modes) {
        VoRunConfig r;
        r.mode = m;
        r.features = config.features;
        r.threads = config.threads;
        const std::string name(to_string(m));
        if (rule_of(m)) throw InvalidArgument("demo: mode '" + name + "' is a rule, which needs a CSV to fit on");
        if (uses_mlp(m)) {
            if (config.model.layers.empty()) throw InvalidArgument("demo: mode '" + name + "' needs a model");
            r.weights = config.model;
        }
        r.validate();
        runs.push_back(std::move(r));
    }
    std::error_code ec;
    fs::create_directories(config.out_dir, ec);
    if (ec) throw DataError(config.out_dir.string(), 0, "cannot create the output folder: " + ec.message());

    DemoResult result;
    detail::DemoFolder folder;
    if (config.data_dir.empty()) {
        folder.path = detail::make_demo_folder();
        folder.remove = !config.keep_data;
    } else {
        folder.path = config.data_dir;
    }
    result.data_dir = folder.path;
    auto report = [&](const std::string& stage, std::size_t done, std::size_t total) {
        if (config.progress) config.progress(stage, done, total);
    };

    std::vector<opencv::TrajectoryPanel> panels;
    std::vector<opencv::SeriesPanel> error_panels;
    for (std::size_t s = 0; s < config.sequences.size(); ++s) {
        const DemoSequence& spec = config.sequences[s];
        const std::string scenario(sim::to_string(spec.scenario));
        for (std::size_t k = 0; k < spec.seeds.size(); ++k) {
            const std::uint64_t seed = spec.seeds[k];
            const bool drawn = k == 0;  // the first seed of each scenario is plotted
            const std::string name = scenario + "_s" + std::to_string(seed);
            sim::SimConfig sc;
            sc.scenario = spec.scenario, sc.seed = seed, sc.frames = spec.frames;
            sim::StereoSimulator simulator(sc);
            (void)kitti::write_simulated_sequence(simulator, folder.path, name,
                                                  [&](std::size_t d, std::size_t t) { report("simulate " + name, d, t); });
            const StereoSequence sequence = odometry_sequence(folder.path, name);
            opencv::TrajectoryPanel panel;
            panel.title = scenario + " (seed " + std::to_string(seed) + ", " + std::to_string(sequence.size()) +
                          " frames), aligned SE(3)";
            panel.curves.push_back({"ground truth", cv::Scalar(0, 0, 0), opencv::positions_of(sequence.ground_truth), 3});
            opencv::SeriesPanel errors{scenario + " seed " + std::to_string(seed) + ": position error after alignment", "m", {}};
            const std::size_t figure_frame = config.figure_frame ? config.figure_frame : sequence.size() / 2;
            for (std::size_t m = 0; m < runs.size(); ++m) {
                RunOptions options;
                const std::string stage = name + " " + std::string(to_string(runs[m].mode));
                options.progress = [&](std::size_t d, std::size_t t) { report(stage, d, t); };
                if (drawn && s == config.figure_sequence && runs[m].mode == FilterMode::Full) {
                    result.figure = config.out_dir / ("demo_" + name + "_full_frame_" + std::to_string(figure_frame) + ".png");
                    options.on_frame = [&](std::size_t t, const opencv::StereoImages& images, const FrameData& frame) {
                        if (t != figure_frame) return;
                        const std::string title = name + " frame " + std::to_string(t) + ", full";
                        opencv::write_png(result.figure,
                                          opencv::draw_labelled_points(images.left, frame.correspondences, frame.labels,
                                                                       frame.boxes, frame.box_is_moving, title));
                    };
                }
                const VoRun vo = run_vo(sequence, runs[m], options, Adjuster{});
                const SequenceRun& run = vo.run;
                const TrajectoryEvaluation e = evaluate_trajectory(sequence.ground_truth, run.poses);
                DemoRow row;
                row.sequence = name, row.scenario = scenario, row.seed = seed, row.mode = runs[m].mode;
                row.frames = run.frames.size();
                row.ate_rmse_m = e.ate_rmse_m, row.rpe_translation_m = e.rpe.translation_rmse_m;
                row.failures = run.failures.size();
                std::size_t inliers = 0;
                for (const auto& f : run.frames) inliers += f.fine_inliers;
                row.mean_fine_inliers = run.frames.size() > 1 ? double(inliers) / double(run.frames.size() - 1) : 0.0;
                row.median_total_ms = run.module_times()[static_cast<std::size_t>(RunModule::Total)].median_ms;
                row.score = run.score;
                result.rows.push_back(std::move(row));
                if (!drawn) continue;
                std::vector<RigidMotion> aligned;
                opencv::SeriesCurve error{std::string(to_string(runs[m].mode)), opencv::plot_colour(m), {}};
                for (std::size_t t = 0; t < run.poses.size(); ++t) {
                    aligned.push_back(e.alignment.apply(run.poses[t]));
                    error.values.push_back((aligned.back().translation - sequence.ground_truth[t].translation).norm());
                }
                panel.curves.push_back(
                    {std::string(to_string(runs[m].mode)), opencv::plot_colour(m), opencv::positions_of(aligned), 2});
                errors.curves.push_back(std::move(error));
            }
            if (!drawn) continue;
            panels.push_back(std::move(panel));
            error_panels.push_back(std::move(errors));
        }
    }
    result.summary = summarise_demo(result.rows);
    result.trajectory_plot = config.out_dir / "demo_trajectories.png";
    cv::Mat plot;
    cv::vconcat(opencv::draw_trajectories(panels), opencv::draw_series(error_panels), plot);
    opencv::write_png(result.trajectory_plot, plot);
    if (!result.figure.empty() && !fs::exists(result.figure, ec))
        throw InvalidArgument("demo: the figure frame " + std::to_string(config.figure_frame) +
                              " is not a tracked frame of its sequence");
    result.data_kept = !folder.remove;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace mlpslam::vo
