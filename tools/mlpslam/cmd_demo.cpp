// mlpslam demo [--out-dir DIR] [--frames N] [--seeds N] [--keep] [--data-dir DIR] [--model MODEL] [--json]
// The whole system on data it makes itself (vo/demo.hpp): simulates two scenarios of the evidence
// suite (jam: movers hurt; depot: dropping every box hurts) at three seeds each, runs the VO with
// the filters none, oracle, boxdrop and full (the shipped default model), and prints the ATE and
// the live classification score per run, the median and range per scenario and mode over the
// seeds, and the paths of the trajectory plot and the labelled frame it wrote.

#include "mlpslam/cli.hpp"
#include "mlpslam/default_model.hpp"

#include <mlpslam/error.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/pipeline/modes.hpp>
#include <mlpslam/vo/demo.hpp>
#ifdef MLPSLAM_HAVE_CERES
#include <mlpslam/ceres/local_ba.hpp>
#endif

#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>

namespace mlpslam::cli {
namespace {

struct DemoOptions {
    std::string out_dir = "mlpslam-demo";
    std::string data_dir;
    std::string model;
    std::size_t frames = 100;
    std::size_t seeds = 3;
    int features = 2000;
    int threads = 2;
    bool keep = false;
    bool json = false;
};

nlohmann::json confusion_json(const ConfusionMatrix& c) {
    return {{"points", c.total()},         {"accuracy", c.accuracy()}, {"f1", c.f1()},
            {"precision", c.precision()},  {"recall", c.recall()},     {"tp", c.true_positive},
            {"fp", c.false_positive},      {"tn", c.true_negative},    {"fn", c.false_negative}};
}

std::string percent(double v) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(1) << 100.0 * v;
    return s.str();
}

void demo(Context& context, const DemoOptions& o) {
    if (o.frames < 10 || o.frames > 10000) throw InvalidArgument("--frames must be in [10, 10000]");
    if (o.seeds < 1 || o.seeds > 100) throw InvalidArgument("--seeds must be in [1, 100]");
    vo::DemoConfig config;
    for (auto& s : config.sequences) {
        s.frames = o.frames;
        s.seeds.clear();
        for (std::uint64_t k = 1; k <= o.seeds; ++k) s.seeds.push_back(k);
    }
    config.model = o.model.empty() ? default_model() : load_mlp(o.model);
    config.features = o.features;
    config.threads = o.threads;
    config.out_dir = o.out_dir;
    config.data_dir = o.data_dir;
    config.keep_data = o.keep || !o.data_dir.empty();
    std::unique_ptr<Progress> progress;
    std::string stage;
    config.progress = [&](const std::string& s, std::size_t done, std::size_t total) {
        if (s != stage) {
            if (progress) progress->finish();
            stage = s;
            progress = std::make_unique<Progress>(context, "demo: " + s, total);
        }
        progress->update(done);
    };
#ifdef MLPSLAM_HAVE_CERES
    const vo::DemoResult r = vo::run_demo<CeresLocalBundleAdjuster>(config);
#else
    const vo::DemoResult r = vo::run_demo(config);
#endif
    if (progress) progress->finish();
    const std::string model_name = o.model.empty() ? std::string(kDefaultModelName) : o.model;

    if (o.json) {
        nlohmann::json rows = nlohmann::json::array();
        for (const auto& row : r.rows) {
            nlohmann::json j{{"sequence", row.sequence},          {"scenario", row.scenario},
                             {"seed", row.seed},                  {"mode", std::string(to_string(row.mode))},
                             {"frames", row.frames},              {"ate_rmse_m", row.ate_rmse_m},
                             {"rpe_trans_m", row.rpe_translation_m}, {"failures", row.failures},
                             {"mean_fine_inliers", row.mean_fine_inliers}, {"median_total_ms", row.median_total_ms}};
            if (row.score)
                j["live_labels"] = {{"in_box", confusion_json(row.score->in_box)},
                                    {"candidates", confusion_json(row.score->candidates)},
                                    {"observable", confusion_json(row.score->observable)},
                                    {"ambiguous_left_out", row.score->ambiguous}};
            rows.push_back(std::move(j));
        }
        nlohmann::json summary = nlohmann::json::array();
        for (const auto& s : r.summary)
            summary.push_back({{"scenario", s.scenario},
                               {"mode", std::string(to_string(s.mode))},
                               {"runs", s.runs},
                               {"median_ate_m", s.median_ate_m},
                               {"min_ate_m", s.min_ate_m},
                               {"max_ate_m", s.max_ate_m},
                               {"median_candidate_f1", s.median_candidate_f1 ? nlohmann::json(*s.median_candidate_f1)
                                                                             : nlohmann::json(nullptr)}});
        print_json(context, {{"runs", rows},
                             {"summary", summary},
                             {"model", model_name},
                             {"trajectory_plot", r.trajectory_plot.string()},
                             {"figure", r.figure.string()},
                             {"data_dir", r.data_kept ? nlohmann::json(r.data_dir.string()) : nlohmann::json(nullptr)},
                             {"seconds", r.seconds}});
        return;
    }
    auto& out = context.out;
#ifdef MLPSLAM_HAVE_CERES
    constexpr const char* tracker = "stereo VO with a local map and Ceres local BA";
#else
    constexpr const char* tracker = "stereo VO with a local map (no local BA: built without Ceres)";
#endif
    out << "mlpslam demo: " << tracker << " on two simulated scenarios at " << o.seeds << " seed(s) each (" << o.frames
        << " frames per sequence), the filters in the loop; `full` uses " << model_name << ".\n"
        << "ATE after SE(3) alignment; live labels scored against the simulator's exact 3-D boxes "
           "(in-box: every labelled point in a box; classified: the points the MLP judged).\n\n";
    out << "| sequence | mode | ATE m | RPE m/frame | failed frames | live in-box acc. % | classified: points, acc. %, F1 % |\n";
    out << "|---|---|---|---|---|---|---|\n";
    for (const auto& row : r.rows) {
        std::ostringstream line;
        line << std::fixed << "| " << row.sequence << " | " << to_string(row.mode) << " | " << std::setprecision(3)
             << row.ate_rmse_m << " | " << std::setprecision(4) << row.rpe_translation_m << " | " << row.failures
             << " | ";
        if (row.score && row.score->in_box.total() > 0) line << percent(row.score->in_box.accuracy());
        else line << '-';
        line << " | ";
        if (row.score && row.score->candidates.total() > 0 && uses_classifier(row.mode))
            line << row.score->candidates.total() << ", " << percent(row.score->candidates.accuracy()) << ", "
                 << percent(row.score->candidates.f1());
        else line << '-';
        line << " |\n";
        out << line.str();
    }
    out << "\nOver the seeds (one run is not a result: compare medians, and a gap inside the ranges is no gap):\n\n"
        << "| scenario | mode | runs | median ATE m | min-max m | live F1 % (median) |\n|---|---|---|---|---|---|\n";
    for (const auto& s : r.summary) {
        std::ostringstream line;
        line << std::fixed << std::setprecision(3) << "| " << s.scenario << " | " << to_string(s.mode) << " | " << s.runs
             << " | " << s.median_ate_m << " | " << s.min_ate_m << "-" << s.max_ate_m << " | "
             << (s.median_candidate_f1 ? percent(*s.median_candidate_f1) : std::string("-")) << " |\n";
        out << line.str();
    }
    out << "\ntrajectory plot: " << r.trajectory_plot.string() << '\n';
    if (!r.figure.empty()) out << "labelled frame (static blue, dynamic yellow): " << r.figure.string() << '\n';
    if (r.data_kept) out << "simulated sequences: " << r.data_dir.string() << '\n';
    out << std::fixed << std::setprecision(1) << "took " << r.seconds << " s\n";
}

const Register demo_command{"demo", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<DemoOptions>();
    auto* cmd = app.add_subcommand(
        "demo", "Simulate a jam and a depot street at 3 seeds, run none, oracle, boxdrop and full, print ATE medians and live scores");
    cmd->add_option("--out-dir", o->out_dir, "Folder for the trajectory plot and the labelled frame (created)")
        ->capture_default_str();
    cmd->add_option("--frames", o->frames, "Frames per simulated sequence (10 Hz)")->capture_default_str();
    cmd->add_option("--seeds", o->seeds, "Seeds per scenario (1..N)")->capture_default_str();
    cmd->add_option("--features", o->features, "ORB features per image")->check(CLI::Range(100, 100000))->capture_default_str();
    cmd->add_option("--threads", o->threads,
                    "2: right image and local BA on threads of their own, as live (runs vary a little); 1: the same "
                    "numbers every time")
        ->check(CLI::Range(1, 2))
        ->capture_default_str();
    cmd->add_option("--model", o->model, std::string("MLP weights for full (default: the shipped ") + kDefaultModelName + ")");
    cmd->add_flag("--keep", o->keep, "Keep the simulated sequences (their folder is printed)");
    cmd->add_option("--data-dir", o->data_dir,
                    "Simulate into this folder and keep it (default: a temporary folder, removed afterwards)");
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { demo(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
