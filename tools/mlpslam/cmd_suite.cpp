// mlpslam suite plan --suite FILE --data DIR --runs DIR [--binary PATH] [--kitti-raw-root DIR] [--repo DIR]
// mlpslam suite report --suite FILE --runs DIR --out REPORT.md [--figures DIR] [--json SUMMARY.json]
// The evidence suite (eval/suite.hpp): `plan` prints the simulation and run jobs still to do as
// shell lines, `report` reads every run's JSON, writes the Markdown report, a box plot per
// scenario and the summary JSON, prints the checks, and fails (status 1) when a purpose check
// fails or a run is missing.

#include "mlpslam/cli.hpp"

#include <mlpslam/error.hpp>
#include <mlpslam/eval/suite.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/kitti/sim_writer.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/opencv/box_plot.hpp>
#include <mlpslam/opencv/draw.hpp>
#include <mlpslam/sim/scenarios.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace mlpslam::cli {
namespace {

namespace fs = std::filesystem;

struct SuiteOptions {
    std::string suite, data, runs;
    std::string binary = "build/release/bin/mlpslam";
    std::string kitti_raw_root = "../shared/data/kitti_raw";
    std::string repo = ".";
    std::string out, figures, json;
};

/// The suite file, with every scenario name known to the simulator.
eval::SuiteSpec read_checked_suite(const std::string& path) {
    eval::SuiteSpec spec = eval::read_suite(path);
    for (const eval::SuiteEntry& e : spec.entries) {
        if (e.is_drive() || sim::parse_scenario(e.name)) continue;
        std::string names;
        for (std::string_view n : sim::kScenarioNames) (names += names.empty() ? "" : ", ") += n;
        throw DataError(spec.file, e.line, 2, "unknown scenario '" + e.name + "' (" + names + ")");
    }
    return spec;
}

/// A number of a run's JSON: NaN for null (nlohmann writes NaN so).
double number_or_nan(const nlohmann::json& j, const std::string& path, const char* key) {
    if (!j.contains(key) || j[key].is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!j[key].is_number()) throw DataError(path, 0, std::string("'") + key + "' is not a number");
    return j[key].get<double>();
}

/// One run's JSON, as `mlpslam run --json` printed it.
/// @throws DataError naming the file when it is not JSON, lacks a key, or is a run of another suite.
eval::SuiteRunResult read_run(const fs::path& file, const eval::SuiteEntry& e, std::uint64_t replicate,
                              const std::string& mode) {
    const std::string path = file.string();
    std::ifstream in = open_text_file(file, "run JSON");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& x) {
        throw DataError(path, 0, std::string("not valid JSON (a run cut short? run it again): ") + x.what());
    }
    if (!j.is_object()) throw DataError(path, 0, "expected the JSON object of `mlpslam run --json`");
    eval::SuiteRunResult r;
    r.name = e.name, r.replicate = replicate, r.mode = mode;
    if (j.contains("mode") && j["mode"] != mode)
        throw DataError(path, 0, "holds a run of mode " + json_text(j["mode"]) + ", expected \"" + mode + "\"");
    if (!j.contains("ate_rmse_m") || !j["ate_rmse_m"].is_number())
        throw DataError(path, 0, "has no number 'ate_rmse_m' (a run without ground truth?)");
    r.ate_rmse_m = j["ate_rmse_m"].get<double>();
    if (!j.contains("frames") || !j["frames"].is_number_unsigned()) throw DataError(path, 0, "has no count 'frames'");
    r.frames = j["frames"].get<std::size_t>();
    if (!e.is_drive() && r.frames != e.frames)
        throw DataError(path, 0, "is a run of " + std::to_string(r.frames) + " frames, the suite's scenario has " +
                                     std::to_string(e.frames) + " (a run of another suite? delete it)");
    if (!j.contains("failures") || !j["failures"].is_array()) throw DataError(path, 0, "has no array 'failures'");
    r.failures = j["failures"].size();
    if (j.contains("translation_unobservable_frames")) {
        if (!j["translation_unobservable_frames"].is_number_unsigned())
            throw DataError(path, 0, "'translation_unobservable_frames' is not a count");
        r.translation_unobservable_frames = j["translation_unobservable_frames"].get<std::size_t>();
    }
    if (j.contains("live_labels") && j["live_labels"].is_object()) {
        const nlohmann::json& labels = j["live_labels"];
        auto scored = [&](const char* key) -> std::optional<eval::SuiteLiveLabels> {
            if (!labels.contains(key)) return std::nullopt;
            const nlohmann::json& c = labels[key];
            if (!c.is_object()) throw DataError(path, 0, std::string("'live_labels.") + key + "' is not an object");
            eval::SuiteLiveLabels live;
            live.precision = number_or_nan(c, path, "precision");
            live.recall = number_or_nan(c, path, "recall");
            live.f1 = number_or_nan(c, path, "f1");
            if (c.contains("points") && c["points"].is_number_unsigned()) live.points = c["points"].get<std::size_t>();
            return live;
        };
        r.live = scored("candidates");
        r.observable = scored("observable");
        if (labels.contains("static_point_loss")) r.static_point_loss = number_or_nan(labels, path, "static_point_loss");
    }
    return r;
}

void run_plan(Context& context, const SuiteOptions& o) {
    const eval::SuiteSpec spec = read_checked_suite(o.suite);
    eval::SuitePlanPaths paths;
    paths.data = o.data, paths.runs = o.runs, paths.binary = o.binary;
    paths.kitti_raw_root = o.kitti_raw_root, paths.repo = o.repo;
    eval::SuitePlanState state;
    state.run_done = [](const eval::SuiteEntry& e, std::uint64_t rep, FilterMode mode, const fs::path& json) {
        std::error_code ec;
        if (!fs::is_regular_file(json, ec)) return false;
        try {
            (void)read_run(json, e, rep, std::string(to_string(mode)));
            return true;
        } catch (const DataError&) {
            return false;  // cut short or of another suite: run it again
        }
    };
    state.sequence = [](const eval::SuiteEntry& e, const fs::path& dir) {
        std::error_code ec;
        if (!fs::is_regular_file(dir / "poses" / "00.txt", ec)) return eval::SequenceState::Missing;
        const std::optional<sim::Scenario> scenario = sim::parse_scenario(e.name);
        const bool current = scenario && kitti::simulated_version(dir / "sequences" / "00") == sim::simulator_version(*scenario);
        return current ? eval::SequenceState::Current : eval::SequenceState::Stale;
    };
    const eval::SuitePlan plan = eval::plan_suite(spec, paths, state);
    context.out << plan.text();
    if (context.quiet) return;
    context.err << "mlpslam suite plan: " << plan.simulate.size() << " simulations and " << plan.run.size()
                << " runs to do (" << plan.runs_done << " of " << spec.run_count() << " runs complete)\n";
    if (plan.simulations_stale > 0)
        context.err << "mlpslam suite plan: " << plan.simulations_stale << " sequence(s) rendered by another version of their scenario's simulator "
                       "(sim::kScenarioVersions): rendered again, with all their runs\n";
    std::error_code ec;
    for (const eval::SuiteEntry& e : spec.entries)
        if (e.is_drive() && !fs::is_directory(fs::path(o.kitti_raw_root) / e.date_dir / e.name, ec))
            context.err << "mlpslam suite plan: warning: drive " << (fs::path(o.kitti_raw_root) / e.date_dir / e.name).string()
                        << " not found (--kitti-raw-root)\n";
}

/// `target` relative to the folder of `from_file`, with forward slashes (a Markdown link).
std::string link_from(const fs::path& from_file, const fs::path& target) {
    const fs::path base = fs::absolute(from_file).parent_path();
    const fs::path rel = fs::absolute(target).lexically_normal().lexically_relative(base.lexically_normal());
    return (rel.empty() ? target : rel).generic_string();
}

nlohmann::json summary_json(const eval::SuiteSpec& spec, const std::vector<eval::SuiteEntrySummary>& summaries,
                            const std::vector<eval::SuiteCheck>& checks, const std::vector<std::string>& missing) {
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json j{{"suite", spec.file}, {"runs_asked", spec.run_count()}, {"missing", missing}};
    j["entries"] = nlohmann::json::array();
    for (const eval::SuiteEntrySummary& s : summaries) {
        nlohmann::json e{{"name", s.entry->name},
                         {"kind", s.entry->is_drive() ? "drive" : "scenario"},
                         {"purpose", std::string(to_string(s.entry->purpose))},
                         {"replicates", s.entry->replicates},
                         {"modes", nlohmann::json::array()},
                         {"paired", nlohmann::json::array()}};
        if (s.entry->is_drive()) e["date_dir"] = s.entry->date_dir;
        else e["frames"] = s.entry->frames;
        for (const eval::SuiteModeSummary& m : s.modes) {
            nlohmann::json values = nlohmann::json::object();
            for (std::size_t i = 0; i < m.replicates.size(); ++i) values[std::to_string(m.replicates[i])] = num(m.ate_values[i]);
            e["modes"].push_back({{"mode", m.mode}, {"n", m.ate.n}, {"median", num(m.ate.median)}, {"q1", num(m.ate.q1)},
                                  {"q3", num(m.ate.q3)}, {"min", num(m.ate.min)}, {"max", num(m.ate.max)},
                                  {"ate_rmse_m", values}, {"live_f1_median", num(m.live_f1_median)},
                                  {"observable_precision_median", num(m.observable_precision_median)},
                                  {"observable_recall_median", num(m.observable_recall_median)},
                                  {"observable_f1_median", num(m.observable_f1_median)},
                                  {"static_point_loss_median", num(m.static_point_loss_median)},
                                  {"failures", m.failures},
                                  {"translation_unobservable_frames", m.translation_unobservable_frames}});
        }
        for (const eval::SuitePairedComparison& p : s.paired)
            e["paired"].push_back({{"mode", p.mode}, {"other", p.other}, {"paired", p.paired}, {"wins", p.wins},
                                   {"median_ratio", num(p.median_ratio)}});
        j["entries"].push_back(std::move(e));
    }
    j["checks"] = nlohmann::json::array();
    for (const eval::SuiteCheck& c : checks)
        j["checks"].push_back({{"entry", c.entry}, {"name", c.name}, {"kind", std::string(to_string(c.kind))},
                               {"passed", c.passed}, {"fatal", c.fatal()}, {"value", num(c.value)},
                               {"threshold", num(c.threshold)}, {"numbers", c.numbers}, {"sentence", c.sentence}});
    return j;
}

void run_report(Context& context, const SuiteOptions& o) {
    const eval::SuiteSpec spec = read_checked_suite(o.suite);
    check_output(o.out, "--out");
    if (!o.json.empty()) check_output(o.json, "--json");
    if (!o.figures.empty()) {
        std::error_code ec;
        fs::create_directories(o.figures, ec);
        if (ec) throw DataError(o.figures, 0, "--figures: cannot create the folder: " + ec.message());
    }
    std::vector<eval::SuiteRunResult> results;
    std::vector<std::string> missing;
    Progress progress(context, "suite report", spec.run_count());
    for (const eval::SuiteEntry& e : spec.entries)
        for (std::uint64_t rep : e.replicates)
            for (FilterMode mode : spec.modes) {
                const fs::path json = eval::suite_run_json(o.runs, e, rep, mode);
                std::error_code ec;
                if (!fs::exists(json, ec))
                    missing.push_back(e.name + " " + std::string(e.replicate_word()) + " " + std::to_string(rep) + " " +
                                      std::string(to_string(mode)) + ": " + json.string());
                else
                    results.push_back(read_run(json, e, rep, std::string(to_string(mode))));
                progress.update(results.size() + missing.size());
            }
    progress.finish();
    const auto summaries = eval::summarise_suite(spec, results);
    const auto checks = eval::check_suite(summaries);
    eval::SuiteReportOptions ro;
    ro.missing = missing;
    if (!o.figures.empty())
        for (const eval::SuiteEntrySummary& s : summaries) {
            opencv::BoxPanel panel;
            panel.title = s.entry->name + ": ATE per mode over " + std::to_string(s.entry->replicates.size()) + " " +
                          std::string(s.entry->replicate_word()) + "s";
            for (std::size_t k = 0; k < s.modes.size(); ++k)
                panel.boxes.push_back({s.modes[k].mode, opencv::plot_colour(k), s.modes[k].ate_values});
            const fs::path png = fs::path(o.figures) / ("suite_" + s.entry->name + ".png");
            opencv::write_png(png, opencv::draw_box_plots(std::span<const opencv::BoxPanel>(&panel, 1),
                                                          opencv::box_plot_width(panel.boxes.size())));
            ro.figures.emplace_back(s.entry->name, link_from(o.out, png));
        }
    const std::string report = eval::suite_report(spec, summaries, checks, ro);
    write_file_atomically(o.out, [&](std::ostream& out) { out << report; });
    if (!o.json.empty())
        write_file_atomically(o.json, [&](std::ostream& out) { out << json_text(summary_json(spec, summaries, checks, missing), 2) << '\n'; });
    context.out << eval::suite_check_table(checks);
    if (!context.quiet) context.err << "mlpslam suite report: wrote " << o.out << '\n';
    const auto failed = eval::failed_purposes(checks);
    if (failed.empty() && missing.empty()) return;
    std::string what;
    if (!failed.empty()) {
        what = std::to_string(failed.size()) + " purpose check" + (failed.size() == 1 ? "" : "s") + " failed:";
        for (std::size_t i = 0; i < failed.size(); ++i) what += (i ? ", " : " ") + failed[i]->entry + " " + failed[i]->name;
    }
    if (!missing.empty()) {
        what += (what.empty() ? "" : "; ") + std::to_string(missing.size()) + " of " + std::to_string(spec.run_count()) +
                " runs missing:";
        for (std::size_t i = 0; i < missing.size() && i < 10; ++i) what += "\n  " + missing[i];
        if (missing.size() > 10) what += "\n  ... (" + std::to_string(missing.size() - 10) + " more in the report)";
    }
    throw Error(what);
}

const Register suite_registration{"suite", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<SuiteOptions>();
    auto* cmd = app.add_subcommand("suite", "The evidence suite: plan its jobs, report and check its results");
    cmd->require_subcommand(1);
    auto* plan = cmd->add_subcommand("plan", "Print the simulation and run jobs still to do, one shell line each");
    plan->add_option("--suite", o->suite, "Suite file (data/suites/*.txt)")->required();
    plan->add_option("--data", o->data, "Folder of the simulated sequences and trajectories")->required();
    plan->add_option("--runs", o->runs, "Folder of the runs' JSON (RUNS/NAME/REPLICATE/MODE.json)")->required();
    plan->add_option("--binary", o->binary, "The mlpslam program the lines call")->capture_default_str();
    plan->add_option("--kitti-raw-root", o->kitti_raw_root, "Folder holding the drives' date folders")->capture_default_str();
    plan->add_option("--repo", o->repo, "Repository root (the suite's model and fit-on paths are relative to it)")
        ->capture_default_str();
    plan->callback([&context, o] { run_plan(context, *o); });
    auto* report = cmd->add_subcommand("report", "Summarise and check the runs; Markdown report, box plots, summary JSON");
    report->add_option("--suite", o->suite, "Suite file (data/suites/*.txt)")->required();
    report->add_option("--runs", o->runs, "Folder of the runs' JSON (RUNS/NAME/REPLICATE/MODE.json)")->required();
    report->add_option("--out", o->out, "Markdown report to write")->required();
    report->add_option("--figures", o->figures, "Folder for the box plots (suite_NAME.png), made when missing");
    report->add_option("--json", o->json, "Summary JSON to write (every median, paired comparison and check)");
    report->callback([&context, o] { run_report(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
