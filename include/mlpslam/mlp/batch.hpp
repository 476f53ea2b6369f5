#pragma once
/// @file mlp/batch.hpp
/// MlpBatchClassifier: the MLP with the inputs it reads. It classifies a PointBatch (the inputs
/// its model names, gathered from the batch: the three errors, and for mlp+ box-context
/// features), and it is a FittableClassifier (trained by train_mlp on a training batch, best epoch
/// on the validation batch). Built from a loaded model, it refuses at construction an input it
/// cannot build and at classify() a batch that lacks one, naming it, before any work.

#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/mlp/trainer.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam {

/// The input rows `model` reads (the inputs its weights file names, in order) built from `batch`
/// into `out` (a view of batch.errors when the model reads exactly the three errors). For a
/// per-frame path keep an MlpBatchClassifier (or a ClassifierInputs) instead: this resolves the
/// names on every call.
/// @throws InvalidArgument naming an input mlpslam cannot build or `batch` lacks, before any work.
[[nodiscard]] inline FeatureView model_input_rows(const MlpModel& model, const PointBatch& batch, FeatureBatch& out) {
    return ClassifierInputs(model.input_names()).gather(batch, out);
}

/// How an MlpBatchClassifier is trained.
struct MlpFitConfig {
    TrainerConfig trainer = TrainerConfig::defaults();  ///< its seed is not used: fit() takes the generator
    std::string preset = "default";                      ///< name of the preset, for params()
    FeatureScaling scaling = FeatureScaling::Log1p;      ///< error scaling (log1p on e_I and e_Re, or raw)
    std::vector<BoxContextFeature> context;              ///< box-context inputs after the errors (mlp+); empty: mlp
};

/// The MLP as a BatchClassifier and FittableClassifier (see the file comment).
class MlpBatchClassifier {
public:
    /// To be trained by fit() on the errors followed by `config.context`.
    explicit MlpBatchClassifier(MlpFitConfig config, MlpBackend backend = MlpBackend::Auto)
        : config_(std::move(config)), backend_(backend),
          inputs_(ClassifierInputs(error_and_context_names(config_.context))) {}

    /// A trained model: reads the inputs the model names. fit() keeps it as it is.
    /// @throws InvalidArgument when the model is malformed, names an input mlpslam cannot build,
    /// or the CPU lacks `backend`.
    explicit MlpBatchClassifier(MlpModel model, MlpBackend backend = MlpBackend::Auto)
        : backend_(backend), inputs_(ClassifierInputs(model.input_names())), pretrained_(true) {
        classifier_.emplace(std::move(model), backend);
    }

    /// Trains on `train` (the normaliser and the weights), keeping the epoch with the lowest loss
    /// on `validation`; the initialisation and the shuffling draw from `rng`. A classifier built
    /// from a trained model ignores the call.
    /// @throws InvalidArgument as train_mlp, or when a batch lacks an input; Error when training diverged.
    void fit(const PointBatch& train, std::span<const std::uint8_t> labels, const PointBatch& validation,
             std::span<const std::uint8_t> validation_labels, Rng& rng) {
        if (pretrained_) return;
        FeatureBatch train_rows, validation_rows;
        const FeatureView x = inputs_.gather(train, train_rows);
        const FeatureView v = inputs_.gather(validation, validation_rows);
        std::vector<FeatureScaling> scaling;
        for (auto s : error_scaling(config_.scaling)) scaling.push_back(s);
        scaling.resize(inputs_.size(), FeatureScaling::Raw);  // context rows: z-score only
        TrainingResult r =
            train_mlp(x, labels, v, validation_labels, std::move(scaling), config_.trainer, rng, on_epoch_);
        r.model.inputs = inputs_.names();
        best_epoch_ = r.best_epoch;
        best_val_loss_ = r.best_val_loss;
        history_ = std::move(r.history);
        classifier_.emplace(std::move(r.model), backend_);
    }

    /// labels[i] = 1 where the calibrated p(dynamic) of point i exceeds the model's threshold
    /// (MlpClassifier::classify: without an operating point the argmax of the logits). No
    /// allocation once warmed up.
    /// @throws InvalidArgument naming an input the batch lacks; Error before fit().
    void classify(const PointBatch& batch, std::span<std::uint8_t> labels) { classify_and_score(batch, labels, {}); }
    /// scores[i] = softmax(logits / T)[1], the calibrated probability of dynamic. @throws as classify().
    void dynamic_score(const PointBatch& batch, std::span<float> scores) { classify_and_score(batch, {}, scores); }
    /// Labels and scores in one pass (either span may be empty). @throws as classify().
    void classify_and_score(const PointBatch& batch, std::span<std::uint8_t> labels, std::span<float> scores) {
        if (!classifier_) throw Error("MlpBatchClassifier: classify before fit");
        if ((!labels.empty() && labels.size() < batch.size()) || (!scores.empty() && scores.size() < batch.size()))
            throw InvalidArgument("MlpBatchClassifier: output spans smaller than the batch");
        const FeatureView x = inputs_.gather(batch, rows_);
        classifier_->classify_and_score(x, labels, scores);
    }
    /// The raw logits (not divided by T), class-major: logits[c * batch.size() + i] (what
    /// fit_temperature reads). @throws as classify(); InvalidArgument when `logits` holds fewer
    /// than 2 * batch.size() values.
    void logits(const PointBatch& batch, std::span<float> logits) {
        if (!classifier_) throw Error("MlpBatchClassifier: logits before fit");
        if (logits.size() < kMlpOutputs * batch.size())
            throw InvalidArgument("MlpBatchClassifier: logits span smaller than twice the batch");
        const FeatureView x = inputs_.gather(batch, rows_);
        classifier_->logits(x, logits.first(kMlpOutputs * batch.size()));
    }

    /// Shape, backend, inputs; preset, epochs and best epoch after training, provenance when loaded.
    [[nodiscard]] FittedParams params() const {
        FittedParams p;
        if (classifier_) {
            p.push_back({"shape", classifier_->model().shape_string()});
            p.push_back({"backend", std::string(to_string(classifier_->backend()))});
        }
        std::vector<std::string> context;
        for (std::size_t k = kErrorFeatureCount; k < inputs_.size(); ++k) context.push_back(inputs_.names()[k]);
        p.push_back({"context_features", std::move(context)});
        if (pretrained_) {
            p.push_back({"inputs", inputs_.names()});
            p.push_back({"trained_on", classifier_->model().trained_on});
            if (const auto& m = classifier_->model(); m.has_operating_point()) {
                p.push_back({"temperature", static_cast<double>(m.softmax_temperature())});
                p.push_back({"threshold", static_cast<double>(m.decision_threshold())});
            }
        } else {
            p.push_back({"preset", config_.preset});
            p.push_back({"epochs", static_cast<std::int64_t>(config_.trainer.epochs)});
            p.push_back({"best_epoch", static_cast<std::int64_t>(best_epoch_)});
            p.push_back({"best_val_loss", best_val_loss_});
        }
        return p;
    }

    /// Called after every training epoch of fit() (progress, curves); empty: nothing.
    void set_on_epoch(std::function<void(const EpochRecord&)> on_epoch) { on_epoch_ = std::move(on_epoch); }

    /// Whether a model is there (trained or loaded).
    [[nodiscard]] bool fitted() const noexcept { return classifier_.has_value(); }
    /// The inputs read, in order.
    [[nodiscard]] const ClassifierInputs& inputs() const noexcept { return inputs_; }
    /// The model (trained or loaded). @throws Error before fit().
    [[nodiscard]] const MlpModel& model() const {
        if (!classifier_) throw Error("MlpBatchClassifier: no model before fit");
        return classifier_->model();
    }
    /// The kernel in use. @throws Error before fit().
    [[nodiscard]] MlpBackend backend() const {
        if (!classifier_) throw Error("MlpBatchClassifier: no model before fit");
        return classifier_->backend();
    }
    /// Training curves of the last fit() (empty for a loaded model).
    [[nodiscard]] const std::vector<EpochRecord>& history() const noexcept { return history_; }
    /// 1-based epoch whose weights the trained model holds (0 for a loaded model).
    [[nodiscard]] std::size_t best_epoch() const noexcept { return best_epoch_; }
    /// Its validation loss.
    [[nodiscard]] double best_val_loss() const noexcept { return best_val_loss_; }

private:
    MlpFitConfig config_;
    MlpBackend backend_ = MlpBackend::Auto;
    ClassifierInputs inputs_;
    bool pretrained_ = false;
    std::optional<MlpClassifier> classifier_;
    FeatureBatch rows_;
    std::size_t best_epoch_ = 0;
    double best_val_loss_ = 0.0;
    std::vector<EpochRecord> history_;
    std::function<void(const EpochRecord&)> on_epoch_;
};

}  // namespace mlpslam
