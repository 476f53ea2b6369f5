#pragma once
/// @file mlp/packed.hpp
/// The SIMD kernels' copy of a model: the normaliser's mean and std folded into the first layer,
/// and every layer's weights packed in blocks of R output neurons, k-major inside a block, so that
/// the R weights one input meets are adjacent (one cache line) and broadcast from memory.

#include <mlpslam/aligned.hpp>
#include <mlpslam/mlp/model.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mlpslam::detail {

/// One packed layer.
struct PackedMlpLayer {
    std::size_t inputs = 0;
    std::size_t outputs = 0;
    std::size_t weight_offset = 0;  ///< into PackedMlp::weights; the block at neuron j0 starts j0 * inputs later
    std::size_t bias_offset = 0;    ///< into PackedMlp::bias
    std::size_t padded_outputs = 0;       ///< outputs rounded up to 16
    std::size_t transposed_offset = 0;    ///< into PackedMlp::transposed: W'(j, k) at [k * padded_outputs + j]
    std::size_t padded_bias_offset = 0;   ///< into PackedMlp::padded_bias (padded_outputs values, zeros after outputs)
};

/// A model folded and packed for a kernel with register block `block` (R output neurons).
struct PackedMlp {
    std::size_t dims = 0;            ///< input features D
    std::uint32_t log1p_mask = 0;    ///< bit d set: feature d is log1p-scaled before the folded z-score
    std::size_t block = 1;           ///< R
    std::size_t max_width = 0;       ///< widest layer, inputs included
    std::vector<PackedMlpLayer> layers;
    AlignedVector<float> weights;
    AlignedVector<float> bias;
    /// The same folded weights transposed (k-major, output neurons contiguous, padded to 16 with
    /// zeros) for the small-batch kernel that puts neurons, not points, in the lanes.
    AlignedVector<float> transposed;
    AlignedVector<float> padded_bias;
};

/// Folds and packs `model` (validated) for register block `block`.
/// @note Folding: W1'(j, k) = W1(j, k) / std_k and b1'_j = b1_j - sum_k W1(j, k) mean_k / std_k, in
/// double, so that the first layer applies the z-score; log1p stays a per-element step.
[[nodiscard]] inline PackedMlp pack_mlp(const MlpModel& model, std::size_t block) {
    PackedMlp p;
    p.dims = model.input_dims();
    p.block = block;
    p.max_width = model.max_width();
    for (std::size_t d = 0; d < p.dims; ++d)
        if (model.normalizer.scaling[d] == FeatureScaling::Log1p) p.log1p_mask |= 1u << d;
    for (std::size_t l = 0; l < model.layers.size(); ++l) {
        const MlpLayer& layer = model.layers[l];
        std::vector<double> w(layer.weights.begin(), layer.weights.end());
        std::vector<double> b(layer.bias.begin(), layer.bias.end());
        if (l == 0) {
            for (std::size_t j = 0; j < layer.outputs; ++j)
                for (std::size_t k = 0; k < layer.inputs; ++k) {
                    const double s = 1.0 / static_cast<double>(model.normalizer.stddev[k]);
                    w[j * layer.inputs + k] *= s;
                    b[j] -= w[j * layer.inputs + k] * static_cast<double>(model.normalizer.mean[k]);
                }
        }
        PackedMlpLayer pl{layer.inputs, layer.outputs, p.weights.size(), p.bias.size(),
                          round_up(layer.outputs, 16), p.transposed.size(), p.padded_bias.size()};
        for (std::size_t k = 0; k < layer.inputs; ++k)
            for (std::size_t j = 0; j < pl.padded_outputs; ++j)
                p.transposed.push_back(j < layer.outputs ? static_cast<float>(w[j * layer.inputs + k]) : 0.0f);
        for (std::size_t j = 0; j < pl.padded_outputs; ++j)
            p.padded_bias.push_back(j < layer.outputs ? static_cast<float>(b[j]) : 0.0f);
        for (std::size_t j0 = 0; j0 < layer.outputs; j0 += block) {
            const std::size_t r = std::min(block, layer.outputs - j0);
            for (std::size_t k = 0; k < layer.inputs; ++k)
                for (std::size_t rr = 0; rr < r; ++rr)
                    p.weights.push_back(static_cast<float>(w[(j0 + rr) * layer.inputs + k]));
        }
        for (double v : b) p.bias.push_back(static_cast<float>(v));
        // A few floats of padding so that a block's broadcasts never read past the end.
        p.layers.push_back(pl);
    }
    p.weights.resize(p.weights.size() + 16, 0.0f);
    p.bias.resize(p.bias.size() + 16, 0.0f);
    return p;
}

}  // namespace mlpslam::detail
