#pragma once
/// @file mlp/classifier.hpp
/// MlpClassifier: the paper's dynamic/static discriminator (section 3.3 of MLP-SLAM): an MLP
/// D -> hidden... -> 2 on normalised error features, argmax for the label, softmax for a score.
/// A model with an operating point (MlpModel::temperature, threshold; mlp/calibration.hpp) scores
/// softmax(logits / T) and labels dynamic where that probability exceeds the threshold.
/// Inference runs on a scalar, an AVX2+FMA or an AVX-512 kernel, picked once at construction
/// from the CPU's features (or forced by the caller); the batch path allocates nothing, throws
/// nothing and makes no virtual call.

#include <mlpslam/aligned.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/mlp/kernels_avx2.hpp>
#include <mlpslam/mlp/kernels_avx512.hpp>
#include <mlpslam/mlp/kernels_scalar.hpp>
#include <mlpslam/mlp/model.hpp>
#include <mlpslam/mlp/packed.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>

namespace mlpslam {

/// Which inference kernel an MlpClassifier runs.
enum class MlpBackend : std::uint8_t {
    Auto,    ///< the fastest the CPU supports: Avx512, else Avx2, else Scalar
    Scalar,  ///< portable reference loops (always available)
    Avx2,    ///< AVX2 + FMA, 8 points per register
    Avx512,  ///< AVX-512F, 16 points per register
};

/// "auto", "scalar", "avx2", "avx512".
[[nodiscard]] constexpr std::string_view to_string(MlpBackend b) noexcept {
    switch (b) {
        case MlpBackend::Auto: return "auto";
        case MlpBackend::Scalar: return "scalar";
        case MlpBackend::Avx2: return "avx2";
        case MlpBackend::Avx512: return "avx512";
    }
    return "?";
}

/// Parses "auto", "scalar", "avx2" or "avx512".
/// @throws InvalidArgument for anything else.
[[nodiscard]] inline MlpBackend parse_mlp_backend(std::string_view s) {
    for (auto b : {MlpBackend::Auto, MlpBackend::Scalar, MlpBackend::Avx2, MlpBackend::Avx512})
        if (s == to_string(b)) return b;
    throw InvalidArgument("MLP backend must be auto, scalar, avx2 or avx512, got '" + std::string(s) + "'");
}

/// Whether this build and this CPU can run `backend` (Auto and Scalar always can).
[[nodiscard]] inline bool mlp_backend_available(MlpBackend backend) noexcept {
    switch (backend) {
        case MlpBackend::Auto:
        case MlpBackend::Scalar: return true;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
        case MlpBackend::Avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
        case MlpBackend::Avx512:
            return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
                   __builtin_cpu_supports("fma");
#else
        case MlpBackend::Avx2:
        case MlpBackend::Avx512: return false;
#endif
    }
    return false;
}

/// The backend Auto resolves to on this CPU.
[[nodiscard]] inline MlpBackend best_mlp_backend() noexcept {
    if (mlp_backend_available(MlpBackend::Avx512)) return MlpBackend::Avx512;
    if (mlp_backend_available(MlpBackend::Avx2)) return MlpBackend::Avx2;
    return MlpBackend::Scalar;
}

/// The MLP point classifier (satisfies PointClassifier and ScoringClassifier).
/// Holds the model, a folded and packed copy for the SIMD kernel, and a 64-byte aligned
/// workspace sized for the model's widest layer and the kernel's tile, so classify(),
/// dynamic_score() and logits() allocate nothing. Not thread-safe: one classifier per thread
/// (copies are cheap and independent).
class MlpClassifier {
public:
    /// Validates `model` and prepares `backend` (Auto: best_mlp_backend()).
    /// @throws InvalidArgument when the model is malformed or the CPU or build lacks `backend`.
    explicit MlpClassifier(MlpModel model, MlpBackend backend = MlpBackend::Auto) : model_(std::move(model)) {
        model_.validate();
        if (!mlp_backend_available(backend))
            throw InvalidArgument("MLP backend '" + std::string(to_string(backend)) +
                                  "' is not supported by this CPU or build");
        backend_ = backend == MlpBackend::Auto ? best_mlp_backend() : backend;
        // p = 1 / (1 + exp(-(l1 - l0) / T)) > t  <=>  l1 - l0 > T log(t / (1 - t)); 0 for t = 0.5
        const double t = model_.decision_threshold(), temperature = model_.softmax_temperature();
        score_scale_ = static_cast<float>(1.0 / temperature);
        label_margin_ = static_cast<float>(temperature * std::log(t / (1.0 - t)));
        std::size_t floats = detail::scalar_mlp_workspace_floats(model_);
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
        if (backend_ == MlpBackend::Avx2) {
            packed_ = detail::pack_mlp(model_, detail::avx2::kBlock);
            floats = detail::avx2::workspace_floats(model_.max_width());
        } else if (backend_ == MlpBackend::Avx512) {
            packed_ = detail::pack_mlp(model_, detail::avx512::kBlock);
            floats = detail::avx512::workspace_floats(model_.max_width(), model_.input_dims());
        }
#endif
        workspace_.assign(floats, 0.0f);
    }

    /// Number of feature rows read (D); rows beyond it in a FeatureView are ignored.
    [[nodiscard]] std::size_t input_dims() const noexcept { return model_.input_dims(); }
    /// The backend in use (never Auto).
    [[nodiscard]] MlpBackend backend() const noexcept { return backend_; }
    /// The model as given (unfolded).
    [[nodiscard]] const MlpModel& model() const noexcept { return model_; }

    /// labels[i] = 1 (dynamic) when the calibrated p(dynamic) of point i exceeds the model's
    /// threshold, else 0 (static); decided on the logits, l1 - l0 > T log(t / (1 - t)), so at
    /// threshold 0.5 (any T) it is the argmax of the two logits (a tie gives 0).
    /// Precondition: features.dims >= input_dims() and labels.size() >= features.count; when it
    /// does not hold, nothing is written (and a debug build asserts).
    void classify(FeatureView features, std::span<std::uint8_t> labels) noexcept {
        if (!check(features, labels.size())) return;
        run(features, {nullptr, features.count, labels.data(), nullptr});
    }

    /// scores[i] = softmax(logits / T)[1], the calibrated probability that point i is dynamic
    /// (T = 1 without a temperature). Precondition as classify.
    void dynamic_score(FeatureView features, std::span<float> scores) noexcept {
        if (!check(features, scores.size())) return;
        run(features, {nullptr, features.count, nullptr, scores.data()});
    }

    /// Raw logits (not divided by T), class-major: logits[c * features.count + i] is logit c of point i.
    /// Precondition: features.dims >= input_dims() and logits.size() >= 2 * features.count.
    void logits(FeatureView features, std::span<float> logits) noexcept {
        if (!check(features, logits.size() / kMlpOutputs)) return;
        run(features, {logits.data(), features.count, nullptr, nullptr});
    }

    /// Labels and scores in one pass (either span may be empty to skip it). Precondition as classify.
    void classify_and_score(FeatureView features, std::span<std::uint8_t> labels, std::span<float> scores) noexcept {
        if (!labels.empty() && !check(features, labels.size())) return;
        if (!scores.empty() && !check(features, scores.size())) return;
        run(features, {nullptr, features.count, labels.empty() ? nullptr : labels.data(),
                       scores.empty() ? nullptr : scores.data()});
    }

private:
    [[nodiscard]] bool check(FeatureView features, std::size_t capacity) const noexcept {
        const bool ok = features.dims >= model_.input_dims() && capacity >= features.count &&
                        (features.count == 0 || (features.data != nullptr && features.stride >= features.count));
        assert(ok && "MlpClassifier: feature rows or output span too small");
        return ok;
    }
    void run(FeatureView features, detail::MlpOutputs out) noexcept {
        if (features.count == 0) return;
        out.score_scale = score_scale_;
        out.label_margin = label_margin_;
        switch (backend_) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
            case MlpBackend::Avx512: detail::avx512::mlp_forward(packed_, features, workspace_.data(), out); return;
            case MlpBackend::Avx2: detail::avx2::mlp_forward(packed_, features, workspace_.data(), out); return;
#endif
            default: detail::mlp_forward_scalar(model_, features, workspace_.data(), out); return;
        }
    }

    MlpModel model_;
    MlpBackend backend_ = MlpBackend::Scalar;
    float score_scale_ = 1.0f;   // 1 / T
    float label_margin_ = 0.0f;  // T log(t / (1 - t)): 0 at threshold 0.5, the argmax
    detail::PackedMlp packed_;
    AlignedVector<float> workspace_;
};

}  // namespace mlpslam
