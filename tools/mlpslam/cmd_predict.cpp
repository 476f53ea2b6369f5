// mlpslam predict --model MODEL --data CSV [--out CSV] [--backend B] [--json]
// Classifies every row of a labelled CSV and reports the metrics against its labels; optionally
// writes the per-row predictions (row, line, label, predicted, p_dynamic) atomically.

#include "mlpslam/cli.hpp"

#include <mlpslam/atomic_file.hpp>
#include <mlpslam/dataset.hpp>
#include <mlpslam/metrics.hpp>
#include <mlpslam/mlp.hpp>
#include <mlpslam/mlp_io.hpp>

#include <cstdio>
#include <iomanip>
#include <memory>
#include <numeric>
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
    MlpClassifier classifier(load_mlp(o.model), parse_mlp_backend(o.backend));
    const LabelledDataset ds = read_labelled_csv(o.data);
    std::vector<std::size_t> all(ds.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    FeatureBatch x;
    ds.error_features(all, x);
    const auto truth = ds.labels();
    std::vector<std::uint8_t> predicted(ds.size());
    std::vector<float> p_dynamic(ds.size());
    classifier.classify_and_score(x, predicted, p_dynamic);
    const ConfusionMatrix cm = confusion_matrix(truth, predicted);
    const auto roc = roc_curve(truth, p_dynamic);
    const double auc = roc_auc(roc);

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
                         {"shape", classifier.model().shape_string()},
                         {"backend", std::string(to_string(classifier.backend()))},
                         {"trained_on", classifier.model().trained_on},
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
                << classifier.model().shape_string() << " (" << to_string(classifier.backend()) << ")\n"
                << "accuracy " << 100 * cm.accuracy() << " %, precision " << 100 * cm.precision() << " %, recall "
                << 100 * cm.recall() << " %, F1 " << 100 * cm.f1() << " %, ROC AUC " << std::setprecision(4) << auc
                << "\nconfusion: tp " << cm.true_positive << ", fp " << cm.false_positive << ", tn " << cm.true_negative
                << ", fn " << cm.false_negative << '\n';
    if (!o.out.empty()) context.out << "predictions: " << o.out << '\n';
}

const Register predict_command{"predict", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<PredictOptions>();
    auto* cmd = app.add_subcommand("predict", "Classify a labelled CSV with a trained MLP and report the metrics");
    cmd->add_option("--model", o->model, "Weights file (mlpslam-mlp 1)")->required();
    cmd->add_option("--data", o->data, "Labelled CSV")->required();
    cmd->add_option("--out", o->out, "Per-row predictions CSV to write (row,line,label,predicted,p_dynamic)");
    cmd->add_option("--backend", o->backend, "Inference kernel")
        ->check(CLI::IsMember({"auto", "scalar", "avx2", "avx512"}))
        ->capture_default_str();
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { predict(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
