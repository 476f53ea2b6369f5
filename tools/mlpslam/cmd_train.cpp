// mlpslam train --data CSV --out MODEL [--preset paper|default] [--hidden 64,64] [--seed N]
//               [--scaling log1p|raw] [--epochs N] [--curves CSV] [--json]
// Balanced 70/20/10 split of the labelled CSV (seeded), trains on the train part, keeps the epoch
// with the lowest validation loss, reports test metrics and writes the model and the curves.

#include "mlpslam/cli.hpp"

#include <mlpslam/dataset.hpp>
#include <mlpslam/metrics.hpp>
#include <mlpslam/mlp.hpp>
#include <mlpslam/mlp_io.hpp>
#include <mlpslam/trainer.hpp>

#include <chrono>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

namespace mlpslam::cli {
namespace {

struct TrainOptions {
    std::string data;
    std::string out;
    std::string preset = "default";
    std::vector<std::size_t> hidden;
    std::uint64_t seed = 1;
    std::string scaling = "log1p";
    std::size_t epochs = 0;
    std::string curves;
    bool json = false;
};

void train(Context& context, const TrainOptions& o) {
    TrainerConfig cfg = TrainerConfig::preset(o.preset);
    if (!o.hidden.empty()) cfg.hidden = o.hidden;
    if (o.epochs > 0) cfg.epochs = o.epochs;
    cfg.seed = o.seed;
    const bool raw = parse_feature_scaling(o.scaling) == FeatureScaling::Raw;

    const LabelledDataset ds = read_labelled_csv(o.data);
    const auto labels = ds.labels();
    const DatasetSplit split = balanced_split(labels, o.seed);
    if (split.train.empty() || split.validation.empty() || split.test.empty())
        throw DataError(o.data, 0, "too few rows of the smaller class for a 70/20/10 balanced split");
    FeatureBatch x_train, x_val, x_test;
    ds.error_features(split.train, x_train);
    ds.error_features(split.validation, x_val);
    ds.error_features(split.test, x_test);
    auto pick = [&](const std::vector<std::size_t>& idx) {
        std::vector<std::uint8_t> y(idx.size());
        for (std::size_t i = 0; i < idx.size(); ++i) y[i] = labels[idx[i]];
        return y;
    };
    const auto y_train = pick(split.train), y_val = pick(split.validation), y_test = pick(split.test);

    Progress progress(context, "train", cfg.epochs);
    const auto t0 = std::chrono::steady_clock::now();
    TrainingResult r = train_mlp(x_train, y_train, x_val, y_val, FeatureNormalizer::error_feature_scaling(raw), cfg,
                                 [&](const EpochRecord& e) { progress.update(e.epoch); });
    progress.finish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::ostringstream provenance;
    provenance << o.data << " (" << ds.size() << " rows); balanced split seed " << o.seed << " (train "
               << split.train.size() << ", validation " << split.validation.size() << ", test " << split.test.size()
               << "); preset " << o.preset << ", scaling " << o.scaling << ", lr " << cfg.learning_rate << ", batch "
               << cfg.batch_size << ", best epoch " << r.best_epoch << " of " << cfg.epochs;
    r.model.trained_on = provenance.str();

    MlpClassifier classifier(r.model);
    std::vector<std::uint8_t> predicted(y_test.size());
    classifier.classify(x_test, predicted);
    const ConfusionMatrix cm = confusion_matrix(y_test, predicted);

    save_mlp(o.out, r.model);
    const std::string curves = o.curves.empty() ? o.out + ".curves.csv" : o.curves;
    write_training_curves(curves, r.history);

    if (o.json) {
        print_json(context, {{"model", o.out},
                             {"curves", curves},
                             {"shape", r.model.shape_string()},
                             {"preset", o.preset},
                             {"scaling", o.scaling},
                             {"seed", o.seed},
                             {"epochs", cfg.epochs},
                             {"best_epoch", r.best_epoch},
                             {"best_val_loss", r.best_val_loss},
                             {"train_seconds", seconds},
                             {"train", split.train.size()},
                             {"validation", split.validation.size()},
                             {"test", split.test.size()},
                             {"test_accuracy", cm.accuracy()},
                             {"test_precision", cm.precision()},
                             {"test_recall", cm.recall()},
                             {"test_f1", cm.f1()},
                             {"confusion", {{"tp", cm.true_positive}, {"fp", cm.false_positive},
                                            {"tn", cm.true_negative}, {"fn", cm.false_negative}}}});
        return;
    }
    context.out << std::fixed << std::setprecision(2) << "trained " << r.model.shape_string() << " (" << o.preset
                << " preset, " << o.scaling << ") on " << split.train.size() << " points in " << seconds
                << " s; best validation loss " << std::setprecision(4) << r.best_val_loss << " at epoch " << r.best_epoch
                << " of " << cfg.epochs << '\n'
                << std::setprecision(2) << "test (" << split.test.size() << " points): accuracy " << 100 * cm.accuracy()
                << " %, precision " << 100 * cm.precision() << " %, recall " << 100 * cm.recall() << " %, F1 "
                << 100 * cm.f1() << " %\n"
                << "model: " << o.out << "\ncurves: " << curves << '\n';
}

const Register train_command{"train", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<TrainOptions>();
    auto* cmd = app.add_subcommand("train", "Train the MLP classifier on a labelled CSV (balanced 70/20/10 split)");
    cmd->add_option("--data", o->data, "Labelled CSV (u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D[,...])")->required();
    cmd->add_option("--out", o->out, "Weights file to write")->required();
    cmd->add_option("--preset", o->preset, "Training preset")->check(CLI::IsMember({"paper", "default"}))->capture_default_str();
    cmd->add_option("--hidden", o->hidden, "Hidden layer widths, e.g. 64,64 (default: the preset's 64,64)")->delimiter(',');
    cmd->add_option("--seed", o->seed, "Seed of the split, the initialisation and the shuffling")->capture_default_str();
    cmd->add_option("--scaling", o->scaling, "Feature transform before the z-score (log1p on e_I and e_Re, or raw)")
        ->check(CLI::IsMember({"log1p", "raw"}))
        ->capture_default_str();
    cmd->add_option("--epochs", o->epochs, "Override the preset's epoch count");
    cmd->add_option("--curves", o->curves, "Per-epoch CSV (epoch,lr,train_loss,val_loss,val_accuracy); default MODEL.curves.csv");
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { train(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
