#pragma once
/// @file mlp/trainer.hpp
/// Over 300 lines: the trainer's loop, its presets and its schedule are one algorithm (Adam + MultiStepLR) read together.
/// Trains an MlpModel: softmax cross-entropy, Adam, shuffled mini-batches, MultiStepLR, and
/// best-on-validation selection. Seeded with mlpslam::Rng and bit-for-bit reproducible for one
/// seed and one build (fixed data order, fixed summation order, no threads).
/// @note The paper (MLP-SLAM, section 4.1) trains with Adam, learning rate 0.1, batch 8, 150
/// epochs and MultiStepLR (gamma 0.1 at epochs 50 and 100): TrainerConfig::paper().

#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/mlp/model.hpp>
#include <mlpslam/random.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <numeric>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// Hyper-parameters of one training run.
struct TrainerConfig {
    std::vector<std::size_t> hidden{64, 64};  ///< hidden layer widths
    double learning_rate = 1e-3;              ///< Adam's base step size
    std::size_t batch_size = 128;             ///< points per mini-batch (the last one of an epoch may be smaller)
    std::size_t epochs = 80;                  ///< passes over the training set
    std::vector<std::size_t> milestones{50, 70};  ///< MultiStepLR: epochs (0-based) at which lr *= gamma
    double gamma = 0.1;                       ///< MultiStepLR factor
    double beta1 = 0.9;                       ///< Adam
    double beta2 = 0.999;                     ///< Adam
    double epsilon = 1e-8;                    ///< Adam
    std::uint64_t seed = 1;                   ///< initialisation and shuffling
    bool select_best_on_validation = true;    ///< keep the epoch with the lowest validation loss

    /// The paper's settings: lr 0.1, batch 8, 150 epochs, gamma 0.1 at epochs 50 and 100.
    [[nodiscard]] static TrainerConfig paper() {
        TrainerConfig c;
        c.learning_rate = 0.1;
        c.batch_size = 8;
        c.epochs = 150;
        c.milestones = {50, 100};
        c.gamma = 0.1;
        return c;
    }
    /// mlpslam's default (measured to train on every seed tried; docs/mlp.md): lr 1e-3,
    /// batch 128, 80 epochs, gamma 0.1 at epochs 50 and 70.
    [[nodiscard]] static TrainerConfig defaults() { return TrainerConfig{}; }
    /// "paper" or "default".
    /// @throws InvalidArgument for another name.
    [[nodiscard]] static TrainerConfig preset(std::string_view name) {
        if (name == "paper") return paper();
        if (name == "default") return defaults();
        throw InvalidArgument("training preset must be 'paper' or 'default', got '" + std::string(name) + "'");
    }
};

/// One row of the training curves (the paper's Figure 3).
struct EpochRecord {
    std::size_t epoch = 0;       ///< 1-based
    double learning_rate = 0;    ///< used during this epoch
    double train_loss = 0;       ///< mean cross-entropy of the epoch's mini-batches (weights as they were when each batch ran)
    double val_loss = 0;         ///< mean cross-entropy on the validation set after the epoch (NaN without one)
    double val_accuracy = 0;     ///< accuracy on the validation set after the epoch (NaN without one)
};

/// What train_mlp returns.
struct TrainingResult {
    MlpModel model;                    ///< normaliser fitted on the training set, weights of best_epoch
    std::vector<EpochRecord> history;  ///< one record per epoch
    std::size_t best_epoch = 0;        ///< 1-based epoch whose weights `model` holds
    double best_val_loss = 0;          ///< its validation loss (NaN without a validation set)
};

/// Writes `history` as CSV: epoch,lr,train_loss,val_loss,val_accuracy.
inline void write_training_curves(std::ostream& out, std::span<const EpochRecord> history) {
    out << "epoch,lr,train_loss,val_loss,val_accuracy\n";
    char buf[160];
    for (const auto& r : history) {
        std::snprintf(buf, sizeof buf, "%zu,%.9g,%.9g,%.9g,%.9g\n", r.epoch, r.learning_rate, r.train_loss, r.val_loss,
                      r.val_accuracy);
        out << buf;
    }
}

/// Writes the curves CSV atomically.
inline void write_training_curves(const std::filesystem::path& path, std::span<const EpochRecord> history) {
    write_file_atomically(path, [&](std::ostream& out) { write_training_curves(out, history); });
}

namespace detail {

/// Parameters, Adam moments and activations of the network during training.
struct TrainNet {
    using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
    using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
    std::vector<Matrix> w, mw, vw, gw;
    std::vector<Vector> b, mb, vb, gb;
    std::vector<Matrix> a;  ///< a[0] input batch, a[l + 1] output of layer l (after ReLU except the last)

    /// Forward pass of `x` (D x n); the logits are a.back().
    void forward(const Matrix& x) {
        a.resize(w.size() + 1);
        a[0] = x;
        for (std::size_t l = 0; l < w.size(); ++l) {
            a[l + 1].resize(w[l].rows(), x.cols());
            a[l + 1].noalias() = w[l] * a[l];
            a[l + 1].colwise() += b[l];
            if (l + 1 < w.size()) a[l + 1] = a[l + 1].cwiseMax(0.0f);
        }
    }
};

/// Mean softmax cross-entropy of `logits` (2 x n) against `y`; writes d loss / d logits into `grad`
/// when non-null; counts correct argmax predictions into `correct`.
inline double cross_entropy(const TrainNet::Matrix& logits, std::span<const std::uint8_t> y, TrainNet::Matrix* grad,
                            std::size_t& correct) {
    const Eigen::Index n = logits.cols();
    double loss = 0;
    if (grad) grad->resize(2, n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const double l0 = logits(0, i), l1 = logits(1, i);
        const double m = std::max(l0, l1);
        const double lse = m + std::log(std::exp(l0 - m) + std::exp(l1 - m));
        const std::size_t t = y[static_cast<std::size_t>(i)] ? 1 : 0;
        loss += lse - (t ? l1 : l0);
        correct += ((l1 > l0) ? 1u : 0u) == t;
        if (grad) {
            const double p1 = std::exp(l1 - lse);
            (*grad)(0, i) = static_cast<float>(((1.0 - p1) - (t == 0 ? 1.0 : 0.0)) / static_cast<double>(n));
            (*grad)(1, i) = static_cast<float>((p1 - (t == 1 ? 1.0 : 0.0)) / static_cast<double>(n));
        }
    }
    return loss / static_cast<double>(n);
}

}  // namespace detail

/// Trains an MLP with widths (D, config.hidden..., 2) on (train_x, train_y), selecting the epoch
/// with the lowest validation loss on (val_x, val_y) when config.select_best_on_validation and a
/// validation set is given (otherwise the last epoch whose weights are finite). The normaliser (scaling per feature, then
/// mean and std of the scaled training values) is fitted on the training set and stored in the model.
/// Initialisation: He normal N(0, 2 / inputs) for the ReLU layers, Xavier normal N(0, 2 / (inputs +
/// outputs)) for the output layer, zero biases, drawn from `rng`; each epoch shuffles the
/// training order with the same generator (config.seed is not used: see the overload below).
/// `on_epoch`, when set, is called after every epoch.
/// @throws InvalidArgument for empty or mismatched data, bad hyper-parameters (widths beyond
/// limits::kMaxMlpLayerWidth or more than limits::kMaxMlpLayers layers among them) or
/// non-finite features.
[[nodiscard]] inline TrainingResult train_mlp(FeatureView train_x, std::span<const std::uint8_t> train_y, FeatureView val_x,
                                              std::span<const std::uint8_t> val_y, std::vector<FeatureScaling> scaling,
                                              const TrainerConfig& config, Rng& rng,
                                              const std::function<void(const EpochRecord&)>& on_epoch = {}) {
    using Matrix = detail::TrainNet::Matrix;
    if (train_x.count == 0) throw InvalidArgument("train_mlp: empty training set");
    if (train_y.size() != train_x.count || val_y.size() != val_x.count)
        throw InvalidArgument("train_mlp: label and feature counts differ");
    if (val_x.count > 0 && val_x.dims != train_x.dims)
        throw InvalidArgument("train_mlp: validation and training sets have different feature counts");
    if (config.batch_size == 0 || config.epochs == 0 || !(config.learning_rate > 0) || !std::isfinite(config.learning_rate))
        throw InvalidArgument("train_mlp: batch size, epochs and learning rate must be positive");
    for (auto h : config.hidden)
        if (h == 0) throw InvalidArgument("train_mlp: a hidden layer has width 0");
    {
        std::vector<std::size_t> widths{train_x.dims};
        widths.insert(widths.end(), config.hidden.begin(), config.hidden.end());
        widths.push_back(kMlpOutputs);
        MlpModel::check_widths(widths);
    }

    TrainingResult result;
    std::vector<std::size_t> sizes{train_x.dims};
    sizes.insert(sizes.end(), config.hidden.begin(), config.hidden.end());
    sizes.push_back(kMlpOutputs);
    result.model = MlpModel::zeros(sizes);
    result.model.normalizer = FeatureNormalizer::fit(train_x, std::move(scaling));

    const auto normalised = [&](FeatureView x) {
        Matrix z(static_cast<Eigen::Index>(x.dims), static_cast<Eigen::Index>(x.count));
        for (std::size_t d = 0; d < x.dims; ++d)
            for (std::size_t i = 0; i < x.count; ++i)
                z(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i)) = result.model.normalizer.apply_one(d, x(d, i));
        return z;
    };
    const Matrix z_train = normalised(train_x);
    const Matrix z_val = val_x.count > 0 ? normalised(val_x) : Matrix();

    detail::TrainNet net;
    for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
        const auto in = static_cast<Eigen::Index>(sizes[l]), out = static_cast<Eigen::Index>(sizes[l + 1]);
        const bool last = l + 2 == sizes.size();
        const double s = last ? std::sqrt(2.0 / static_cast<double>(in + out)) : std::sqrt(2.0 / static_cast<double>(in));
        Matrix w(out, in);
        for (Eigen::Index j = 0; j < out; ++j)
            for (Eigen::Index k = 0; k < in; ++k) w(j, k) = static_cast<float>(s * rng.normal());
        net.w.push_back(w);
        net.b.push_back(detail::TrainNet::Vector::Zero(out));
        net.mw.push_back(Matrix::Zero(out, in));
        net.vw.push_back(Matrix::Zero(out, in));
        net.gw.push_back(Matrix::Zero(out, in));
        net.mb.push_back(detail::TrainNet::Vector::Zero(out));
        net.vb.push_back(detail::TrainNet::Vector::Zero(out));
        net.gb.push_back(detail::TrainNet::Vector::Zero(out));
    }
    const std::size_t layers = net.w.size();
    auto store = [&](MlpModel& m) {
        for (std::size_t l = 0; l < layers; ++l) {
            auto& L = m.layers[l];
            for (std::size_t j = 0; j < L.outputs; ++j)
                for (std::size_t k = 0; k < L.inputs; ++k)
                    L.weights[j * L.inputs + k] = net.w[l](static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k));
            for (std::size_t j = 0; j < L.outputs; ++j) L.bias[j] = net.b[l](static_cast<Eigen::Index>(j));
        }
    };

    std::vector<std::size_t> order(train_x.count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    Matrix xb, delta, delta_prev;
    std::vector<std::uint8_t> yb;
    std::uint64_t step = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t epoch = 0; epoch < config.epochs; ++epoch) {
        double lr = config.learning_rate;
        for (auto m : config.milestones)
            if (epoch >= m) lr *= config.gamma;
        rng.shuffle(std::span<std::size_t>(order));
        double loss_sum = 0;
        std::size_t correct = 0;
        for (std::size_t start = 0; start < order.size(); start += config.batch_size) {
            const std::size_t n = std::min(config.batch_size, order.size() - start);
            xb.resize(z_train.rows(), static_cast<Eigen::Index>(n));
            yb.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                xb.col(static_cast<Eigen::Index>(i)) = z_train.col(static_cast<Eigen::Index>(order[start + i]));
                yb[i] = train_y[order[start + i]];
            }
            net.forward(xb);
            loss_sum += detail::cross_entropy(net.a.back(), yb, &delta, correct) * static_cast<double>(n);
            for (std::size_t l = layers; l-- > 0;) {
                net.gw[l].noalias() = delta * net.a[l].transpose();
                net.gb[l] = delta.rowwise().sum();
                if (l > 0) {
                    delta_prev.resize(net.w[l].cols(), delta.cols());
                    delta_prev.noalias() = net.w[l].transpose() * delta;
                    delta = (net.a[l].array() > 0.0f).select(delta_prev, 0.0f);
                }
            }
            ++step;
            const double c1 = 1.0 - std::pow(config.beta1, static_cast<double>(step));
            const double c2 = 1.0 - std::pow(config.beta2, static_cast<double>(step));
            const float b1 = static_cast<float>(config.beta1), b2 = static_cast<float>(config.beta2);
            const float step_size = static_cast<float>(lr / c1);
            const float inv_sqrt_c2 = static_cast<float>(1.0 / std::sqrt(c2));
            const float eps = static_cast<float>(config.epsilon);
            auto adam = [&](auto& p, auto& m, auto& v, const auto& g) {
                m = b1 * m + (1.0f - b1) * g;
                v = b2 * v + (1.0f - b2) * g.cwiseProduct(g);
                // PyTorch's Adam: p -= lr / c1 * m / (sqrt(v) / sqrt(c2) + eps)
                p.array() -= step_size * m.array() / ((v.array().sqrt() * inv_sqrt_c2) + eps);
            };
            for (std::size_t l = 0; l < layers; ++l) {
                adam(net.w[l], net.mw[l], net.vw[l], net.gw[l]);
                adam(net.b[l], net.mb[l], net.vb[l], net.gb[l]);
            }
        }
        EpochRecord rec;
        rec.epoch = epoch + 1;
        rec.learning_rate = lr;
        rec.train_loss = loss_sum / static_cast<double>(order.size());
        rec.val_loss = rec.val_accuracy = std::numeric_limits<double>::quiet_NaN();
        if (val_x.count > 0) {
            net.forward(z_val);
            std::size_t val_correct = 0;
            rec.val_loss = detail::cross_entropy(net.a.back(), val_y, nullptr, val_correct);
            rec.val_accuracy = static_cast<double>(val_correct) / static_cast<double>(val_x.count);
        }
        result.history.push_back(rec);
        const bool track = config.select_best_on_validation && val_x.count > 0;
        bool finite = std::isfinite(rec.train_loss);
        for (std::size_t l = 0; l < layers && finite; ++l) finite = net.w[l].allFinite() && net.b[l].allFinite();
        if (finite && (!track || (std::isfinite(rec.val_loss) && rec.val_loss < best))) {
            if (track) best = rec.val_loss;
            result.best_epoch = rec.epoch;
            result.best_val_loss = rec.val_loss;
            store(result.model);
        }
        if (on_epoch) on_epoch(rec);
    }
    if (result.best_epoch == 0)
        throw Error("train_mlp: training diverged (non-finite weights or loss in every epoch); lower the learning rate");
    return result;
}

/// As above, drawing from Rng(config.seed).
[[nodiscard]] inline TrainingResult train_mlp(FeatureView train_x, std::span<const std::uint8_t> train_y, FeatureView val_x,
                                              std::span<const std::uint8_t> val_y, std::vector<FeatureScaling> scaling,
                                              const TrainerConfig& config,
                                              const std::function<void(const EpochRecord&)>& on_epoch = {}) {
    Rng rng(config.seed);
    return train_mlp(train_x, train_y, val_x, val_y, std::move(scaling), config, rng, on_epoch);
}

}  // namespace mlpslam
