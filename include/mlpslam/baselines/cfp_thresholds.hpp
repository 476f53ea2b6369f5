#pragma once
/// @file baselines/cfp_thresholds.hpp
/// The joint e_Re / e_D threshold fit of CfpLike on points whose object flags are known.

#include <mlpslam/baselines/threshold_sweep.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mlpslam {

/// How CfpLike combines its two thresholds on the object's points.
enum class CfpCombine : std::uint8_t {
    And,  ///< dynamic if e_Re > tau_Re and e_D > tau_D (CFP-SLAM's combination)
    Or,   ///< dynamic if e_Re > tau_Re or e_D > tau_D
};

/// Both thresholds of CfpLike (scaled space) and the training accuracy they reach.
struct CfpThresholds {
    double tau_re = 0.0;
    double tau_d = 0.0;
    double accuracy = 0.0;
};

/// Tunes tau_Re and tau_D on training points whose object flags are given (background points
/// are static whatever their errors): tau_D over up to `max_d_cuts` quantile cuts of the object
/// points' scaled e_D (plus "no e_D condition"), and for each, tau_Re exactly by the sorted sweep;
/// the most accurate pair wins (the first cut on a tie). `start` is kept where there is nothing
/// to cut. O(max_d_cuts x n) after one sort.
/// @throws InvalidArgument when sizes differ or there are no points.
[[nodiscard]] inline CfpThresholds fit_cfp_thresholds(FeatureView train, std::span<const std::uint8_t> is_object,
                                                      std::span<const std::uint8_t> labels, const ErrorScaling& scaling,
                                                      CfpCombine combine, CfpThresholds start,
                                                      std::size_t max_d_cuts = 128) {
    const std::size_t n = train.count;
    if (labels.size() != n || is_object.size() != n)
        throw InvalidArgument("fit_cfp_thresholds: features, object flags and labels differ in size");
    if (n == 0) throw InvalidArgument("fit_cfp_thresholds: no points");
    struct P {
        double value;  // scaled e_Re
        double d;      // scaled e_D
        std::uint8_t label;
    };
    std::vector<P> obj;
    std::size_t static_background = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_object[i]) {
            static_background += labels[i] == 0;
            continue;
        }
        obj.push_back({scale_feature(scaling[kReprojectionFeature], train(kReprojectionFeature, i)),
                       scale_feature(scaling[kEpipolarFeature], train(kEpipolarFeature, i)), labels[i]});
    }
    std::sort(obj.begin(), obj.end(), [](const P& a, const P& b) { return a.value < b.value; });
    // tau_D candidates: below everything (no condition), quantile cuts, at the maximum
    std::vector<double> ds;
    for (const auto& p : obj) ds.push_back(p.d);
    std::sort(ds.begin(), ds.end());
    std::vector<double> cuts;
    if (!ds.empty()) {
        cuts.push_back(detail::cut_below(ds.front()));
        const std::size_t m = std::min(max_d_cuts, ds.size());
        for (std::size_t q = 1; q < m; ++q) {
            const std::size_t k = q * ds.size() / m;
            if (k > 0 && ds[k - 1] < ds[k]) cuts.push_back(detail::cut_between(ds[k - 1], ds[k]));
        }
        cuts.push_back(detail::cut_above(ds.back()));
        cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    } else {
        cuts.push_back(start.tau_d);
    }
    std::size_t best = 0;
    double best_re = start.tau_re, best_d = start.tau_d;
    bool first = true;
    std::vector<detail::ValueLabel> subset;
    subset.reserve(obj.size());
    for (double cut : cuts) {
        // And: points with e_D <= cut are static; sweep e_Re on the others.
        // Or:  points with e_D > cut are dynamic; sweep e_Re on the others.
        std::size_t fixed_correct = static_background;
        subset.clear();
        for (const auto& p : obj) {
            const bool d = p.d > cut;
            if (combine == CfpCombine::And) {
                if (d) subset.push_back({p.value, p.label});
                else fixed_correct += p.label == 0;
            } else {
                if (!d) subset.push_back({p.value, p.label});
                else fixed_correct += p.label != 0;
            }
        }
        std::size_t correct = fixed_correct;
        double re = start.tau_re;
        if (!subset.empty()) {
            const auto r = detail::sweep_sorted<detail::ValueLabel>(subset);
            correct += r.correct_above;
            re = r.threshold_above;
        }
        if (first || correct > best) {
            best = correct, best_re = re, best_d = cut, first = false;
        }
    }
    return {best_re, best_d, static_cast<double>(best) / static_cast<double>(n)};
}

}  // namespace mlpslam
