#pragma once
// Helpers shared by the MLP tests: random models and random feature batches from mlpslam::Rng.

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/mlp/model.hpp>
#include <mlpslam/random.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace mlpslam::test {

/// The weights file text write_mlp writes for `m`.
inline std::string weights_text(const MlpModel& m) {
    std::ostringstream s;
    write_mlp(s, m);
    return s.str();
}

/// The DataError message parse_mlp gives for `text` (read as "model.txt"), or "no error".
inline std::string weights_parse_error(const std::string& text) {
    std::istringstream in(text);
    try {
        (void)parse_mlp(in, "model.txt");
    } catch (const DataError& e) {
        return e.what();
    }
    return "no error";
}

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

/// A labelled feature set: (e_I, e_D, e_Re) rows and labels.
struct ToyFeatureSet {
    FeatureBatch x;
    std::vector<std::uint8_t> y;
};

/// Linearly separable in log1p(e_Re): static e_Re in [0, 5] px^2, dynamic in [50, 5000];
/// e_I and e_D are the same noise for both classes.
inline ToyFeatureSet separable_toy_set(std::size_t count, std::uint64_t seed) {
    Rng rng(seed);
    ToyFeatureSet s{FeatureBatch(3, count), std::vector<std::uint8_t>(count)};
    for (std::size_t i = 0; i < count; ++i) {
        const bool dynamic = i % 2 == 1;
        s.y[i] = dynamic ? 1 : 0;
        s.x(0, i) = static_cast<float>(400.0 * rng.uniform());
        s.x(1, i) = static_cast<float>(std::abs(rng.normal()));
        s.x(2, i) = static_cast<float>(dynamic ? std::exp(rng.uniform(std::log(50.0), std::log(5000.0))) : 5.0 * rng.uniform());
    }
    return s;
}

/// Noisy and heavy-tailed like the real drive (docs/results.md): e_Re lognormal with a static
/// median of 2.4 px^2 and a dynamic median of 20 px^2 (the classes overlap: about 85 % is the best
/// achievable accuracy), 3 % of static points are mismatches with e_Re up to 3e5 px^2 and large
/// e_I and e_D, e_D is blind (same distribution in both classes), e_I is noise.
inline ToyFeatureSet noisy_toy_set(std::size_t count, std::uint64_t seed) {
    Rng rng(seed);
    ToyFeatureSet s{FeatureBatch(3, count), std::vector<std::uint8_t>(count)};
    for (std::size_t i = 0; i < count; ++i) {
        const bool dynamic = rng.uniform() < 0.5;
        s.y[i] = dynamic ? 1 : 0;
        const bool mismatch = !dynamic && rng.uniform() < 0.03;
        s.x(0, i) = static_cast<float>(mismatch ? 3000.0 * rng.uniform() : std::exp(1.5 * rng.normal() + 3.0));
        s.x(1, i) = static_cast<float>(mismatch ? 50.0 * rng.uniform() : std::abs(0.8 * rng.normal()));
        const double re = mismatch ? std::exp(rng.uniform(std::log(1e3), std::log(3e5)))
                                   : std::exp((dynamic ? std::log(20.0) : std::log(2.4)) + 1.1 * rng.normal());
        s.x(2, i) = static_cast<float>(re);
    }
    return s;
}

/// The points of `s` at indices [begin, end).
inline ToyFeatureSet slice(const ToyFeatureSet& s, std::size_t begin, std::size_t end) {
    ToyFeatureSet out{FeatureBatch(s.x.dims(), end - begin), std::vector<std::uint8_t>(s.y.begin() + static_cast<std::ptrdiff_t>(begin),
                                                                                      s.y.begin() + static_cast<std::ptrdiff_t>(end))};
    for (std::size_t d = 0; d < s.x.dims(); ++d)
        for (std::size_t i = begin; i < end; ++i) out.x(d, i - begin) = s.x(d, i);
    return out;
}

}  // namespace mlpslam::test
