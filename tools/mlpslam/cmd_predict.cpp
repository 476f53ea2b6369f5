// mlpslam predict --model MODEL --data CSV [--out CSV] [--backend B] [--json]
// Classifies every row of a labelled CSV with a trained MLP (the inputs its weights file names:
// the three errors, and for an mlp+ model its box-context features) and reports the metrics
// against the labels; optionally writes the per-row predictions (row, line, label, predicted,
// p_dynamic) atomically. A model whose inputs the CSV cannot provide is refused before any work.

#include "mlpslam/cli.hpp"

#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/io.hpp>

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>

namespace mlpslam::cli {
namespace {

struct PredictOptions {
    std::string model;
    std::string data;
    std::string out;
    std::string backend = "auto";
    bool json = false;
};

void predict(Context& context, const PredictOptions& o) {
    if (!o.out.empty()) {
        const std::filesystem::path p(o.out);
        std::error_code ec;
        if (!std::filesystem::is_directory(p.has_parent_path() ? p.parent_path() : std::filesystem::path("."), ec))
            throw DataError(o.out, 0, "--out: folder does not exist");
    }
    const MlpBackend backend = parse_mlp_backend(o.backend);
    if (!mlp_backend_available(backend))
        throw InvalidArgument("--backend " + o.backend + ": not supported by this CPU or build");
    std::optional<MlpBatchClassifier> classifier;
    try {
        classifier.emplace(load_mlp(o.model), backend);
    } catch (const InvalidArgument& e) {  // an input mlpslam cannot build from a batch
        throw DataError(o.model, 0, e.what());
    }
    const LabelledDataset ds = read_labelled_csv(o.data);
    const PointBatch batch = make_point_batch(ds);
    try {
        classifier->inputs().require(batch);
    } catch (const InvalidArgument& e) {
        throw DataError(o.data, 0, e.what());
    }
    const auto truth = ds.labels();
    std::vector<std::uint8_t> predicted(ds.size());
    std::vector<float> p_dynamic(ds.size());
    classifier->classify_and_score(batch, predicted, p_dynamic);
    const ConfusionMatrix cm = confusion_matrix(truth, predicted);
    const auto roc = roc_curve(truth, p_dynamic);
    const double auc = roc_auc(roc);
    const MlpModel& model = classifier->model();

    if (!o.out.empty())
        write_file_atomically(o.out, [&](std::ostream& out) {
            out << "row,line,label,predicted,p_dynamic\n";
            char buf[96];
            for (std::size_t i = 0; i < ds.size(); ++i) {
                std::snprintf(buf, sizeof buf, "%zu,%zu,%d,%d,%.9g\n", i, ds.line_of(i), truth[i], predicted[i],
                              static_cast<double>(p_dynamic[i]));
                out << buf;
            }
        });
    if (o.json) {
        nlohmann::json j{{"model", o.model},
                         {"data", o.data},
                         {"shape", model.shape_string()},
                         {"inputs", model.input_names()},
                         {"backend", std::string(to_string(classifier->backend()))},
                         {"trained_on", model.trained_on},
                         {"rows", ds.size()},
                         {"accuracy", cm.accuracy()},
                         {"precision", cm.precision()},
                         {"recall", cm.recall()},
                         {"f1", cm.f1()},
                         {"roc_auc", auc},
                         {"confusion", {{"tp", cm.true_positive}, {"fp", cm.false_positive},
                                        {"tn", cm.true_negative}, {"fn", cm.false_negative}}}};
        if (!o.out.empty()) j["predictions"] = o.out;
        print_json(context, j);
        return;
    }
    context.out << std::fixed << std::setprecision(2) << o.data << ": " << ds.size() << " rows, model "
                << model.shape_string() << " (" << to_string(classifier->backend()) << ")\n"
                << "accuracy " << 100 * cm.accuracy() << " %, precision " << 100 * cm.precision() << " %, recall "
                << 100 * cm.recall() << " %, F1 " << 100 * cm.f1() << " %, ROC AUC " << std::setprecision(4) << auc
                << "\nconfusion: tp " << cm.true_positive << ", fp " << cm.false_positive << ", tn " << cm.true_negative
                << ", fn " << cm.false_negative << '\n';
    if (!o.out.empty()) context.out << "predictions: " << o.out << '\n';
}

const Register predict_command{"predict", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<PredictOptions>();
    auto* cmd = app.add_subcommand("predict", "Classify a labelled CSV with a trained MLP and report the metrics");
    cmd->add_option("--model", o->model, "Weights file (mlpslam-mlp 1, 2 or 3)")->required();
    cmd->add_option("--data", o->data, "Labelled CSV (with a track column for an mlp+ model)")->required();
    cmd->add_option("--out", o->out, "Per-row predictions CSV to write (row,line,label,predicted,p_dynamic)");
    cmd->add_option("--backend", o->backend, "Inference kernel")
        ->check(CLI::IsMember({"auto", "scalar", "avx2", "avx512"}))
        ->capture_default_str();
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { predict(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
