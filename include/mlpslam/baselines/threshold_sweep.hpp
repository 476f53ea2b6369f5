#pragma once
/// @file baselines/threshold_sweep.hpp
/// The accuracy-maximising threshold sweep that tunes every rule on a training split.

#include <mlpslam/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Which side of a threshold a fit may call dynamic.
enum class ThresholdSide : std::uint8_t {
    Above,   ///< dynamic when value > threshold
    Below,   ///< dynamic when value <= threshold
    Either,  ///< whichever is more accurate (Above on a tie)
};

/// A one-feature rule: dynamic when value > threshold (dynamic_above) or value <= threshold.
struct ThresholdRule {
    double threshold = 0.0;
    bool dynamic_above = true;
    double accuracy = 0.0;  ///< on the data it was fitted to

    [[nodiscard]] bool is_dynamic(double v) const noexcept { return dynamic_above ? v > threshold : v <= threshold; }
};

namespace detail {

/// A cut between sorted values a < b that `v > t` separates exactly: the midpoint, or a itself
/// when a and b are adjacent floating-point numbers.
[[nodiscard]] inline double cut_between(double a, double b) noexcept {
    const double t = a + 0.5 * (b - a);
    return (t >= a && t < b) ? t : a;
}

/// Threshold below every value (so `v > t` holds for all): one unit below the minimum.
[[nodiscard]] inline double cut_below(double lowest) noexcept { return lowest - std::max(1.0, std::abs(lowest) * 1e-3); }
/// Threshold at the maximum (so `v > t` holds for none).
[[nodiscard]] inline double cut_above(double highest) noexcept { return highest; }

/// Best cuts of a sorted sweep, for both sides.
struct SweepResult {
    std::size_t correct_above = 0;  ///< most points right with "dynamic above"
    double threshold_above = 0.0;
    std::size_t correct_below = 0;  ///< most points right with "dynamic below"
    double threshold_below = 0.0;
};

/// Sweep over sorted (value, label) pairs. Cut k puts the k lowest values below the threshold;
/// cuts fall only between distinct values (ties stay on one side). With "dynamic above", cut k
/// gets static_below(k) + dynamic_above(k) right; "dynamic below" gets the complement. The
/// lowest-threshold best cut wins ties, so the fit is deterministic.
template <class Pair>
[[nodiscard]] SweepResult sweep_sorted(std::span<const Pair> sorted) noexcept {
    SweepResult r;
    const std::size_t n = sorted.size();
    if (n == 0) return r;
    std::size_t dynamic_total = 0;
    for (const auto& p : sorted) dynamic_total += p.label != 0;
    std::size_t static_below = 0, dynamic_below = 0;
    // cut 0: everything above
    r.correct_above = dynamic_total;
    r.threshold_above = cut_below(sorted.front().value);
    r.correct_below = n - dynamic_total;
    r.threshold_below = r.threshold_above;
    for (std::size_t k = 0; k < n;) {
        const double v = sorted[k].value;
        while (k < n && sorted[k].value == v) {
            if (sorted[k].label != 0) ++dynamic_below; else ++static_below;
            ++k;
        }
        const std::size_t above = static_below + (dynamic_total - dynamic_below);
        const std::size_t below = n - above;
        const double t = k < n ? cut_between(v, sorted[k].value) : cut_above(v);
        if (above > r.correct_above) r.correct_above = above, r.threshold_above = t;
        if (below > r.correct_below) r.correct_below = below, r.threshold_below = t;
    }
    return r;
}

struct ValueLabel {
    double value;
    std::uint8_t label;
};

}  // namespace detail

/// Fits the threshold on `values` that maximises accuracy against `labels` (non-zero = dynamic)
/// by one sort and one sweep: O(n log n). The threshold lies between two distinct values (their
/// midpoint), below the minimum, or at the maximum; equal values are never split. Among equally
/// accurate cuts the lowest threshold wins, and Above wins over Below.
///
/// Why accuracy and not F1: the evaluation splits are balanced 1:1, so accuracy is balanced
/// accuracy; maximising F1 instead drifts to "everything dynamic" (recall 1, precision 0.5,
/// F1 66.7 at 50 % accuracy) for any weak feature, e_D on the real drive for one
/// (docs/results.md).
/// @throws InvalidArgument when the sizes differ, there are no values, or a value is not finite.
[[nodiscard]] inline ThresholdRule fit_threshold_max_accuracy(std::span<const float> values,
                                                              std::span<const std::uint8_t> labels,
                                                              ThresholdSide side = ThresholdSide::Either) {
    if (values.size() != labels.size())
        throw InvalidArgument("fit_threshold_max_accuracy: " + std::to_string(values.size()) + " values but " +
                              std::to_string(labels.size()) + " labels");
    if (values.empty()) throw InvalidArgument("fit_threshold_max_accuracy: no values");
    std::vector<detail::ValueLabel> sorted(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i]))
            throw InvalidArgument("fit_threshold_max_accuracy: value " + std::to_string(i) + " is not finite");
        sorted[i] = {values[i], labels[i]};
    }
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.value < b.value; });
    const auto r = detail::sweep_sorted<detail::ValueLabel>(sorted);
    const double n = static_cast<double>(values.size());
    const bool above =
        side == ThresholdSide::Above || (side == ThresholdSide::Either && r.correct_above >= r.correct_below);
    if (above) return {r.threshold_above, true, static_cast<double>(r.correct_above) / n};
    return {r.threshold_below, false, static_cast<double>(r.correct_below) / n};
}
}  // namespace mlpslam
