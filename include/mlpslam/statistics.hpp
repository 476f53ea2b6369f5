#pragma once
/// @file statistics.hpp
/// Order statistics of a sample: the median, the upper median and quantiles (linear interpolation
/// between order statistics, NumPy's default), in place and without allocation, and the summary
/// of a sample (SampleStats: n, median, quartiles, min, max). The one place the library computes them.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <span>
#include <vector>

namespace mlpslam {

/// The q-quantile (0 <= q <= 1) of `values`, interpolating linearly between the two nearest
/// order statistics (q = 0.5: the median, the mean of the middle two for an even count).
/// Reorders `values`; NaN for an empty span or q outside [0, 1].
template <class T>
[[nodiscard]] double quantile_in_place(std::span<T> values, double q) noexcept {
    const std::size_t n = values.size();
    if (n == 0 || !(q >= 0.0 && q <= 1.0)) return std::numeric_limits<double>::quiet_NaN();
    const double pos = q * static_cast<double>(n - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const double frac = pos - static_cast<double>(lo);
    const auto lo_it = values.begin() + static_cast<std::ptrdiff_t>(lo);
    std::nth_element(values.begin(), lo_it, values.end());
    const double lower = static_cast<double>(*lo_it);
    if (frac == 0.0 || lo + 1 >= n) return lower;
    const double upper = static_cast<double>(*std::min_element(lo_it + 1, values.end()));
    return lower + frac * (upper - lower);
}

/// The median of `values`: the middle value, or 0.5 (a + b) of the two middle ones a <= b for an
/// even count (NumPy's median). Reorders `values`; NaN when empty.
template <class T>
[[nodiscard]] double median_in_place(std::span<T> values) noexcept {
    const std::size_t n = values.size();
    if (n == 0) return std::numeric_limits<double>::quiet_NaN();
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(values.begin(), mid, values.end());
    const double upper = static_cast<double>(*mid);
    if (n % 2 == 1) return upper;
    const double lower = static_cast<double>(*std::max_element(values.begin(), mid));
    return 0.5 * (lower + upper);
}

/// The median of a copy of `values` (they stay as they are; the copy allocates); NaN when empty.
template <class T>
[[nodiscard]] double median_of(std::vector<T> values) {
    return median_in_place(std::span<T>(values));
}

/// The upper median of `values`: element n / 2 in sorted order (the middle one, or the larger of
/// the two middle ones). Reorders `values`; T{} when empty.
template <class T>
[[nodiscard]] T upper_median_in_place(std::span<T> values) noexcept {
    if (values.empty()) return T{};
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
}

/// Order statistics of a sample (NaN for every value of an empty one).
struct SampleStats {
    std::size_t n = 0;
    double median = std::numeric_limits<double>::quiet_NaN();
    double q1 = std::numeric_limits<double>::quiet_NaN();  ///< first quartile (linear interpolation)
    double q3 = std::numeric_limits<double>::quiet_NaN();  ///< third quartile
    double min = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
};

/// The order statistics of `values` (they are copied; NaN values are left out).
[[nodiscard]] inline SampleStats sample_stats(std::vector<double> values) {
    std::erase_if(values, [](double v) { return std::isnan(v); });
    SampleStats s;
    s.n = values.size();
    if (values.empty()) return s;
    s.median = median_of(values);
    s.q1 = quantile_in_place(std::span<double>(values), 0.25);
    s.q3 = quantile_in_place(std::span<double>(values), 0.75);
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    s.min = *lo, s.max = *hi;
    return s;
}

}  // namespace mlpslam
