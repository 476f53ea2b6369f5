#pragma once
// Helpers shared by the MLP tests: random models and random feature batches from mlpslam::Rng.

#include <mlpslam/features.hpp>
#include <mlpslam/mlp/model.hpp>
#include <mlpslam/random.hpp>

#include <cmath>
#include <cstddef>
#include <vector>

namespace mlpslam::test {

/// A model of the given widths with He-scaled normal weights, small biases and a normaliser that
/// log1p-scales every other feature.
inline MlpModel random_mlp(const std::vector<std::size_t>& sizes, std::uint64_t seed) {
    Rng rng(seed);
    MlpModel m = MlpModel::zeros(sizes);
    for (auto& l : m.layers) {
        const double s = std::sqrt(2.0 / static_cast<double>(l.inputs));
        for (auto& w : l.weights) w = static_cast<float>(s * rng.normal());
        for (auto& b : l.bias) b = static_cast<float>(0.1 * rng.normal());
    }
    for (std::size_t d = 0; d < sizes[0]; ++d) {
        m.normalizer.scaling[d] = d % 2 == 0 ? FeatureScaling::Log1p : FeatureScaling::Raw;
        m.normalizer.mean[d] = static_cast<float>(d % 2 == 0 ? 1.5 : 0.3 * rng.normal());
        m.normalizer.stddev[d] = static_cast<float>(0.5 + rng.uniform());
    }
    m.trained_on = "random test model";
    return m;
}

/// `count` points of `dims` features: log1p-scaled rows hold heavy-tailed positive values
/// (exp of a normal, up to ~1e5), the others normal values.
inline FeatureBatch random_features(std::size_t dims, std::size_t count, std::uint64_t seed) {
    Rng rng(seed);
    FeatureBatch b(dims, count);
    for (std::size_t d = 0; d < dims; ++d)
        for (std::size_t i = 0; i < count; ++i)
            b(d, i) = d % 2 == 0 ? static_cast<float>(std::exp(2.5 * rng.normal())) : static_cast<float>(rng.normal());
    return b;
}

}  // namespace mlpslam::test
