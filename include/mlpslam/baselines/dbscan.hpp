#pragma once
/// @file baselines/dbscan.hpp
/// DBSCAN on sorted 1-D values (a box's depths), the clustering step of CfpLike.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <span>

namespace mlpslam {

/// Cluster id a 1-D DBSCAN gives a noise point.
inline constexpr int kDbscanNoise = -1;

/// DBSCAN on values sorted ascending (one box's depths), O(n) after the caller's sort: the
/// eps-neighbourhood of a point is a contiguous window, found with two pointers. A point is core
/// when its window (itself included, as scikit-learn counts) holds at least min_pts values;
/// neighbouring core points (gap <= eps) share a cluster; a non-core point within eps of a core
/// point joins the nearer one's cluster (the lower on a tie: the classic algorithm leaves this
/// order-dependent); the rest is noise. Writes cluster ids 0, 1, ... in ascending value order, or
/// kDbscanNoise, into `cluster` (size >= sorted.size()) and returns the number of clusters.
inline std::size_t dbscan_1d(std::span<const float> sorted, double eps, std::size_t min_pts,
                             std::span<int> cluster) noexcept {
    const std::size_t n = sorted.size();
    assert(cluster.size() >= n);
    assert(std::is_sorted(sorted.begin(), sorted.end()));
    // pass 1: core flags (cluster[i] = 0 core / noise marker)
    std::size_t lo = 0, hi = 0;  // window [lo, hi)
    for (std::size_t i = 0; i < n; ++i) {
        while (sorted[i] - sorted[lo] > eps) ++lo;
        if (hi < i + 1) hi = i + 1;
        while (hi < n && sorted[hi] - sorted[i] <= eps) ++hi;
        cluster[i] = (hi - lo >= min_pts) ? 0 : kDbscanNoise;
    }
    // pass 2: number the chains of core points
    std::size_t clusters = 0;
    std::ptrdiff_t last_core = -1;
    for (std::size_t i = 0; i < n; ++i) {
        if (cluster[i] == kDbscanNoise) continue;
        if (last_core < 0 || sorted[i] - sorted[static_cast<std::size_t>(last_core)] > eps) ++clusters;
        cluster[i] = static_cast<int>(clusters - 1);
        last_core = static_cast<std::ptrdiff_t>(i);
    }
    if (clusters == 0) return 0;
    // pass 3: each run of non-core points between two cores joins the nearer core within eps
    std::ptrdiff_t prev = -1;
    std::size_t i = 0;
    while (i < n) {
        if (cluster[i] != kDbscanNoise) {
            prev = static_cast<std::ptrdiff_t>(i);
            ++i;
            continue;
        }
        // run of non-core points [i, j)
        std::size_t j = i;
        while (j < n && cluster[j] == kDbscanNoise) ++j;
        const std::ptrdiff_t next = j < n ? static_cast<std::ptrdiff_t>(j) : -1;
        const int prev_id = prev >= 0 ? cluster[static_cast<std::size_t>(prev)] : kDbscanNoise;
        const int next_id = next >= 0 ? cluster[static_cast<std::size_t>(next)] : kDbscanNoise;
        for (std::size_t k = i; k < j; ++k) {
            const double dl = prev >= 0 ? sorted[k] - sorted[static_cast<std::size_t>(prev)] : HUGE_VAL;
            const double dr = next >= 0 ? sorted[static_cast<std::size_t>(next)] - sorted[k] : HUGE_VAL;
            if (dl <= eps && dl <= dr) cluster[k] = prev_id;
            else if (dr <= eps) cluster[k] = next_id;
        }
        i = j;
    }
    return clusters;
}

}  // namespace mlpslam
