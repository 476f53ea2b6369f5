#pragma once
/// @file statistics.hpp
/// Order statistics of a sample: median and quantiles (linear interpolation between order
/// statistics, NumPy's default), in place and without allocation.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <span>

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

/// The median of `values` (reorders them); NaN when empty.
template <class T>
[[nodiscard]] double median_in_place(std::span<T> values) noexcept {
    return quantile_in_place(values, 0.5);
}

}  // namespace mlpslam
