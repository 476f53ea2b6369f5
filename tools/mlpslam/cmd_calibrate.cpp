// mlpslam calibrate --model MODEL --data CSV[,CSV...] [--data ...] --out MODEL2 [--threshold P]
//                   [--seed N] [--drop-ambiguous] [--min-motion-px X] [--bins N] [--report JSON] [--json]
// Temperature scaling of a trained MLP (mlp/calibration.hpp): the same split `mlpslam train`
// makes (eval::EvalProtocol over the same sources, filters and seed: give the flags the model was
// trained with), T fitted on its validation part, the calibration (NLL, ECE, Brier, reliability
// bins) before and after on the validation and the held-out test parts, and the model written
// atomically with its operating point (temperature, and --threshold or the model's threshold).
// A command of its own rather than an option of train: it calibrates any trained model, the
// shipped default included, without training it again.

#include "mlpslam/cli.hpp"
#include "mlpslam/training_split.hpp"

#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/eval/data.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/calibration.hpp>
#include <mlpslam/mlp/io.hpp>

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam::cli {
namespace {

// What calibrate appends to the model's trained_on (after "; ").
constexpr std::string_view kCalibrationNote = "; temperature fitted on the validation part";

struct CalibrateOptions {
    std::string model, out, report;
    std::vector<std::string> data;  // one entry per --data: a source, its files comma-separated
    std::optional<float> threshold;
    std::uint64_t seed = 1;
    bool drop_ambiguous = false;
    std::optional<double> min_motion_px;
    std::size_t bins = 10;
    bool json = false;
};

nlohmann::json to_json(const CalibrationStats& s) {
    nlohmann::json bins = nlohmann::json::array();
    for (const auto& b : s.bins)
        bins.push_back({{"lower", b.lower},
                        {"upper", b.upper},
                        {"count", b.count},
                        {"mean_predicted", b.count ? nlohmann::json(b.mean_predicted) : nlohmann::json()},
                        {"observed_dynamic", b.count ? nlohmann::json(b.observed_dynamic) : nlohmann::json()}});
    return {{"temperature", s.temperature}, {"count", s.count}, {"dynamic", s.dynamic}, {"nll", s.nll},
            {"ece", s.ece},                 {"mce", s.mce},     {"brier", s.brier},     {"bins", bins}};
}

nlohmann::json to_json(const ConfusionMatrix& cm) {
    return {{"accuracy", cm.accuracy()},   {"precision", cm.precision()}, {"recall", cm.recall()},
            {"f1", cm.f1()},               {"tp", cm.true_positive},      {"fp", cm.false_positive},
            {"tn", cm.true_negative},      {"fn", cm.false_negative}};
}

// One part (validation or test) before and after: its calibration and its decisions.
struct PartReport {
    CalibrationStats before, after;
    ConfusionMatrix decisions_before, decisions_after;
};

PartReport report_part(const eval::EvalPart& part, MlpBatchClassifier& uncalibrated, MlpBatchClassifier& calibrated,
                       std::size_t bins) {
    std::vector<float> logits(2 * part.size());
    uncalibrated.logits(part.points, logits);
    std::vector<std::uint8_t> predicted(part.size());
    PartReport r;
    r.before = calibration_stats(logits, part.labels, uncalibrated.model().softmax_temperature(), bins);
    r.after = calibration_stats(logits, part.labels, calibrated.model().softmax_temperature(), bins);
    uncalibrated.classify(part.points, predicted);
    r.decisions_before = confusion_matrix(part.labels, predicted);
    calibrated.classify(part.points, predicted);
    r.decisions_after = confusion_matrix(part.labels, predicted);
    return r;
}

void calibrate(Context& context, const CalibrateOptions& o) {
    // every option and output path before any work
    if (o.threshold && !(*o.threshold > 0.0f && *o.threshold < 1.0f))
        throw InvalidArgument("--threshold must be in (0, 1), got " + std::to_string(*o.threshold));
    if (o.bins == 0 || o.bins > 1000) throw InvalidArgument("--bins must be in 1..1000");
    check_output(o.out, "--out");
    if (!o.report.empty()) {
        check_output(o.report, "--report");
        if (std::filesystem::weakly_canonical(o.out) == std::filesystem::weakly_canonical(o.report))
            throw InvalidArgument("--out and --report name the same file");
    }
    // "before" is the model as given (T = 1 unless it was calibrated already); the fit reads its
    // raw logits, so calibrating a calibrated model again replaces its temperature
    std::optional<MlpBatchClassifier> uncalibrated;
    const MlpModel model = load_mlp(o.model);
    try {
        uncalibrated.emplace(model);
    } catch (const InvalidArgument& e) {  // an input mlpslam cannot build from a batch
        throw DataError(o.model, 0, e.what());
    }

    // the split of `mlpslam train`: each --data a source split on its own, the same filters and seed
    const std::vector<std::unique_ptr<eval::EvalData>> sources = load_training_sources(o.data);
    std::vector<const eval::EvalData*> fit_sources;
    for (const auto& source : sources) {
        try {
            uncalibrated->inputs().require(source->points);
        } catch (const InvalidArgument& e) {
            throw DataError(source->data.source, 0, e.what());
        }
        fit_sources.push_back(source.get());
    }
    const eval::ProtocolConfig protocol_config = training_split(o.drop_ambiguous, o.min_motion_px, o.seed);
    const eval::EvalProtocol protocol(fit_sources, nullptr, eval::TestPart::HeldOut, protocol_config);
    const eval::EvalParts parts = protocol.parts(0);

    std::vector<float> logits(2 * parts.validation.size());
    uncalibrated->logits(parts.validation.points, logits);
    const TemperatureFit fit = fit_temperature(logits, parts.validation.labels);
    MlpModel calibrated_model = with_operating_point(model, fit.temperature, o.threshold);
    {
        std::string trained_on = calibrated_model.trained_on;  // without an earlier calibration's note
        if (const auto at = trained_on.find(kCalibrationNote); at != std::string::npos) trained_on.resize(at);
        if (trained_on.starts_with(kCalibrationNote.substr(2))) trained_on.clear();
        std::ostringstream provenance;
        provenance << trained_on << (trained_on.empty() ? "" : "; ")
                   << kCalibrationNote.substr(2) << " of split seed " << o.seed << " ("
                   << parts.validation.size() << " rows)";
        calibrated_model.trained_on = provenance.str();
    }
    MlpBatchClassifier calibrated(calibrated_model);
    const PartReport validation = report_part(parts.validation, *uncalibrated, calibrated, o.bins);
    const PartReport test = report_part(parts.test, *uncalibrated, calibrated, o.bins);

    const float temperature = calibrated_model.softmax_temperature(), threshold = calibrated_model.decision_threshold();
    nlohmann::json j{{"model", o.model},
                     {"out", o.out},
                     {"data", o.data},
                     {"seed", o.seed},
                     {"drop_ambiguous", o.drop_ambiguous},
                     {"min_motion_px", o.min_motion_px ? nlohmann::json(*o.min_motion_px) : nlohmann::json()},
                     {"shape", calibrated_model.shape_string()},
                     {"temperature", temperature},
                     {"temperature_at_bound", fit.at_bound},
                     {"threshold", threshold}};
    for (const auto& [name, part] : {std::pair<const char*, const PartReport*>{"validation", &validation},
                                     std::pair<const char*, const PartReport*>{"test", &test}})
        j[name] = {{"before", to_json(part->before)},
                   {"after", to_json(part->after)},
                   {"decisions_before", to_json(part->decisions_before)},
                   {"decisions_after", to_json(part->decisions_after)}};

    // the report first, then the model, each atomically: a failed write leaves the file that was
    // there (--out may be --model itself), and nothing the user had is ever removed
    if (!o.report.empty())
        write_file_atomically(o.report, [&](std::ostream& out) { out << json_text(j, 1) << '\n'; });
    std::ostringstream model_text;
    write_mlp(model_text, calibrated_model);
    write_file_atomically(o.out, [&](std::ostream& out) { out << model_text.str(); });

    if (o.json) {
        print_json(context, j);
        return;
    }
    auto& out = context.out;
    out << "calibrated " << calibrated_model.shape_string() << " on the validation part of split seed " << o.seed << " ("
        << parts.validation.size() << " points): temperature " << std::setprecision(4) << temperature
        << (fit.at_bound ? " (at a bound of the search: the logits carry little information)" : "") << ", threshold "
        << threshold << '\n'
        << "part        points  T       NLL     ECE     Brier   accuracy  F1\n";
    for (const auto& [name, part] : {std::pair<const char*, const PartReport*>{"validation", &validation},
                                     std::pair<const char*, const PartReport*>{"test", &test}})
        for (bool after : {false, true}) {
            const CalibrationStats& s = after ? part->after : part->before;
            const ConfusionMatrix& cm = after ? part->decisions_after : part->decisions_before;
            out << std::left << std::setw(12) << name << std::right << std::setw(6) << s.count << "  " << std::fixed
                << std::setprecision(3) << std::setw(6) << s.temperature << "  " << std::setprecision(4) << s.nll << "  "
                << s.ece << "  " << s.brier << "  " << std::setprecision(2) << std::setw(6) << 100 * cm.accuracy()
                << " %  " << std::setw(6) << 100 * cm.f1() << " %\n"
                << std::defaultfloat;
        }
    out << "model: " << o.out << '\n';
    if (!o.report.empty()) out << "report: " << o.report << '\n';
}

const Register calibrate_command{"calibrate", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<CalibrateOptions>();
    auto* cmd = app.add_subcommand(
        "calibrate", "Fit the MLP's softmax temperature on the validation part of train's split and store it in the model");
    cmd->add_option("--model", o->model, "Trained weights file")->required();
    cmd->add_option("--data", o->data,
                    "The labelled CSVs the model was trained on, as given to train: comma-separated CSVs pooled "
                    "into one source; repeat for more sources, each split on its own")
        ->required()
        ->allow_extra_args(false);
    cmd->add_option("--out", o->out, "Calibrated weights file to write (may be --model)")->required();
    cmd->add_option("--threshold", o->threshold,
                    "Decision threshold on the calibrated p(dynamic), in (0, 1) (default: the model's, 0.5)")
        ->check(finite_positive());
    cmd->add_option("--seed", o->seed, "Seed of the split (train's --seed)")->capture_default_str();
    cmd->add_flag("--drop-ambiguous", o->drop_ambiguous, "As train: leave out rows whose label is ambiguous");
    cmd->add_option("--min-motion-px", o->min_motion_px, "As train: leave out dynamic rows that move less than this")
        ->check(finite_non_negative());
    cmd->add_option("--bins", o->bins, "Equal-width bins of p(dynamic) of the reliability diagram")->capture_default_str();
    cmd->add_option("--report", o->report, "JSON to write: T, NLL, ECE, Brier and the reliability bins before and after");
    cmd->add_flag("--json", o->json, "Print that JSON as one line");
    cmd->callback([&context, o] { calibrate(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
