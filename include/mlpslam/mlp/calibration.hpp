#pragma once
/// @file mlp/calibration.hpp
/// Calibration of the MLP's probabilities: temperature scaling (Guo et al., "On Calibration of
/// Modern Neural Networks", ICML 2017) and the statistics of a reliability diagram.
///
/// Temperature scaling divides both logits by one T > 0 before the softmax. It changes no argmax,
/// so the labels at threshold 0.5 stay the same, and it is fitted by minimising the mean negative
/// log-likelihood of softmax(logits / T) on a labelled validation set (the part of the split that
/// picked the training epoch; never the test part). For two classes softmax(l / T)[1] =
/// sigmoid((l1 - l0) / T) and the NLL is convex in 1 / T (logistic regression through the origin
/// on the margin l1 - l0), so it is unimodal in log T: a golden-section search on log T over
/// [kMlpMinTemperature, kMlpMaxTemperature] finds its minimum, deterministically, in double.
///
/// Every function reads the logits class-major as MlpClassifier::logits and
/// MlpBatchClassifier::logits write them: logits[c * n + i] is logit c of point i, 2 n values
/// for n labels (0 static, 1 dynamic).

#include <mlpslam/error.hpp>
#include <mlpslam/mlp/model.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// One bin of a reliability diagram: the points whose predicted p(dynamic) lies in [lower, upper)
/// (the last bin also holds p = 1).
struct ReliabilityBin {
    double lower = 0.0;
    double upper = 0.0;
    std::size_t count = 0;
    double mean_predicted = std::numeric_limits<double>::quiet_NaN();    ///< mean p(dynamic) of its points; NaN when empty
    double observed_dynamic = std::numeric_limits<double>::quiet_NaN();  ///< fraction of them labelled dynamic; NaN when empty
};

/// How well the probabilities softmax(logits / T)[1] match the labels of a set of points.
struct CalibrationStats {
    double temperature = 1.0;   ///< the T the probabilities were computed with
    std::size_t count = 0;      ///< points
    std::size_t dynamic = 0;    ///< of them labelled dynamic
    double nll = 0.0;           ///< mean negative log-likelihood of the labels, nats
    double brier = 0.0;         ///< mean (p - y)^2
    double ece = 0.0;           ///< expected calibration error: sum over bins of count / n |mean_predicted - observed_dynamic|
    double mce = 0.0;           ///< maximum calibration error: the largest |mean_predicted - observed_dynamic| of a non-empty bin
    std::vector<ReliabilityBin> bins;
};

/// The result of fit_temperature.
struct TemperatureFit {
    double temperature = 1.0;  ///< the fitted T
    double nll_before = 0.0;   ///< mean NLL at T = 1
    double nll_after = 0.0;    ///< mean NLL at the fitted T
    bool at_bound = false;     ///< the minimum lies at a bound of [kMlpMinTemperature, kMlpMaxTemperature]
                               ///< (logits that carry no information, or separate the set perfectly)
    std::size_t evaluations = 0;  ///< NLL evaluations of the search
};

namespace detail {

/// log(1 + exp(x)) without overflow.
[[nodiscard]] inline double softplus(double x) noexcept { return std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x))); }

/// Checks a calibration set: n > 0 labels of 0 or 1, 2 n finite logits; with `both_classes`,
/// at least one point of each class.
/// @throws InvalidArgument naming `what` and the first offending row (0-based) otherwise.
inline void check_calibration_set(std::span<const float> logits, std::span<const std::uint8_t> labels,
                                  const char* what, bool both_classes) {
    const std::size_t n = labels.size();
    if (n == 0) throw InvalidArgument(std::string(what) + ": no points");
    if (logits.size() != 2 * n)
        throw InvalidArgument(std::string(what) + ": " + std::to_string(logits.size()) + " logits for " +
                              std::to_string(n) + " labels, expected " + std::to_string(2 * n) + " (class-major)");
    std::size_t dynamic = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (labels[i] > 1)
            throw InvalidArgument(std::string(what) + ": row " + std::to_string(i) + " has label " +
                                  std::to_string(labels[i]) + ", expected 0 or 1");
        if (!std::isfinite(logits[i]) || !std::isfinite(logits[n + i]))
            throw InvalidArgument(std::string(what) + ": row " + std::to_string(i) + " has a logit that is not finite (" +
                                  std::to_string(logits[i]) + ", " + std::to_string(logits[n + i]) + ")");
        dynamic += labels[i];
    }
    if (both_classes && (dynamic == 0 || dynamic == n))
        throw InvalidArgument(std::string(what) + ": needs points of both classes, got " + std::to_string(n - dynamic) +
                              " static and " + std::to_string(dynamic) + " dynamic");
}

/// Mean NLL of the labels under sigmoid((l1 - l0) * inv_t), summed in row order.
[[nodiscard]] inline double mean_nll(std::span<const float> logits, std::span<const std::uint8_t> labels,
                                     double inv_t) noexcept {
    const std::size_t n = labels.size();
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double s = (static_cast<double>(logits[n + i]) - static_cast<double>(logits[i])) * inv_t;
        sum += softplus(labels[i] ? -s : s);
    }
    return sum / static_cast<double>(n);
}

}  // namespace detail

/// The calibration statistics of softmax(logits / temperature)[1] against `labels`, with
/// `bins` equal-width bins of predicted p(dynamic) on [0, 1]. A set of one class is allowed.
/// @throws InvalidArgument for an empty set, 2 n logits not matching n labels, a label other
/// than 0 or 1, a logit that is not finite (naming the row), bins = 0, or a temperature that is
/// not finite and > 0.
[[nodiscard]] inline CalibrationStats calibration_stats(std::span<const float> logits,
                                                        std::span<const std::uint8_t> labels,
                                                        double temperature = 1.0, std::size_t bins = 10) {
    detail::check_calibration_set(logits, labels, "calibration_stats", false);
    if (bins == 0) throw InvalidArgument("calibration_stats: needs at least one bin");
    if (!(std::isfinite(temperature) && temperature > 0.0))
        throw InvalidArgument("calibration_stats: temperature must be finite and > 0, got " + std::to_string(temperature));
    const std::size_t n = labels.size();
    CalibrationStats st;
    st.temperature = temperature;
    st.count = n;
    std::vector<double> sum_p(bins, 0.0);
    std::vector<std::size_t> count(bins, 0), dynamic(bins, 0);
    double nll = 0.0, brier = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double s = (static_cast<double>(logits[n + i]) - static_cast<double>(logits[i])) / temperature;
        const double p = 1.0 / (1.0 + std::exp(-s));
        const int y = labels[i];
        nll += detail::softplus(y ? -s : s);
        brier += (p - y) * (p - y);
        const auto b = std::min(bins - 1, static_cast<std::size_t>(p * static_cast<double>(bins)));
        sum_p[b] += p;
        ++count[b];
        dynamic[b] += static_cast<std::size_t>(y);
        st.dynamic += static_cast<std::size_t>(y);
    }
    st.nll = nll / static_cast<double>(n);
    st.brier = brier / static_cast<double>(n);
    for (std::size_t b = 0; b < bins; ++b) {
        ReliabilityBin bin;
        bin.lower = static_cast<double>(b) / static_cast<double>(bins);
        bin.upper = static_cast<double>(b + 1) / static_cast<double>(bins);
        bin.count = count[b];
        if (count[b] > 0) {
            bin.mean_predicted = sum_p[b] / static_cast<double>(count[b]);
            bin.observed_dynamic = static_cast<double>(dynamic[b]) / static_cast<double>(count[b]);
            const double gap = std::abs(bin.mean_predicted - bin.observed_dynamic);
            st.ece += static_cast<double>(count[b]) / static_cast<double>(n) * gap;
            st.mce = std::max(st.mce, gap);
        }
        st.bins.push_back(bin);
    }
    return st;
}

/// Fits the temperature T in [kMlpMinTemperature, kMlpMaxTemperature] that minimises the mean
/// NLL of softmax(logits / T) on the labelled set: golden-section search on log T until the
/// bracket is narrower than 1e-9 in log T (deterministic: the same set gives the same T).
/// @throws InvalidArgument for an empty set or one without both classes, 2 n logits not matching
/// n labels, a label other than 0 or 1, or a logit that is not finite (naming the row).
[[nodiscard]] inline TemperatureFit fit_temperature(std::span<const float> logits, std::span<const std::uint8_t> labels) {
    detail::check_calibration_set(logits, labels, "fit_temperature", true);
    TemperatureFit fit;
    auto nll_at = [&](double log_t) {
        ++fit.evaluations;
        return detail::mean_nll(logits, labels, std::exp(-log_t));
    };
    const double lo0 = std::log(static_cast<double>(kMlpMinTemperature));
    const double hi0 = std::log(static_cast<double>(kMlpMaxTemperature));
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;  // 1 / golden ratio
    double a = lo0, b = hi0;
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = nll_at(c), fd = nll_at(d);
    while (b - a > 1e-9) {
        if (fc <= fd) {  // the minimum is in [a, d]
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = nll_at(c);
        } else {  // in [c, b]
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = nll_at(d);
        }
    }
    double log_t = 0.5 * (a + b), best = nll_at(log_t);
    // the bounds themselves, where a monotone NLL leaves the bracket
    for (double edge : {lo0, hi0})
        if (const double f = nll_at(edge); f < best) best = f, log_t = edge;
    fit.temperature = std::exp(log_t);
    fit.nll_after = best;
    fit.nll_before = detail::mean_nll(logits, labels, 1.0);
    fit.at_bound = log_t - lo0 < 1e-6 || hi0 - log_t < 1e-6;
    return fit;
}

/// `model` with the operating point: temperature `temperature` (rounded to float) and, when
/// given, decision threshold `threshold` (none: the model's threshold stays as it is).
/// @throws InvalidArgument as MlpModel::validate for a temperature or threshold out of range.
[[nodiscard]] inline MlpModel with_operating_point(MlpModel model, double temperature, std::optional<float> threshold = {}) {
    model.temperature = static_cast<float>(temperature);
    if (threshold) model.threshold = threshold;
    model.validate();
    return model;
}

}  // namespace mlpslam
