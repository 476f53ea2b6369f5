#pragma once
/// @file classify/metrics.hpp
/// Classification metrics with dynamic as the positive class: confusion matrix, accuracy,
/// precision, recall, F1, ROC curve and its area.

#include <mlpslam/error.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Counts of a binary classification, dynamic (1) positive. Ratios with an empty denominator are 0.
struct ConfusionMatrix {
    std::size_t true_positive = 0;   ///< dynamic predicted dynamic
    std::size_t false_positive = 0;  ///< static predicted dynamic
    std::size_t true_negative = 0;   ///< static predicted static
    std::size_t false_negative = 0;  ///< dynamic predicted static

    /// Adds one (truth, prediction) pair; any non-zero value counts as dynamic.
    constexpr void add(std::uint8_t truth, std::uint8_t predicted) noexcept {
        const bool t = truth != 0, p = predicted != 0;
        if (t && p) ++true_positive;
        else if (!t && p) ++false_positive;
        else if (!t) ++true_negative;
        else ++false_negative;
    }
    [[nodiscard]] constexpr std::size_t total() const noexcept {
        return true_positive + false_positive + true_negative + false_negative;
    }
    [[nodiscard]] constexpr double accuracy() const noexcept {
        return ratio(true_positive + true_negative, total());
    }
    [[nodiscard]] constexpr double precision() const noexcept {
        return ratio(true_positive, true_positive + false_positive);
    }
    [[nodiscard]] constexpr double recall() const noexcept {
        return ratio(true_positive, true_positive + false_negative);
    }
    /// F1 = 2 TP / (2 TP + FP + FN).
    [[nodiscard]] constexpr double f1() const noexcept {
        return ratio(2 * true_positive, 2 * true_positive + false_positive + false_negative);
    }
    /// Mean of the recalls of both classes.
    [[nodiscard]] constexpr double balanced_accuracy() const noexcept {
        return 0.5 * (recall() + ratio(true_negative, true_negative + false_positive));
    }

private:
    static constexpr double ratio(std::size_t a, std::size_t b) noexcept {
        return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
    }
};

/// Confusion matrix of `predicted` against `truth`.
/// @throws InvalidArgument when the sizes differ.
[[nodiscard]] inline ConfusionMatrix confusion_matrix(std::span<const std::uint8_t> truth,
                                                      std::span<const std::uint8_t> predicted) {
    if (truth.size() != predicted.size())
        throw InvalidArgument("confusion_matrix: " + std::to_string(truth.size()) + " truths but " +
                              std::to_string(predicted.size()) + " predictions");
    ConfusionMatrix m;
    for (std::size_t i = 0; i < truth.size(); ++i) m.add(truth[i], predicted[i]);
    return m;
}

/// One point of a ROC curve: predicting dynamic when score > threshold.
struct RocPoint {
    double threshold = 0.0;
    double false_positive_rate = 0.0;
    double true_positive_rate = 0.0;
};

/// ROC curve of `scores` (higher = more dynamic) against `truth`, from (0, 0) to (1, 1), one
/// point per distinct score. Non-finite scores are treated as the lowest. Empty classes give
/// rates of 0.
/// @throws InvalidArgument when the sizes differ.
[[nodiscard]] inline std::vector<RocPoint> roc_curve(std::span<const std::uint8_t> truth, std::span<const float> scores) {
    if (truth.size() != scores.size())
        throw InvalidArgument("roc_curve: " + std::to_string(truth.size()) + " truths but " +
                              std::to_string(scores.size()) + " scores");
    auto key = [&](std::size_t i) { return std::isfinite(scores[i]) ? static_cast<double>(scores[i]) : -HUGE_VAL; };
    std::vector<std::size_t> order(truth.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
    std::size_t positives = 0;
    for (auto t : truth) positives += t != 0;
    const std::size_t negatives = truth.size() - positives;
    auto rate = [](std::size_t a, std::size_t b) { return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b); };
    std::vector<RocPoint> curve;
    curve.push_back({HUGE_VAL, 0.0, 0.0});
    std::size_t tp = 0, fp = 0;
    for (std::size_t k = 0; k < order.size();) {
        const double s = key(order[k]);
        while (k < order.size() && key(order[k]) == s) {
            if (truth[order[k]] != 0) ++tp; else ++fp;
            ++k;
        }
        curve.push_back({s, rate(fp, negatives), rate(tp, positives)});
    }
    return curve;
}

/// Area under a ROC curve (trapezoids; ties count one half).
[[nodiscard]] inline double roc_auc(std::span<const RocPoint> curve) noexcept {
    double area = 0.0;
    for (std::size_t k = 1; k < curve.size(); ++k)
        area += (curve[k].false_positive_rate - curve[k - 1].false_positive_rate) *
                (curve[k].true_positive_rate + curve[k - 1].true_positive_rate) * 0.5;
    return area;
}

}  // namespace mlpslam
