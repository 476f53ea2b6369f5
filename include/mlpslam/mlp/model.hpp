#pragma once
/// @file mlp/model.hpp
/// The multilayer perceptron's parameters: dense layers D -> hidden... -> 2 with ReLU between
/// them, float32 weights, the feature normaliser the model was trained with, and optionally its
/// operating point: a softmax temperature (mlp/calibration.hpp fits it) and a decision threshold.

#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/limits.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace mlpslam {

/// Largest number of input features an MlpModel may read.
inline constexpr std::size_t kMlpMaxInputDims = 16;
/// Number of logits of every MlpModel: class 0 static, class 1 dynamic.
inline constexpr std::size_t kMlpOutputs = 2;
/// Range of a softmax temperature an MlpModel may hold (a fitted one lies well inside it).
inline constexpr float kMlpMinTemperature = 1e-3f;
inline constexpr float kMlpMaxTemperature = 1e3f;

/// One dense layer y = W x + b; `weights` is row-major outputs x inputs (PyTorch's nn.Linear layout).
struct MlpLayer {
    std::size_t inputs = 0;       ///< columns of W
    std::size_t outputs = 0;      ///< rows of W
    std::vector<float> weights;   ///< outputs * inputs, W(j, k) = weights[j * inputs + k]
    std::vector<float> bias;      ///< outputs

    /// W(j, k).
    [[nodiscard]] float w(std::size_t j, std::size_t k) const noexcept { return weights[j * inputs + k]; }
};

/// The input names a model without names reads: e_I, e_D, e_Re for its first three inputs (what
/// every version-1 weights file was trained on), then input4, input5, ... (unknown to mlpslam).
[[nodiscard]] inline std::vector<std::string> default_mlp_input_names(std::size_t dims) {
    std::vector<std::string> names;
    for (std::size_t k = 0; k < dims; ++k)
        names.push_back(k < kErrorFeatureCount ? std::string(kErrorFeatureNames[k]) : "input" + std::to_string(k + 1));
    return names;
}

/// A trained (or to be trained) MLP: normaliser, then layers with ReLU after all but the last.
struct MlpModel {
    FeatureNormalizer normalizer;  ///< applied to the raw features first (log1p and z-score)
    std::vector<MlpLayer> layers;  ///< at least one; the last has kMlpOutputs outputs
    std::string trained_on;        ///< free-text provenance: data file, split seed, preset, ...
    /// Name of each input row, in order (classify/inputs.hpp: e_I, e_D, e_Re, depth_z, ...);
    /// empty: default_mlp_input_names().
    std::vector<std::string> inputs;
    /// Softmax temperature T: p(dynamic) = softmax(logits / T)[1]; none: 1 (uncalibrated).
    std::optional<float> temperature;
    /// Decision threshold on that p(dynamic): dynamic when p > threshold; none: 0.5 (argmax).
    std::optional<float> threshold;

    /// T (1 without one).
    [[nodiscard]] float softmax_temperature() const noexcept { return temperature.value_or(1.0f); }
    /// The threshold (0.5 without one).
    [[nodiscard]] float decision_threshold() const noexcept { return threshold.value_or(0.5f); }
    /// Whether the model holds a temperature or a threshold (its file is then version 3).
    [[nodiscard]] bool has_operating_point() const noexcept { return temperature.has_value() || threshold.has_value(); }

    /// Number of input features D.
    [[nodiscard]] std::size_t input_dims() const noexcept { return layers.empty() ? 0 : layers.front().inputs; }
    /// The input names (inputs, or the defaults when it is empty).
    [[nodiscard]] std::vector<std::string> input_names() const {
        return inputs.empty() ? default_mlp_input_names(input_dims()) : inputs;
    }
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

    /// Checks widths (D, hidden..., 2) against the limits without building anything.
    /// @throws InvalidArgument for a zero width, a width above limits::kMaxMlpLayerWidth, more
    /// than limits::kMaxMlpLayers layers, or D above kMlpMaxInputDims.
    static void check_widths(const std::vector<std::size_t>& sizes) {
        if (sizes.size() > limits::kMaxMlpLayers + 1)
            throw InvalidArgument("MlpModel: " + std::to_string(sizes.size() - 1) + " layers, at most " +
                                  std::to_string(limits::kMaxMlpLayers) + " (limits::kMaxMlpLayers)");
        if (!sizes.empty() && (sizes[0] < 1 || sizes[0] > kMlpMaxInputDims))
            throw InvalidArgument("MlpModel: " + std::to_string(sizes[0]) + " input features, expected 1.." +
                                  std::to_string(kMlpMaxInputDims));
        for (auto w : sizes)
            if (w == 0 || w > limits::kMaxMlpLayerWidth)
                throw InvalidArgument("MlpModel: layer width " + std::to_string(w) + " outside 1.." +
                                      std::to_string(limits::kMaxMlpLayerWidth) + " (limits::kMaxMlpLayerWidth)");
    }

    /// A model of the given widths (D, hidden..., 2) with zero weights and an identity normaliser
    /// (raw scaling, mean 0, std 1).
    /// @throws InvalidArgument as validate().
    [[nodiscard]] static MlpModel zeros(const std::vector<std::size_t>& sizes) {
        MlpModel m;
        if (sizes.size() < 2) throw InvalidArgument("MlpModel: need at least an input and an output width");
        check_widths(sizes);  // before allocating anything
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

    /// Checks shapes and values: 1 <= D <= kMlpMaxInputDims, at most limits::kMaxMlpLayers layers
    /// each at most limits::kMaxMlpLayerWidth wide, consecutive widths chain, the last layer has 2
    /// outputs, every weight, bias, mean is finite, every std finite and > 0, the normaliser has D
    /// entries, the input names (when given) are D distinct words of printable ASCII, a
    /// temperature (when given) lies in [kMlpMinTemperature, kMlpMaxTemperature] and a threshold
    /// (when given) in (0, 1).
    /// @throws InvalidArgument naming the first problem.
    void validate() const {
        if (layers.empty()) throw InvalidArgument("MlpModel: no layers");
        if (layers.size() > limits::kMaxMlpLayers)
            throw InvalidArgument("MlpModel: " + std::to_string(layers.size()) + " layers, at most " +
                                  std::to_string(limits::kMaxMlpLayers) + " (limits::kMaxMlpLayers)");
        const std::size_t d = input_dims();
        if (d < 1 || d > kMlpMaxInputDims)
            throw InvalidArgument("MlpModel: " + std::to_string(d) + " input features, expected 1.." +
                                  std::to_string(kMlpMaxInputDims));
        for (std::size_t i = 0; i < layers.size(); ++i) {
            const auto& l = layers[i];
            const std::string name = "MlpModel: layer " + std::to_string(i + 1);
            if (l.inputs == 0 || l.outputs == 0) throw InvalidArgument(name + " has a zero width");
            if (l.inputs > limits::kMaxMlpLayerWidth || l.outputs > limits::kMaxMlpLayerWidth)
                throw InvalidArgument(name + " is " + std::to_string(l.inputs) + "x" + std::to_string(l.outputs) +
                                      ", wider than " + std::to_string(limits::kMaxMlpLayerWidth) +
                                      " (limits::kMaxMlpLayerWidth)");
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
        if (!inputs.empty()) {
            if (inputs.size() != d)
                throw InvalidArgument("MlpModel: " + std::to_string(inputs.size()) + " input names for " +
                                      std::to_string(d) + " inputs");
            for (std::size_t k = 0; k < d; ++k) {
                const std::string& w = inputs[k];
                bool printable = !w.empty() && w.size() <= 64;
                for (char c : w) printable = printable && c > ' ' && c < 127;
                if (!printable)
                    throw InvalidArgument("MlpModel: input name " + std::to_string(k + 1) +
                                          " must be 1-64 printable ASCII characters without spaces");
                for (std::size_t j = 0; j < k; ++j)
                    if (inputs[j] == w) throw InvalidArgument("MlpModel: input '" + w + "' is named twice");
            }
        }
        if (temperature && !(*temperature >= kMlpMinTemperature && *temperature <= kMlpMaxTemperature))
            throw InvalidArgument("MlpModel: temperature " + std::to_string(*temperature) + " outside [" +
                                  std::to_string(kMlpMinTemperature) + ", " + std::to_string(kMlpMaxTemperature) + "]");
        if (threshold && !(*threshold > 0.0f && *threshold < 1.0f))
            throw InvalidArgument("MlpModel: threshold " + std::to_string(*threshold) + " outside (0, 1)");
    }
};

}  // namespace mlpslam
