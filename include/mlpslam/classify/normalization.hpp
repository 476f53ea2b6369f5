#pragma once
/// @file classify/normalization.hpp
/// The feature transform every learned classifier applies, and every method shares:
/// optional log1p per feature, then z-score with the training split's mean and standard deviation.

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// How a feature is transformed before the z-score.
enum class FeatureScaling : std::uint8_t {
    Raw,    ///< v
    Log1p,  ///< log(1 + max(v, 0)): tames e_Re's heavy tail (docs/mlp.md, normalisation)
};

/// "raw" or "log1p".
[[nodiscard]] constexpr std::string_view to_string(FeatureScaling s) noexcept {
    return s == FeatureScaling::Raw ? "raw" : "log1p";
}

/// Parses "raw" or "log1p".
/// @throws InvalidArgument for anything else.
[[nodiscard]] inline FeatureScaling parse_feature_scaling(std::string_view s) {
    if (s == "raw") return FeatureScaling::Raw;
    if (s == "log1p") return FeatureScaling::Log1p;
    throw InvalidArgument("feature scaling must be 'raw' or 'log1p', got '" + std::string(s) + "'");
}

/// Applies the scaling of one feature to one value.
[[nodiscard]] inline float scale_feature(FeatureScaling s, float v) noexcept {
    return s == FeatureScaling::Log1p ? std::log1p(v > 0.0f ? v : 0.0f) : v;
}

/// The raw value whose scaled value is `scaled` (inverse of scale_feature on its range).
[[nodiscard]] inline double unscale_feature(FeatureScaling s, double scaled) noexcept {
    return s == FeatureScaling::Log1p ? std::expm1(scaled) : scaled;
}

/// Names of the three error rows in the paper's order (e_I, e_D, e_Re): what model files,
/// tables and JSON call them.
inline constexpr std::array<std::string_view, kErrorFeatureCount> kErrorFeatureNames{"e_I", "e_D", "e_Re"};

/// The scaling of each of the three error rows (e_I, e_D, e_Re).
using ErrorScaling = std::array<FeatureScaling, kErrorFeatureCount>;

/// mlpslam's default transform (log1p on e_I and e_Re, e_D raw) or every error raw.
[[nodiscard]] constexpr ErrorScaling error_scaling(FeatureScaling s) noexcept {
    if (s == FeatureScaling::Raw) return {FeatureScaling::Raw, FeatureScaling::Raw, FeatureScaling::Raw};
    return {FeatureScaling::Log1p, FeatureScaling::Raw, FeatureScaling::Log1p};
}

/// Per-feature scaling and z-score: v' = (scale(v) - mean) / stddev.
struct FeatureNormalizer {
    std::vector<FeatureScaling> scaling;  ///< one entry per feature
    std::vector<float> mean;              ///< of the scaled training values
    std::vector<float> stddev;            ///< of the scaled training values (> 0; 1 for a constant feature)

    [[nodiscard]] std::size_t dims() const noexcept { return scaling.size(); }

    /// The paper's preset for (e_I, e_D, e_Re): log1p on e_I and e_Re, e_D raw (mlpslam's default),
    /// or every feature raw when `paper_plain_zscore` (the paper's own plain z-score).
    [[nodiscard]] static std::vector<FeatureScaling> error_feature_scaling(bool paper_plain_zscore = false) {
        if (paper_plain_zscore) return {FeatureScaling::Raw, FeatureScaling::Raw, FeatureScaling::Raw};
        return {FeatureScaling::Log1p, FeatureScaling::Raw, FeatureScaling::Log1p};
    }

    /// Fits mean and stddev (population) of the scaled features over all points of `x`.
    /// @throws InvalidArgument when scaling.size() != x.dims, x is empty, or a value is not finite.
    static FeatureNormalizer fit(FeatureView x, std::vector<FeatureScaling> scaling) {
        if (scaling.size() != x.dims)
            throw InvalidArgument("FeatureNormalizer::fit: " + std::to_string(scaling.size()) + " scalings for " +
                                  std::to_string(x.dims) + " features");
        if (x.count == 0) throw InvalidArgument("FeatureNormalizer::fit: no points");
        FeatureNormalizer n;
        n.scaling = std::move(scaling);
        n.mean.resize(x.dims);
        n.stddev.resize(x.dims);
        for (std::size_t d = 0; d < x.dims; ++d) {
            double sum = 0.0, sum2 = 0.0;
            for (float v : x.row(d)) {
                if (!std::isfinite(v))
                    throw InvalidArgument("FeatureNormalizer::fit: feature " + std::to_string(d) + " holds a non-finite value");
                const double s = scale_feature(n.scaling[d], v);
                sum += s;
                sum2 += s * s;
            }
            const double m = sum / static_cast<double>(x.count);
            const double var = sum2 / static_cast<double>(x.count) - m * m;
            n.mean[d] = static_cast<float>(m);
            n.stddev[d] = var > 1e-12 ? static_cast<float>(std::sqrt(var)) : 1.0f;
        }
        return n;
    }

    /// Writes the normalised features of `x` into `out` (resized to x's shape).
    /// @throws InvalidArgument when x.dims != dims().
    void apply(FeatureView x, FeatureBatch& out) const {
        if (x.dims != dims())
            throw InvalidArgument("FeatureNormalizer::apply: input has " + std::to_string(x.dims) +
                                  " features, normaliser " + std::to_string(dims()));
        out.resize(x.dims, x.count);
        for (std::size_t d = 0; d < x.dims; ++d) {
            const auto in = x.row(d);
            const auto o = out.row(d);
            const float m = mean[d], inv = 1.0f / stddev[d];
            for (std::size_t i = 0; i < x.count; ++i) o[i] = (scale_feature(scaling[d], in[i]) - m) * inv;
        }
    }

    /// Normalises one value of feature d.
    [[nodiscard]] float apply_one(std::size_t d, float v) const noexcept {
        return (scale_feature(scaling[d], v) - mean[d]) / stddev[d];
    }
};

}  // namespace mlpslam
