// mlpslam train --data CSV[,CSV...] [--data ...] --out MODEL [--preset paper|default] [--hidden 64,64] [--seed N]
//               [--scaling log1p|raw] [--epochs N] [--context-features LIST] [--curves CSV] [--json]
// Balanced 70/20/10 split of each source (seeded, eval::EvalProtocol), trains on the train parts,
// keeps the epoch with the lowest validation loss, reports metrics on the held-out test parts and
// writes the model and the curves. With
// --context-features the model is mlp+: it reads the three errors and those box-context inputs,
// and its weights file names them (the CSV needs the `track` column).

#include "mlpslam/cli.hpp"
#include "mlpslam/training_split.hpp"

#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/eval/filters.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/mlp/trainer.hpp>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#if __has_include(<unistd.h>)
#include <unistd.h>
#endif

namespace mlpslam::cli {
namespace {

struct TrainOptions {
    std::vector<std::string> data;  // one entry per --data: a source, its files comma-separated
    std::string out;
    std::string preset = "default";
    std::vector<std::size_t> hidden;
    std::uint64_t seed = 1;
    std::string scaling = "log1p";
    std::optional<std::size_t> epochs;
    std::string context_features;
    std::string curves;
    bool drop_ambiguous = false;
    std::optional<double> min_motion_px;
    bool json = false;
};


void train(Context& context, const TrainOptions& o) {
    // every option and output path before any work
    TrainerConfig cfg = TrainerConfig::preset(o.preset);
    if (!o.hidden.empty()) cfg.hidden = o.hidden;
    if (o.epochs) {
        if (*o.epochs == 0) throw InvalidArgument("--epochs must be at least 1");
        cfg.epochs = *o.epochs;
    }
    cfg.seed = o.seed;
    MlpFitConfig fit;
    fit.scaling = parse_feature_scaling(o.scaling);
    if (!o.context_features.empty()) fit.context = parse_box_context_features(o.context_features);
    {
        std::vector<std::size_t> widths{kErrorFeatureCount + fit.context.size()};
        widths.insert(widths.end(), cfg.hidden.begin(), cfg.hidden.end());
        widths.push_back(kMlpOutputs);
        try {
            MlpModel::check_widths(widths);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument(std::string("--hidden: ") + e.what());
        }
    }
    fit.trainer = cfg;
    fit.preset = o.preset;
    const std::string curves = o.curves.empty() ? o.out + ".curves.csv" : o.curves;
    check_output(o.out, "--out");
    check_output(curves, "--curves");
    if (std::filesystem::absolute(o.out) == std::filesystem::absolute(curves))
        throw InvalidArgument("--out and --curves name the same file");

    // each --data a source split on its own (comma-separated files pooled into one); training
    // and validation are the sources' parts one after the other, the test parts stay held out
    const std::vector<std::unique_ptr<eval::EvalData>> sources = load_training_sources(o.data);
    std::vector<const eval::EvalData*> fit_sources;
    std::size_t rows = 0;
    for (const auto& source : sources) {
        if (!fit.context.empty() && !source->has_box_context())
            throw DataError(source->data.source, 0, "no column named 'track': --context-features needs each row's box");
        fit_sources.push_back(source.get());
        rows += source->data.size();
    }
    const eval::ProtocolConfig protocol_config = training_split(o.drop_ambiguous, o.min_motion_px, o.seed);
    const eval::EvalProtocol protocol(fit_sources, nullptr, eval::TestPart::HeldOut, protocol_config);
    const eval::EvalParts parts = protocol.parts(0);
    const auto& filter = protocol_config.filter;
    struct {
        std::size_t train, validation, test;
    } const split{parts.train.size(), parts.validation.size(), parts.test.size()};

    MlpBatchClassifier classifier(fit);
    Progress progress(context, "train", cfg.epochs);
    classifier.set_on_epoch([&](const EpochRecord& e) { progress.update(e.epoch); });
    const auto t0 = std::chrono::steady_clock::now();
    Rng rng(o.seed);
    classifier.fit(parts.train.points, parts.train.labels, parts.validation.points, parts.validation.labels, rng);
    progress.finish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::vector<std::uint8_t> predicted(parts.test.size());
    classifier.classify(parts.test.points, predicted);
    const ConfusionMatrix cm = confusion_matrix(parts.test.labels, predicted);

    MlpModel model = classifier.model();
    std::ostringstream provenance;
    for (std::size_t k = 0; k < o.data.size(); ++k) provenance << (k ? " and " : "") << o.data[k];
    provenance << " (" << rows << " rows";
    if (filter.drop_ambiguous) provenance << ", ambiguous dropped";
    if (filter.min_motion_px) provenance << ", dynamic rows under " << *filter.min_motion_px << " px dropped";
    provenance << "); balanced split seed " << o.seed << " (train "
               << split.train << ", validation " << split.validation << ", test " << split.test
               << "); preset " << o.preset << ", scaling " << o.scaling << ", lr " << cfg.learning_rate << ", batch "
               << cfg.batch_size << ", best epoch " << classifier.best_epoch() << " of " << cfg.epochs;
    model.trained_on = provenance.str();

    // both files or neither: serialise both first, then write; if the second write fails, the
    // first file is removed again
    std::ostringstream model_text, curves_text;
    write_mlp(model_text, model);
    write_training_curves(curves_text, classifier.history());
    write_file_atomically(o.out, [&](std::ostream& out) { out << model_text.str(); });
    try {
        write_file_atomically(curves, [&](std::ostream& out) { out << curves_text.str(); });
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove(o.out, ec);
        throw;
    }

    if (o.json) {
        print_json(context, {{"model", o.out},
                             {"curves", curves},
                             {"shape", model.shape_string()},
                             {"inputs", model.input_names()},
                             {"preset", o.preset},
                             {"scaling", o.scaling},
                             {"seed", o.seed},
                             {"epochs", cfg.epochs},
                             {"best_epoch", classifier.best_epoch()},
                             {"best_val_loss", classifier.best_val_loss()},
                             {"train_seconds", seconds},
                             {"train", split.train},
                             {"validation", split.validation},
                             {"test", split.test},
                             {"test_accuracy", cm.accuracy()},
                             {"test_precision", cm.precision()},
                             {"test_recall", cm.recall()},
                             {"test_f1", cm.f1()},
                             {"confusion", {{"tp", cm.true_positive}, {"fp", cm.false_positive},
                                            {"tn", cm.true_negative}, {"fn", cm.false_negative}}}});
        return;
    }
    std::string inputs;
    for (const auto& n : model.input_names()) inputs += (inputs.empty() ? "" : ",") + n;
    context.out << std::fixed << std::setprecision(2) << "trained " << model.shape_string() << " on " << inputs << " ("
                << o.preset << " preset, " << o.scaling << ") on " << split.train << " points in " << seconds
                << " s; best epoch " << classifier.best_epoch() << " of " << cfg.epochs << '\n'
                << "test (" << split.test << " points): accuracy " << 100 * cm.accuracy() << " %, precision "
                << 100 * cm.precision() << " %, recall " << 100 * cm.recall() << " %, F1 " << 100 * cm.f1() << " %\n"
                << "model: " << o.out << "\ncurves: " << curves << '\n';
}

const Register train_command{"train", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<TrainOptions>();
    auto* cmd = app.add_subcommand("train", "Train the MLP classifier on a labelled CSV (balanced 70/20/10 split)");
    cmd->add_option("--data", o->data,
                    "Labelled CSV (u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D[,...]); comma-separated CSVs are pooled "
                    "into one source; repeat for more sources, each split on its own (only their training and "
                    "validation parts are trained on)")
        ->required()
        ->allow_extra_args(false);
    cmd->add_option("--out", o->out, "Weights file to write")->required();
    cmd->add_option("--preset", o->preset, "Training preset")->check(CLI::IsMember({"paper", "default"}))->capture_default_str();
    cmd->add_option("--hidden", o->hidden,
                    "Hidden layer widths, e.g. 64,64 (default: the preset's 64,64; each at most " +
                        std::to_string(limits::kMaxMlpLayerWidth) + ", at most " +
                        std::to_string(limits::kMaxMlpLayers - 1) + " layers)")
        ->delimiter(',');
    cmd->add_option("--seed", o->seed, "Seed of the split, the initialisation and the shuffling")->capture_default_str();
    cmd->add_option("--scaling", o->scaling, "Feature transform before the z-score (log1p on e_I and e_Re, or raw)")
        ->check(CLI::IsMember({"log1p", "raw"}))
        ->capture_default_str();
    cmd->add_option("--epochs", o->epochs, "Override the preset's epoch count (at least 1)");
    cmd->add_option("--context-features", o->context_features,
                    "Train mlp+: these box-context inputs after the errors, e.g. depth_z,depth_robust_z,box_u,box_v "
                    "(needs the CSV's track column)");
    cmd->add_option("--curves", o->curves, "Per-epoch CSV (epoch,lr,train_loss,val_loss,val_accuracy); default MODEL.curves.csv");
    cmd->add_flag("--drop-ambiguous", o->drop_ambiguous, "Leave out rows whose label is ambiguous (column 'ambiguous')");
    cmd->add_option("--min-motion-px", o->min_motion_px,
                    "Leave out dynamic rows whose own motion moves them less than this (column 'motion_px')")
        ->check(finite_non_negative());
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { train(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
