#pragma once
/// @file mlp/kernels_scalar.hpp
/// The portable reference kernel: plain loops over the unfolded model (normaliser, then each
/// layer in turn), a tile of points at a time. Always compiled; the oracle every SIMD kernel is
/// tested against, and the backend on CPUs and compilers without AVX2.

#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/mlp/model.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace mlpslam::detail {

/// Where a forward pass writes its results; null pointers are skipped.
struct MlpOutputs {
    float* logits = nullptr;         ///< class-major: logit c of point i at logits[c * count + i]
    std::size_t count = 0;           ///< points in the batch (the class stride of `logits`)
    std::uint8_t* labels = nullptr;  ///< label_margin 0: argmax (ties give 0, as torch.argmax)
    float* scores = nullptr;         ///< softmax probability of class 1 of the logits times score_scale
    float score_scale = 1.0f;        ///< 1 / T: the scores are softmax(logits / T)
    /// Class 1 when logit 1 - logit 0 > label_margin (T logit(threshold): calibrated p > threshold);
    /// exactly 0: the argmax comparison logit 1 > logit 0.
    float label_margin = 0.0f;
};

/// Writes the results of points [i0, i0 + n) from the tile's two logit rows.
inline void write_mlp_tile_outputs(const float* l0, const float* l1, std::size_t i0, std::size_t n,
                                   const MlpOutputs& out) noexcept {
    if (out.logits) {
        for (std::size_t p = 0; p < n; ++p) out.logits[i0 + p] = l0[p];
        for (std::size_t p = 0; p < n; ++p) out.logits[out.count + i0 + p] = l1[p];
    }
    if (out.labels) {
        if (out.label_margin == 0.0f)
            for (std::size_t p = 0; p < n; ++p) out.labels[i0 + p] = l1[p] > l0[p] ? 1 : 0;
        else
            for (std::size_t p = 0; p < n; ++p) out.labels[i0 + p] = l1[p] - l0[p] > out.label_margin ? 1 : 0;
    }
    if (out.scores)  // (l0 - l1) * 1.0f is l0 - l1 exactly: an uncalibrated model's scores are unchanged
        for (std::size_t p = 0; p < n; ++p)
            out.scores[i0 + p] = 1.0f / (1.0f + std::exp((l0[p] - l1[p]) * out.score_scale));
}

/// Points per tile of the scalar kernel.
inline constexpr std::size_t kScalarMlpTile = 32;

/// Floats of workspace the scalar kernel needs for `model`.
[[nodiscard]] inline std::size_t scalar_mlp_workspace_floats(const MlpModel& model) noexcept {
    return 2 * model.max_width() * kScalarMlpTile;
}

/// Forward pass of the first `model.input_dims()` rows of `x` through `model`, reference arithmetic:
/// z = (scale(v) - mean) / std, then h = b + sum_k W(j, k) h_k in order k = 0, 1, ..., ReLU between layers.
/// `workspace` holds scalar_mlp_workspace_floats(model) floats.
inline void mlp_forward_scalar(const MlpModel& model, FeatureView x, float* workspace, const MlpOutputs& out) noexcept {
    constexpr std::size_t P = kScalarMlpTile;
    const std::size_t width = model.max_width();
    float* a = workspace;
    float* b = workspace + width * P;
    const std::size_t d_in = model.input_dims();
    for (std::size_t i0 = 0; i0 < x.count; i0 += P) {
        const std::size_t n = std::min(P, x.count - i0);
        for (std::size_t d = 0; d < d_in; ++d) {
            const float* row = x.data + d * x.stride + i0;
            for (std::size_t p = 0; p < n; ++p) a[d * P + p] = model.normalizer.apply_one(d, row[p]);
        }
        float* in = a;
        float* h = b;
        for (std::size_t l = 0; l < model.layers.size(); ++l) {
            const MlpLayer& layer = model.layers[l];
            const bool relu = l + 1 < model.layers.size();
            for (std::size_t j = 0; j < layer.outputs; ++j) {
                float* o = h + j * P;
                for (std::size_t p = 0; p < n; ++p) o[p] = layer.bias[j];
                for (std::size_t k = 0; k < layer.inputs; ++k) {
                    const float w = layer.w(j, k);
                    const float* ik = in + k * P;
                    for (std::size_t p = 0; p < n; ++p) o[p] += w * ik[p];
                }
                if (relu)
                    for (std::size_t p = 0; p < n; ++p) o[p] = o[p] > 0.0f ? o[p] : 0.0f;
            }
            std::swap(in, h);
        }
        write_mlp_tile_outputs(in, in + P, i0, n, out);
    }
}

}  // namespace mlpslam::detail
