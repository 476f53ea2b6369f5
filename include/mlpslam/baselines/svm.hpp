#pragma once
/// @file baselines/svm.hpp
/// Over 300 lines: the SVM, its libsvm ownership and its grid search are the one libsvm part.
/// Svm: an RBF-kernel support vector machine on z-scored features, trained by libsvm (the
/// library scikit-learn's SVC wraps) with C and gamma chosen by grid search on a validation
/// split, as the paper did with SVC.
///
/// Not part of the Eigen-only core: it needs libsvm (Debian's libsvm-dev). Link the
/// `mlpslam::libsvm` target, which adds libsvm's include directory; the project defines
/// MLPSLAM_HAVE_LIBSVM for code that may be built without it.
///
/// Training goes through libsvm's C API; inference evaluates the trained decision function
/// f(x) = sum_i alpha_i y_i exp(-gamma ||x - sv_i||^2) - rho itself over dense support vectors,
/// so the per-point path allocates nothing and does not call into libsvm (tests check it equals
/// svm_predict_values).

#if !__has_include(<svm.h>)
#error "mlpslam/baselines/svm.hpp needs libsvm's svm.h: link mlpslam::libsvm (apt-get install libsvm-dev)"
#endif
#include <svm.h>

#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam {

/// Settings of one SVM fit.
struct SvmParams {
    double c = 1.0;            ///< soft-margin penalty C
    double gamma = 0.0;        ///< RBF gamma; 0 = scikit-learn's "scale", 1 / (n_features * var(X))
    double tolerance = 1e-3;   ///< libsvm's eps (scikit-learn's tol)
    double cache_mb = 200.0;   ///< kernel cache (scikit-learn's default)
};

/// The grid of a search (scikit-learn SVC-like); gamma 0 stands for "scale".
struct SvmGrid {
    std::vector<double> c{0.1, 1.0, 10.0, 100.0};
    std::vector<double> gamma{0.0, 0.01, 0.1, 1.0};
    /// The grid's fits use at most this many training points (the first ones: pass a shuffled
    /// split); 0 = all. The final fit always uses the whole training split.
    std::size_t max_points = 3000;
};

/// One cell of a grid search.
struct SvmGridCell {
    double c = 0.0;
    double gamma = 0.0;        ///< the value used (scale resolved)
    bool gamma_scale = false;  ///< the cell was "scale"
    double validation_accuracy = 0.0;
};

/// What a grid search chose.
struct SvmGridResult {
    double c = 0.0;
    bool gamma_scale = false;          ///< gamma was "scale" (resolved again on the full split)
    double gamma_grid = 0.0;           ///< gamma as used in the grid's fit
    double validation_accuracy = 0.0;  ///< of the chosen cell
    std::size_t grid_points = 0;       ///< training points each grid fit used
    std::vector<SvmGridCell> cells;    ///< every cell, in grid order
};

namespace detail {
inline void libsvm_silent(const char*) {}
struct LibsvmModelDeleter {
    void operator()(svm_model* m) const noexcept { svm_free_and_destroy_model(&m); }
};
using LibsvmModelPtr = std::unique_ptr<svm_model, LibsvmModelDeleter>;
}  // namespace detail

/// RBF-kernel SVM on normalised features (dynamic positive). Deterministic: libsvm's C-SVC
/// without probability estimates draws no random numbers. Inference: noexcept, no allocation.
class Svm {
public:
    /// Number of feature rows it reads (set by fit; 0 before).
    [[nodiscard]] std::size_t input_dims() const noexcept { return dims_; }

    /// Fits the normaliser on `x` with `scaling` (one entry per row), then the SVM.
    /// @throws InvalidArgument for mismatched sizes, one class only, or bad parameters.
    void fit(FeatureView x, std::span<const std::uint8_t> labels, std::vector<FeatureScaling> scaling,
             const SvmParams& params = {}) {
        if (labels.size() != x.count)
            throw InvalidArgument("Svm::fit: " + std::to_string(x.count) + " points but " +
                                  std::to_string(labels.size()) + " labels");
        normalizer_ = FeatureNormalizer::fit(x, std::move(scaling));
        FeatureBatch z;
        normalizer_.apply(x, z);
        train_normalised(z, labels, params);
    }

    /// Grid search: the normaliser is fitted on the whole training split; each (C, gamma) cell is
    /// trained on its first grid.max_points points and scored by accuracy on `validation`; the
    /// best cell (the first in grid order on a tie) is refitted on the whole training split.
    /// @throws InvalidArgument for mismatched sizes, an empty grid or validation split.
    SvmGridResult fit_grid_search(FeatureView train, std::span<const std::uint8_t> train_labels,
                                  FeatureView validation, std::span<const std::uint8_t> validation_labels,
                                  std::vector<FeatureScaling> scaling, const SvmGrid& grid = {},
                                  const SvmParams& base = {}) {
        if (grid.c.empty() || grid.gamma.empty()) throw InvalidArgument("Svm::fit_grid_search: empty grid");
        if (validation.count == 0 || validation_labels.size() != validation.count)
            throw InvalidArgument("Svm::fit_grid_search: empty validation split or label count mismatch");
        if (train_labels.size() != train.count)
            throw InvalidArgument("Svm::fit_grid_search: training label count mismatch");
        normalizer_ = FeatureNormalizer::fit(train, std::move(scaling));
        FeatureBatch z;
        normalizer_.apply(train, z);
        const std::size_t m = grid.max_points == 0 ? train.count : std::min(grid.max_points, train.count);
        FeatureBatch zs(z.dims(), m);
        for (std::size_t d = 0; d < z.dims(); ++d)
            for (std::size_t i = 0; i < m; ++i) zs(d, i) = z(d, i);
        const auto sub_labels = train_labels.first(m);
        SvmGridResult result;
        result.grid_points = m;
        std::vector<std::uint8_t> predicted(validation.count);
        bool first = true;
        for (double c : grid.c) {
            for (double gamma : grid.gamma) {
                SvmParams p = base;
                p.c = c;
                p.gamma = gamma;
                train_normalised(zs, sub_labels, p);
                classify(validation, predicted);
                const double acc = confusion_matrix(validation_labels, predicted).accuracy();
                result.cells.push_back({c, gamma_, gamma == 0.0, acc});
                if (first || acc > result.validation_accuracy) {
                    result.c = c;
                    result.gamma_scale = gamma == 0.0;
                    result.gamma_grid = gamma_;
                    result.validation_accuracy = acc;
                    first = false;
                }
            }
        }
        SvmParams p = base;
        p.c = result.c;
        p.gamma = result.gamma_scale ? 0.0 : result.gamma_grid;
        train_normalised(z, train_labels, p);
        return result;
    }

    /// labels[i] = 1 when the decision value of point i is > 0.
    void classify(FeatureView f, std::span<std::uint8_t> labels) const noexcept {
        assert(labels.size() >= f.count);
        for (std::size_t i = 0; i < f.count; ++i) labels[i] = decision(f, i) > 0.0 ? 1 : 0;
    }
    /// Decision value per point (higher = more dynamic; no probability calibration).
    void dynamic_score(FeatureView f, std::span<float> scores) const noexcept {
        assert(scores.size() >= f.count);
        for (std::size_t i = 0; i < f.count; ++i) scores[i] = static_cast<float>(decision(f, i));
    }

    /// Decision value of point i of `f` (raw features; normalised here).
    [[nodiscard]] double decision(FeatureView f, std::size_t i) const noexcept {
        assert(f.dims >= dims_);
        double x[kMaxDims];
        for (std::size_t d = 0; d < dims_; ++d)  // exactly FeatureNormalizer::apply, as in training
            x[d] = (scale_feature(normalizer_.scaling[d], f(d, i)) - normalizer_.mean[d]) * inv_std_[d];
        double sum = -rho_;
        for (std::size_t s = 0; s < coef_.size(); ++s) {
            const double* sv = support_.data() + s * dims_;
            double dist2 = 0.0;
            for (std::size_t d = 0; d < dims_; ++d) {
                const double t = x[d] - sv[d];
                dist2 += t * t;
            }
            sum += coef_[s] * std::exp(-gamma_ * dist2);
        }
        return sum;
    }

    [[nodiscard]] double c() const noexcept { return c_; }
    /// Gamma used by the last fit ("scale" resolved to its value).
    [[nodiscard]] double gamma() const noexcept { return gamma_; }
    [[nodiscard]] std::size_t support_vectors() const noexcept { return coef_.size(); }
    [[nodiscard]] const FeatureNormalizer& normalizer() const noexcept { return normalizer_; }
    /// Feature rows a model can read at most.
    static constexpr std::size_t kMaxDims = 64;

private:
    // Trains on already normalised features and keeps the decision function in dense form.
    void train_normalised(const FeatureBatch& z, std::span<const std::uint8_t> labels, const SvmParams& params) {
        const std::size_t n = z.count(), dims = z.dims();
        if (dims == 0 || dims > kMaxDims) throw InvalidArgument("Svm: 1 to 64 feature rows supported");
        if (!(params.c > 0.0) || !(params.gamma >= 0.0) || !std::isfinite(params.c) || !std::isfinite(params.gamma))
            throw InvalidArgument("Svm: C must be > 0 and gamma >= 0 (0 = scale)");
        std::size_t positives = 0;
        for (auto l : labels) positives += l != 0;
        if (positives == 0 || positives == n) throw InvalidArgument("Svm: training data must hold both classes");
        double gamma = params.gamma;
        if (gamma == 0.0) {  // scikit-learn's "scale": 1 / (n_features * X.var()) over all values
            double sum = 0.0, sum2 = 0.0;
            for (std::size_t d = 0; d < dims; ++d)
                for (float v : z.row(d)) sum += v, sum2 += static_cast<double>(v) * v;
            const double count = static_cast<double>(n * dims);
            const double var = sum2 / count - (sum / count) * (sum / count);
            gamma = var > 0.0 ? 1.0 / (static_cast<double>(dims) * var) : 1.0;
        }
        std::vector<svm_node> nodes(n * (dims + 1));
        std::vector<svm_node*> rows(n);
        std::vector<double> y(n);
        for (std::size_t i = 0; i < n; ++i) {
            svm_node* r = nodes.data() + i * (dims + 1);
            for (std::size_t d = 0; d < dims; ++d) r[d] = {static_cast<int>(d + 1), z(d, i)};
            r[dims] = {-1, 0.0};
            rows[i] = r;
            y[i] = labels[i] != 0 ? 1.0 : -1.0;
        }
        svm_problem problem{static_cast<int>(n), y.data(), rows.data()};
        svm_parameter p{};
        p.svm_type = C_SVC;
        p.kernel_type = RBF;
        p.degree = 3;
        p.gamma = gamma;
        p.coef0 = 0.0;
        p.cache_size = params.cache_mb;
        p.eps = params.tolerance;
        p.C = params.c;
        p.nr_weight = 0;
        p.weight_label = nullptr;
        p.weight = nullptr;
        p.nu = 0.5;
        p.p = 0.1;
        p.shrinking = 1;
        p.probability = 0;
        if (const char* why = svm_check_parameter(&problem, &p)) throw InvalidArgument(std::string("libsvm: ") + why);
        svm_set_print_string_function(&detail::libsvm_silent);
        const detail::LibsvmModelPtr model(svm_train(&problem, &p));
        if (!model) throw Error("libsvm: svm_train failed");
        // libsvm's decision value is positive for model->label[0]; make it positive for dynamic.
        const double sign = model->label[0] == 1 ? 1.0 : -1.0;
        const auto l = static_cast<std::size_t>(model->l);
        dims_ = dims;
        for (std::size_t d = 0; d < dims; ++d) inv_std_[d] = 1.0f / normalizer_.stddev[d];
        gamma_ = gamma;
        c_ = params.c;
        rho_ = sign * model->rho[0];
        coef_.resize(l);
        support_.assign(l * dims, 0.0);
        for (std::size_t s = 0; s < l; ++s) {
            coef_[s] = sign * model->sv_coef[0][s];
            for (const svm_node* node = model->SV[s]; node->index != -1; ++node)
                support_[s * dims + static_cast<std::size_t>(node->index - 1)] = node->value;
        }
    }

    FeatureNormalizer normalizer_;
    std::size_t dims_ = 0;
    float inv_std_[kMaxDims] = {};
    double gamma_ = 0.0, c_ = 0.0, rho_ = 0.0;
    std::vector<double> coef_;     // alpha_i y_i, sign-adjusted
    std::vector<double> support_;  // l x dims, row-major
};

/// How an SvmBatchClassifier is fitted.
struct SvmFitConfig {
    FeatureScaling scaling = FeatureScaling::Log1p;  ///< error scaling (log1p on e_I and e_Re, or raw)
    std::vector<BoxContextFeature> context;          ///< box-context inputs after the errors (svm+); empty: svm
    SvmGrid grid;                                    ///< C x gamma, by validation accuracy
    SvmParams base;                                  ///< tolerance, cache
};

/// The SVM as a BatchClassifier and FittableClassifier: reads the errors (and for svm+ the chosen
/// box-context rows), C and gamma by grid search on the validation batch. Deterministic.
class SvmBatchClassifier {
public:
    explicit SvmBatchClassifier(SvmFitConfig config = {})
        : config_(std::move(config)), inputs_(ClassifierInputs(error_and_context_names(config_.context))) {}

    /// Grid search (Svm::fit_grid_search) on the rows of `train` and `validation`; `rng` unused.
    /// @throws InvalidArgument as Svm::fit_grid_search, or when a batch lacks an input.
    void fit(const PointBatch& train, std::span<const std::uint8_t> labels, const PointBatch& validation,
             std::span<const std::uint8_t> validation_labels, Rng& /*rng*/) {
        FeatureBatch train_rows, validation_rows;
        const FeatureView x = inputs_.gather(train, train_rows);
        const FeatureView v = inputs_.gather(validation, validation_rows);
        std::vector<FeatureScaling> scaling;
        for (auto f : error_scaling(config_.scaling)) scaling.push_back(f);
        scaling.resize(inputs_.size(), FeatureScaling::Raw);
        result_ = svm_.fit_grid_search(x, labels, v, validation_labels, std::move(scaling), config_.grid, config_.base);
        fitted_ = true;
    }
    /// @throws InvalidArgument naming an input the batch lacks; Error before fit().
    void classify(const PointBatch& batch, std::span<std::uint8_t> labels) {
        svm_.classify(rows(batch, labels.size()), labels);
    }
    /// Decision values. @throws as classify().
    void dynamic_score(const PointBatch& batch, std::span<float> scores) {
        svm_.dynamic_score(rows(batch, scores.size()), scores);
    }
    /// C, gamma, the grid's choice and validation accuracy, support vectors, context inputs.
    [[nodiscard]] FittedParams params() const {
        std::vector<std::string> context;
        for (std::size_t k = kErrorFeatureCount; k < inputs_.size(); ++k) context.push_back(inputs_.names()[k]);
        return {{"C", svm_.c()},
                {"context_features", std::move(context)},
                {"gamma", svm_.gamma()},
                {"gamma_choice", std::string(result_.gamma_scale ? "scale" : "value")},
                {"validation_accuracy", result_.validation_accuracy},
                {"grid_points", static_cast<std::int64_t>(result_.grid_points)},
                {"support_vectors", static_cast<std::int64_t>(svm_.support_vectors())}};
    }
    [[nodiscard]] const Svm& svm() const noexcept { return svm_; }
    [[nodiscard]] const SvmGridResult& grid_result() const noexcept { return result_; }

private:
    FeatureView rows(const PointBatch& batch, std::size_t capacity) {
        if (!fitted_) throw Error("SvmBatchClassifier: classify before fit");
        if (capacity < batch.size()) throw InvalidArgument("SvmBatchClassifier: output span smaller than the batch");
        return inputs_.gather(batch, rows_);
    }

    SvmFitConfig config_;
    ClassifierInputs inputs_;
    Svm svm_;
    SvmGridResult result_;
    bool fitted_ = false;
    FeatureBatch rows_;
};

}  // namespace mlpslam
