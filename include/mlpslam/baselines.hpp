#pragma once
/// @file baselines.hpp
/// The rule-based classifiers the paper compares its MLP with (Table 1): EpipolarOnly (DS-SLAM's
/// e_D rule), PointSlotLike (an e_Re threshold, plus PointSLOT's per-object vote) and CfpLike
/// (1-D DBSCAN on a box's depths to drop background, then e_Re and e_D thresholds), and the
/// accuracy-maximising threshold sweep that tunes them on a training split.
///
/// Every rule reads the feature rows in the paper's order (row 0 e_I, 1 e_D, 2 e_Re; more rows
/// are ignored) and compares the value after the same FeatureScaling every method of an
/// evaluation uses, so its threshold lives in that space (log1p(px^2) for e_Re under log1p).
/// The thresholds a rule reports in raw units are the inverse transform of that threshold.

#include <mlpslam/box_context.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/normalization.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// The scaling of each of the three error rows (e_I, e_D, e_Re).
using ErrorScaling = std::array<FeatureScaling, kErrorFeatureCount>;

/// mlpslam's default transform (log1p on e_I and e_Re, e_D raw) or every error raw.
[[nodiscard]] constexpr ErrorScaling error_scaling(FeatureScaling s) noexcept {
    if (s == FeatureScaling::Raw) return {FeatureScaling::Raw, FeatureScaling::Raw, FeatureScaling::Raw};
    return {FeatureScaling::Log1p, FeatureScaling::Raw, FeatureScaling::Log1p};
}

/// The raw value whose scaled value is `scaled` (inverse of scale_feature on its range).
[[nodiscard]] inline double unscale_feature(FeatureScaling s, double scaled) noexcept {
    return s == FeatureScaling::Log1p ? std::expm1(scaled) : scaled;
}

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
/// F1 66.7 at 50 % accuracy) for any weak feature, e_D on the real drive for one (design
/// section 8).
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

/// DS-SLAM's rule: dynamic if e_D > tau_D. The default tau_D is DS-SLAM's 1 px.
class EpipolarOnly {
public:
    /// `scaling` is the evaluation's transform (only its e_D entry matters); `tau_d_px` is raw pixels.
    explicit EpipolarOnly(ErrorScaling scaling = error_scaling(FeatureScaling::Raw), double tau_d_px = 1.0) noexcept
        : scaling_(scaling[kEpipolarFeature]), tau_(scale_feature(scaling_, static_cast<float>(tau_d_px))) {}

    [[nodiscard]] std::size_t input_dims() const noexcept { return kErrorFeatureCount; }

    /// Tunes tau_D on a training split by the accuracy sweep (dynamic above the threshold).
    /// @throws InvalidArgument as fit_threshold_max_accuracy.
    void fit(FeatureView train, std::span<const std::uint8_t> labels) {
        std::vector<float> v(train.count);
        const auto row = train.row(kEpipolarFeature);
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = scale_feature(scaling_, row[i]);
        tau_ = fit_threshold_max_accuracy(v, labels, ThresholdSide::Above).threshold;
    }

    /// labels[i] = 1 when scaled e_D > tau_D.
    void classify(FeatureView f, std::span<std::uint8_t> labels) const noexcept {
        assert(f.dims >= kErrorFeatureCount && labels.size() >= f.count);
        const auto row = f.row(kEpipolarFeature);
        for (std::size_t i = 0; i < f.count; ++i) labels[i] = scale_feature(scaling_, row[i]) > tau_ ? 1 : 0;
    }
    /// Score = scaled e_D.
    void dynamic_score(FeatureView f, std::span<float> scores) const noexcept {
        assert(f.dims >= kErrorFeatureCount && scores.size() >= f.count);
        const auto row = f.row(kEpipolarFeature);
        for (std::size_t i = 0; i < f.count; ++i) scores[i] = scale_feature(scaling_, row[i]);
    }

    /// tau_D in the scaled space.
    [[nodiscard]] double threshold() const noexcept { return tau_; }
    /// tau_D in pixels.
    [[nodiscard]] double threshold_px() const noexcept { return unscale_feature(scaling_, tau_); }

private:
    FeatureScaling scaling_;
    double tau_;
};

/// Result of PointSLOT's per-object vote.
struct ObjectVote {
    bool decided = false;    ///< false: fewer than min_points errors, no verdict
    bool dynamic = false;    ///< mean error above the vote threshold
    double mean_error = 0.0; ///< mean after dropping the errors above outlier_factor x median
    std::size_t used = 0;    ///< errors that entered the mean
};

/// Settings of PointSlotLike's per-object vote.
struct ObjectVoteConfig {
    /// Object dynamic when its mean error exceeds this. PointSLOT uses 2 for its sigma-weighted
    /// stereo reprojection errors; e_Re in px^2 is not sigma-weighted, so set it for your units.
    double threshold = 2.0;
    double outlier_factor = 5.0;  ///< errors above outlier_factor x median are dropped
    std::size_t min_points = 5;   ///< fewer errors: no verdict
};

/// PointSLOT-like rule: per point dynamic if e_Re > tau_Re; and, for the pipeline, PointSLOT's
/// per-object vote over the errors of one object's points.
class PointSlotLike {
public:
    /// `scaling` is the evaluation's transform (its e_Re entry matters); `tau_re_px2` is raw px^2.
    explicit PointSlotLike(ErrorScaling scaling = error_scaling(FeatureScaling::Raw), double tau_re_px2 = 2.0,
                           ObjectVoteConfig vote = {}) noexcept
        : scaling_(scaling[kReprojectionFeature]), tau_(scale_feature(scaling_, static_cast<float>(tau_re_px2))),
          vote_(vote) {}

    [[nodiscard]] std::size_t input_dims() const noexcept { return kErrorFeatureCount; }

    /// Tunes tau_Re on a training split by the accuracy sweep (dynamic above).
    /// @throws InvalidArgument as fit_threshold_max_accuracy.
    void fit(FeatureView train, std::span<const std::uint8_t> labels) {
        std::vector<float> v(train.count);
        const auto row = train.row(kReprojectionFeature);
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = scale_feature(scaling_, row[i]);
        tau_ = fit_threshold_max_accuracy(v, labels, ThresholdSide::Above).threshold;
    }

    /// labels[i] = 1 when scaled e_Re > tau_Re.
    void classify(FeatureView f, std::span<std::uint8_t> labels) const noexcept {
        assert(f.dims >= kErrorFeatureCount && labels.size() >= f.count);
        const auto row = f.row(kReprojectionFeature);
        for (std::size_t i = 0; i < f.count; ++i) labels[i] = scale_feature(scaling_, row[i]) > tau_ ? 1 : 0;
    }
    /// Score = scaled e_Re.
    void dynamic_score(FeatureView f, std::span<float> scores) const noexcept {
        assert(f.dims >= kErrorFeatureCount && scores.size() >= f.count);
        const auto row = f.row(kReprojectionFeature);
        for (std::size_t i = 0; i < f.count; ++i) scores[i] = scale_feature(scaling_, row[i]);
    }

    /// PointSLOT's object vote on the raw errors of one object's points: drop the errors above
    /// outlier_factor x median, average the rest, dynamic above the vote threshold; no verdict
    /// with fewer than min_points errors. `scratch` must hold errors.size() floats (no allocation).
    /// @note PointSLOT (Zhang et al.) per-object reprojection-error test, as design section 3 summarises it.
    [[nodiscard]] ObjectVote object_vote(std::span<const float> errors, std::span<float> scratch) const noexcept {
        ObjectVote v;
        if (errors.size() < vote_.min_points || scratch.size() < errors.size()) return v;
        std::copy(errors.begin(), errors.end(), scratch.begin());
        const auto s = scratch.first(errors.size());
        const auto mid = s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2);
        std::nth_element(s.begin(), mid, s.end());
        double median = *mid;
        if (s.size() % 2 == 0) median = 0.5 * (median + *std::max_element(s.begin(), mid));
        const double limit = vote_.outlier_factor * median;
        double sum = 0.0;
        for (float e : errors)
            if (e <= limit) sum += e, ++v.used;
        if (v.used == 0) return v;
        v.decided = true;
        v.mean_error = sum / static_cast<double>(v.used);
        v.dynamic = v.mean_error > vote_.threshold;
        return v;
    }
    /// As above with an internal buffer (allocates when an object is larger than any before).
    [[nodiscard]] ObjectVote object_vote(std::span<const float> errors) {
        if (vote_scratch_.size() < errors.size()) vote_scratch_.resize(errors.size());
        return static_cast<const PointSlotLike&>(*this).object_vote(errors, vote_scratch_);
    }

    /// tau_Re in the scaled space.
    [[nodiscard]] double threshold() const noexcept { return tau_; }
    /// tau_Re in px^2.
    [[nodiscard]] double threshold_px2() const noexcept { return unscale_feature(scaling_, tau_); }
    [[nodiscard]] const ObjectVoteConfig& vote_config() const noexcept { return vote_; }
    void set_vote_config(const ObjectVoteConfig& vote) noexcept { vote_ = vote; }

private:
    FeatureScaling scaling_;
    double tau_;
    ObjectVoteConfig vote_;
    std::vector<float> vote_scratch_;
};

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

/// How CfpLike combines its two thresholds on the object's points.
enum class CfpCombine : std::uint8_t {
    And,  ///< dynamic if e_Re > tau_Re and e_D > tau_D (CFP-SLAM's combination)
    Or,   ///< dynamic if e_Re > tau_Re or e_D > tau_D
};

/// Settings of CfpLike.
struct CfpLikeConfig {
    double eps_m = 1.0;          ///< DBSCAN neighbourhood radius on depth, metres
    std::size_t min_pts = 3;     ///< DBSCAN core size (the point included)
    /// The object is the nearest cluster holding at least this fraction of the largest cluster's
    /// points (1 = the largest cluster; ties: the nearer).
    double object_min_fraction = 0.5;
    CfpCombine combine = CfpCombine::And;
};

/// CFP-SLAM-like rule. In each box in each frame, 1-D DBSCAN on the points' depths separates the
/// object from the background: the object is the nearest "big" cluster (see
/// CfpLikeConfig::object_min_fraction: an occluding object sits in front of its background, and
/// the background's spread of depths breaks it into small clusters and noise); every other
/// cluster and the noise are background, hence static. Points without a valid depth, and all
/// points of a box where DBSCAN finds no cluster, count as object (nothing tells them apart, as
/// DepthFilter passes boxes with too few depths on). Object points are then dynamic when
/// e_Re > tau_Re and (or) e_D > tau_D.
class CfpLike {
public:
    /// `scaling` is the evaluation's transform; tau_re_px2 / tau_d_px are raw units.
    explicit CfpLike(ErrorScaling scaling = error_scaling(FeatureScaling::Raw), CfpLikeConfig config = {},
                     double tau_re_px2 = 2.0, double tau_d_px = 1.0)
        : scaling_(scaling), config_(config),
          tau_re_(scale_feature(scaling_[kReprojectionFeature], static_cast<float>(tau_re_px2))),
          tau_d_(scale_feature(scaling_[kEpipolarFeature], static_cast<float>(tau_d_px))) {
        validate(config_);
    }

    [[nodiscard]] std::size_t input_dims() const noexcept { return kErrorFeatureCount; }

    /// Object (1) or background (0) per point by DBSCAN within each group of `context`.
    /// `is_object` needs context.size() entries. One sort of the points by (group, depth):
    /// O(n log n); keeps its scratch, so a warmed-up instance does not allocate.
    void object_mask(BoxContext context, std::span<std::uint8_t> is_object) {
        const std::size_t n = context.size();
        assert(is_object.size() >= n && context.depth_m.size() == n);
        order_.clear();
        for (std::size_t i = 0; i < n; ++i) {
            const bool valid = detail::valid_depth(context.depth_m[i]) && context.group[i] != BoxContext::kNoGroup;
            is_object[i] = 1;
            if (valid) order_.push_back(static_cast<std::uint32_t>(i));
        }
        std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
            if (context.group[a] != context.group[b]) return context.group[a] < context.group[b];
            if (context.depth_m[a] != context.depth_m[b]) return context.depth_m[a] < context.depth_m[b];
            return a < b;
        });
        depths_.resize(order_.size());
        cluster_.resize(order_.size());
        for (std::size_t k = 0; k < order_.size(); ++k) depths_[k] = context.depth_m[order_[k]];
        for (std::size_t b = 0; b < order_.size();) {
            std::size_t e = b;
            while (e < order_.size() && context.group[order_[e]] == context.group[order_[b]]) ++e;
            const std::span<const float> d(depths_.data() + b, e - b);
            const std::span<int> c(cluster_.data() + b, e - b);
            const std::size_t clusters = dbscan_1d(d, config_.eps_m, config_.min_pts, c);
            if (clusters > 0) {
                const int object = pick_object(c, clusters);
                for (std::size_t k = 0; k < c.size(); ++k) is_object[order_[b + k]] = c[k] == object ? 1 : 0;
            }
            b = e;
        }
    }

    /// The threshold rule on points whose object flag is given.
    void classify(FeatureView f, std::span<const std::uint8_t> is_object, std::span<std::uint8_t> labels) const noexcept {
        assert(f.dims >= kErrorFeatureCount && labels.size() >= f.count && is_object.size() >= f.count);
        for (std::size_t i = 0; i < f.count; ++i) labels[i] = is_object[i] && rule(f, i) ? 1 : 0;
    }
    /// Clustering and rule on a batch whose point i has context.group[i], context.depth_m[i]
    /// (every point of each box should be in the batch, as in a live frame).
    void classify(FeatureView f, BoxContext context, std::span<std::uint8_t> labels) {
        mask_.resize(f.count);
        object_mask(context, mask_);
        classify(f, std::span<const std::uint8_t>(mask_), labels);
    }
    /// Concept form: uses the context given to bind_context() when its size matches the batch,
    /// else treats every point as object (the rule alone).
    void classify(FeatureView f, std::span<std::uint8_t> labels) {
        if (bound_.size() == f.count) return classify(f, bound_, labels);
        mask_.assign(f.count, 1);
        classify(f, std::span<const std::uint8_t>(mask_), labels);
    }
    /// A monotone score for ROC curves with the other threshold fixed at its fitted value:
    /// background points score lowest; And: scaled e_Re where e_D > tau_D, else lowest;
    /// Or: highest where e_D > tau_D, else scaled e_Re.
    void dynamic_score(FeatureView f, std::span<const std::uint8_t> is_object, std::span<float> scores) const noexcept {
        constexpr float lowest = std::numeric_limits<float>::lowest(), highest = std::numeric_limits<float>::max();
        for (std::size_t i = 0; i < f.count; ++i) {
            const float re = scale_feature(scaling_[kReprojectionFeature], f(kReprojectionFeature, i));
            const bool d = scale_feature(scaling_[kEpipolarFeature], f(kEpipolarFeature, i)) > tau_d_;
            if (!is_object[i]) scores[i] = lowest;
            else if (config_.combine == CfpCombine::And) scores[i] = d ? re : lowest;
            else scores[i] = d ? highest : re;
        }
    }
    /// Concept form of dynamic_score (context as classify()).
    void dynamic_score(FeatureView f, std::span<float> scores) {
        mask_.resize(f.count);
        if (bound_.size() == f.count) object_mask(bound_, mask_);
        else std::fill(mask_.begin(), mask_.end(), std::uint8_t{1});
        dynamic_score(f, std::span<const std::uint8_t>(mask_), scores);
    }
    /// Binds the grouping of the next batches for the concept-form calls (a view: keep it alive).
    void bind_context(BoxContext context) noexcept { bound_ = context; }

    /// Tunes tau_Re and tau_D for the current clustering settings on training points whose object
    /// flags are given: tau_D over up to `max_d_cuts` quantile cuts of the object points' scaled
    /// e_D (plus "no e_D condition"), and for each, tau_Re exactly by the sorted sweep.
    /// Returns the training accuracy. O(max_d_cuts x n) after one sort.
    /// @throws InvalidArgument when sizes differ or there are no points.
    double fit_thresholds(FeatureView train, std::span<const std::uint8_t> is_object,
                          std::span<const std::uint8_t> labels, std::size_t max_d_cuts = 128) {
        const std::size_t n = train.count;
        if (labels.size() != n || is_object.size() != n)
            throw InvalidArgument("CfpLike::fit_thresholds: features, object flags and labels differ in size");
        if (n == 0) throw InvalidArgument("CfpLike::fit_thresholds: no points");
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
            obj.push_back({scale_feature(scaling_[kReprojectionFeature], train(kReprojectionFeature, i)),
                           scale_feature(scaling_[kEpipolarFeature], train(kEpipolarFeature, i)), labels[i]});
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
            cuts.push_back(tau_d_);
        }
        std::size_t best = 0;
        double best_re = tau_re_, best_d = tau_d_;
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
                if (config_.combine == CfpCombine::And) {
                    if (d) subset.push_back({p.value, p.label});
                    else fixed_correct += p.label == 0;
                } else {
                    if (!d) subset.push_back({p.value, p.label});
                    else fixed_correct += p.label != 0;
                }
            }
            std::size_t correct = fixed_correct;
            double re = tau_re_;
            if (!subset.empty()) {
                const auto r = detail::sweep_sorted<detail::ValueLabel>(subset);
                correct += r.correct_above;
                re = r.threshold_above;
            }
            if (first || correct > best) {
                best = correct, best_re = re, best_d = cut, first = false;
            }
        }
        tau_re_ = best_re;
        tau_d_ = best_d;
        return static_cast<double>(best) / static_cast<double>(n);
    }

    [[nodiscard]] const CfpLikeConfig& config() const noexcept { return config_; }
    /// Changes the clustering / combination settings (thresholds are kept).
    /// @throws InvalidArgument for eps <= 0, min_pts 0 or a fraction outside (0, 1].
    void set_config(const CfpLikeConfig& config) {
        validate(config);
        config_ = config;
    }
    /// Sets both thresholds in the scaled space.
    void set_thresholds(double tau_re, double tau_d) noexcept { tau_re_ = tau_re, tau_d_ = tau_d; }
    [[nodiscard]] double threshold_re() const noexcept { return tau_re_; }
    [[nodiscard]] double threshold_d() const noexcept { return tau_d_; }
    [[nodiscard]] double threshold_re_px2() const noexcept {
        return unscale_feature(scaling_[kReprojectionFeature], tau_re_);
    }
    [[nodiscard]] double threshold_d_px() const noexcept { return unscale_feature(scaling_[kEpipolarFeature], tau_d_); }

private:
    static void validate(const CfpLikeConfig& c) {
        if (!(c.eps_m > 0.0) || !std::isfinite(c.eps_m)) throw InvalidArgument("CfpLikeConfig::eps_m must be finite and > 0");
        if (c.min_pts == 0) throw InvalidArgument("CfpLikeConfig::min_pts must be >= 1");
        if (!(c.object_min_fraction > 0.0 && c.object_min_fraction <= 1.0))
            throw InvalidArgument("CfpLikeConfig::object_min_fraction must be in (0, 1]");
    }

    [[nodiscard]] bool rule(FeatureView f, std::size_t i) const noexcept {
        const bool re = scale_feature(scaling_[kReprojectionFeature], f(kReprojectionFeature, i)) > tau_re_;
        const bool d = scale_feature(scaling_[kEpipolarFeature], f(kEpipolarFeature, i)) > tau_d_;
        return config_.combine == CfpCombine::And ? (re && d) : (re || d);
    }

    // Cluster ids are in ascending depth order, so the nearest big cluster is the lowest id whose
    // size reaches the fraction of the largest.
    [[nodiscard]] int pick_object(std::span<const int> cluster, std::size_t clusters) {
        sizes_.assign(clusters, 0);
        for (int c : cluster)
            if (c != kDbscanNoise) ++sizes_[static_cast<std::size_t>(c)];
        const std::size_t largest = *std::max_element(sizes_.begin(), sizes_.end());
        for (std::size_t c = 0; c < clusters; ++c)
            if (static_cast<double>(sizes_[c]) >= config_.object_min_fraction * static_cast<double>(largest))
                return static_cast<int>(c);
        return 0;
    }

    ErrorScaling scaling_;
    CfpLikeConfig config_;
    double tau_re_, tau_d_;
    BoxContext bound_;
    std::vector<std::uint32_t> order_;
    std::vector<float> depths_;
    std::vector<int> cluster_;
    std::vector<std::size_t> sizes_;
    std::vector<std::uint8_t> mask_;
};

}  // namespace mlpslam
