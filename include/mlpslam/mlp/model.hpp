#pragma once
/// @file mlp/model.hpp
/// The multilayer perceptron's parameters: dense layers D -> hidden... -> 2 with ReLU between
/// them, float32 weights, and the feature normaliser the model was trained with.

#include <mlpslam/error.hpp>
#include <mlpslam/normalization.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace mlpslam {

/// Largest number of input features an MlpModel may read.
inline constexpr std::size_t kMlpMaxInputDims = 16;
/// Number of logits of every MlpModel: class 0 static, class 1 dynamic.
inline constexpr std::size_t kMlpOutputs = 2;

/// One dense layer y = W x + b; `weights` is row-major outputs x inputs (PyTorch's nn.Linear layout).
struct MlpLayer {
    std::size_t inputs = 0;       ///< columns of W
    std::size_t outputs = 0;      ///< rows of W
    std::vector<float> weights;   ///< outputs * inputs, W(j, k) = weights[j * inputs + k]
    std::vector<float> bias;      ///< outputs

    /// W(j, k).
    [[nodiscard]] float w(std::size_t j, std::size_t k) const noexcept { return weights[j * inputs + k]; }
};

/// A trained (or to be trained) MLP: normaliser, then layers with ReLU after all but the last.
struct MlpModel {
    FeatureNormalizer normalizer;  ///< applied to the raw features first (log1p and z-score)
    std::vector<MlpLayer> layers;  ///< at least one; the last has kMlpOutputs outputs
    std::string trained_on;        ///< free-text provenance: data file, split seed, preset, ...

    /// Number of input features D.
    [[nodiscard]] std::size_t input_dims() const noexcept { return layers.empty() ? 0 : layers.front().inputs; }
    /// Widths D, H1, ..., 2.
    [[nodiscard]] std::vector<std::size_t> layer_sizes() const {
        std::vector<std::size_t> s;
        if (layers.empty()) return s;
        s.push_back(layers.front().inputs);
        for (const auto& l : layers) s.push_back(l.outputs);
        return s;
    }
    /// Widest layer (inputs included).
    [[nodiscard]] std::size_t max_width() const noexcept {
        std::size_t w = 0;
        for (const auto& l : layers) w = std::max({w, l.inputs, l.outputs});
        return w;
    }
    /// Multiply-accumulates per point.
    [[nodiscard]] std::size_t macs_per_point() const noexcept {
        std::size_t m = 0;
        for (const auto& l : layers) m += l.inputs * l.outputs;
        return m;
    }
    /// "3-64-64-2".
    [[nodiscard]] std::string shape_string() const {
        std::string s;
        for (auto w : layer_sizes()) {
            if (!s.empty()) s += '-';
            s += std::to_string(w);
        }
        return s;
    }

    /// A model of the given widths (D, hidden..., 2) with zero weights and an identity normaliser
    /// (raw scaling, mean 0, std 1).
    /// @throws InvalidArgument as validate().
    [[nodiscard]] static MlpModel zeros(const std::vector<std::size_t>& sizes) {
        MlpModel m;
        if (sizes.size() < 2) throw InvalidArgument("MlpModel: need at least an input and an output width");
        for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
            MlpLayer l;
            l.inputs = sizes[i];
            l.outputs = sizes[i + 1];
            l.weights.assign(l.inputs * l.outputs, 0.0f);
            l.bias.assign(l.outputs, 0.0f);
            m.layers.push_back(std::move(l));
        }
        m.normalizer.scaling.assign(sizes[0], FeatureScaling::Raw);
        m.normalizer.mean.assign(sizes[0], 0.0f);
        m.normalizer.stddev.assign(sizes[0], 1.0f);
        m.validate();
        return m;
    }

    /// Checks shapes and values: 1 <= D <= kMlpMaxInputDims, consecutive widths chain, the last
    /// layer has 2 outputs, every weight, bias, mean is finite, every std finite and > 0, and the
    /// normaliser has D entries.
    /// @throws InvalidArgument naming the first problem.
    void validate() const {
        if (layers.empty()) throw InvalidArgument("MlpModel: no layers");
        const std::size_t d = input_dims();
        if (d < 1 || d > kMlpMaxInputDims)
            throw InvalidArgument("MlpModel: " + std::to_string(d) + " input features, expected 1.." +
                                  std::to_string(kMlpMaxInputDims));
        for (std::size_t i = 0; i < layers.size(); ++i) {
            const auto& l = layers[i];
            const std::string name = "MlpModel: layer " + std::to_string(i + 1);
            if (l.inputs == 0 || l.outputs == 0) throw InvalidArgument(name + " has a zero width");
            if (i > 0 && l.inputs != layers[i - 1].outputs)
                throw InvalidArgument(name + " has " + std::to_string(l.inputs) + " inputs but the layer before has " +
                                      std::to_string(layers[i - 1].outputs) + " outputs");
            if (l.weights.size() != l.inputs * l.outputs || l.bias.size() != l.outputs)
                throw InvalidArgument(name + ": weight or bias count does not match " + std::to_string(l.outputs) + "x" +
                                      std::to_string(l.inputs));
            for (float v : l.weights)
                if (!std::isfinite(v)) throw InvalidArgument(name + " holds a non-finite weight");
            for (float v : l.bias)
                if (!std::isfinite(v)) throw InvalidArgument(name + " holds a non-finite bias");
        }
        if (layers.back().outputs != kMlpOutputs)
            throw InvalidArgument("MlpModel: the last layer has " + std::to_string(layers.back().outputs) +
                                  " outputs, expected 2 logits");
        const auto& n = normalizer;
        if (n.scaling.size() != d || n.mean.size() != d || n.stddev.size() != d)
            throw InvalidArgument("MlpModel: the normaliser has " + std::to_string(n.scaling.size()) +
                                  " features, the first layer " + std::to_string(d));
        for (std::size_t k = 0; k < d; ++k)
            if (!std::isfinite(n.mean[k]) || !std::isfinite(n.stddev[k]) || !(n.stddev[k] > 0.0f))
                throw InvalidArgument("MlpModel: normaliser feature " + std::to_string(k + 1) +
                                      " needs a finite mean and a finite std > 0");
    }
};

}  // namespace mlpslam
