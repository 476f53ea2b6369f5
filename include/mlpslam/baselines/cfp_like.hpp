#pragma once
/// @file baselines/cfp_like.hpp
/// Over 300 lines: CfpLike's DBSCAN background removal and its fit are one rule, kept with its joint-threshold fit apart.
/// CfpLike: the CFP-SLAM-like rule (1-D DBSCAN on a box's depths to drop background, then e_Re
/// and e_D thresholds) and its fit on a training batch.

#include <mlpslam/baselines/cfp_thresholds.hpp>
#include <mlpslam/baselines/dbscan.hpp>
#include <mlpslam/baselines/threshold_sweep.hpp>
#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/box_context_inputs.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam {

/// Settings of CfpLike.
struct CfpLikeConfig {
    double eps_m = 1.0;          ///< DBSCAN neighbourhood radius on depth, metres
    std::size_t min_pts = 3;     ///< DBSCAN core size (the point included)
    /// The object is the nearest cluster holding at least this fraction of the largest cluster's
    /// points (1 = the largest cluster; ties: the nearer).
    double object_min_fraction = 0.5;
    CfpCombine combine = CfpCombine::And;
};

/// The clustering settings CfpLike::fit searches (by training accuracy).
struct CfpFitGrid {
    std::vector<double> eps_m{0.25, 0.5, 1.0, 2.0, 4.0};
    std::vector<std::size_t> min_pts{3, 5};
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
            const bool valid = is_valid_depth(context.depth_m[i]) && context.group[i] != BoxContext::kNoGroup;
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
    /// Clustering of the batch's boxes over their whole population (PointBatch::group_depths),
    /// then the rule: the BatchClassifier form. A batch without box context is judged by the rule
    /// alone (every point object).
    void classify(const PointBatch& batch, std::span<std::uint8_t> labels) {
        object_mask(batch, mask_);
        classify(batch.errors.view(), std::span<const std::uint8_t>(mask_), labels);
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
    /// dynamic_score on a PointBatch (clustering as classify()).
    void dynamic_score(const PointBatch& batch, std::span<float> scores) {
        object_mask(batch, mask_);
        dynamic_score(batch.errors.view(), std::span<const std::uint8_t>(mask_), scores);
    }

    /// Object (1) or background (0) per point of `batch`: DBSCAN on the sorted depths of each of
    /// its groups (the whole box, PointBatch::group_depths), the object cluster picked as for
    /// object_mask(BoxContext); a point is object when its depth lies in that cluster's depth
    /// range (1-D clusters are contiguous and equal depths share one, so this is exact), or when
    /// it has no valid depth, no group, or its box forms no cluster. `is_object` is resized to
    /// batch.size(); a warmed-up instance does not allocate.
    void object_mask(const PointBatch& batch, std::vector<std::uint8_t>& is_object) {
        const std::size_t n = batch.size();
        is_object.assign(n, 1);
        if (!batch.has_box_context) return;
        const GroupDepths& pop = batch.group_depths;
        const std::size_t groups = pop.group_count();
        range_lo_.assign(groups, 0.0f);
        range_hi_.assign(groups, -1.0f);  // lo > hi: no object range (every point object)
        needed_.assign(groups, 0);
        for (std::size_t i = 0; i < n; ++i)
            if (batch.group[i] < groups) needed_[batch.group[i]] = 1;
        for (std::size_t g = 0; g < groups; ++g) {
            if (!needed_[g]) continue;
            const auto d = pop.depths(g);
            cluster_.resize(d.size());
            const std::span<int> c(cluster_.data(), d.size());
            const std::size_t clusters = dbscan_1d(d, config_.eps_m, config_.min_pts, c);
            if (clusters == 0) continue;
            const int object = pick_object(c, clusters);
            bool first = true;
            for (std::size_t k = 0; k < d.size(); ++k)
                if (c[k] == object) {
                    if (first) range_lo_[g] = d[k], first = false;
                    range_hi_[g] = d[k];
                }
            needed_[g] = 2;  // has an object range
        }
        for (std::size_t i = 0; i < n; ++i) {
            const auto g = batch.group[i];
            const float z = batch.depth_m[i];
            if (g >= groups || needed_[g] != 2 || !is_valid_depth(z)) continue;
            is_object[i] = (z >= range_lo_[g] && z <= range_hi_[g]) ? 1 : 0;
        }
    }

    /// FittableClassifier form: for every (eps, min_pts) of the grid, the object mask of the
    /// training batch and fit_thresholds(); the most accurate setting on the training batch wins
    /// (the first in grid order on a tie). The validation batch and the generator are not used.
    /// @throws InvalidArgument when the training batch has no box context (cfp needs each
    /// point's box) or as fit_thresholds.
    void fit(const PointBatch& train, std::span<const std::uint8_t> labels, const PointBatch& /*validation*/,
             std::span<const std::uint8_t> /*validation_labels*/, Rng& /*rng*/) {
        if (!train.has_box_context)
            throw InvalidArgument("CfpLike::fit: the training batch has no box grouping (cfp clusters the depths of each box)");
        bool first = true;
        double best = 0.0, best_re = tau_re_, best_d = tau_d_;
        CfpLikeConfig best_config = config_;
        std::vector<std::uint8_t> mask;
        for (double eps : grid_.eps_m) {
            for (std::size_t min_pts : grid_.min_pts) {
                CfpLikeConfig c = config_;
                c.eps_m = eps;
                c.min_pts = min_pts;
                set_config(c);
                object_mask(train, mask);
                const double acc = fit_thresholds(train.errors.view(), mask, labels);
                if (first || acc > best) {
                    first = false;
                    best = acc, best_config = c, best_re = tau_re_, best_d = tau_d_;
                }
            }
        }
        set_config(best_config);
        set_thresholds(best_re, best_d);
        train_accuracy_ = best;
    }

    /// The clustering grid fit() searches.
    [[nodiscard]] const CfpFitGrid& fit_grid() const noexcept { return grid_; }
    /// @throws InvalidArgument for an empty grid or a value set_config() refuses.
    void set_fit_grid(CfpFitGrid grid) {
        if (grid.eps_m.empty() || grid.min_pts.empty()) throw InvalidArgument("CfpFitGrid: empty grid");
        for (double e : grid.eps_m)
            for (std::size_t m : grid.min_pts) validate({e, m, config_.object_min_fraction, config_.combine});
        grid_ = std::move(grid);
    }
    /// Training accuracy of the last fit().
    [[nodiscard]] double train_accuracy() const noexcept { return train_accuracy_; }
    /// Clustering settings, thresholds (scaled and raw) and the training accuracy.
    [[nodiscard]] FittedParams params() const {
        return {{"eps_m", config_.eps_m},
                {"min_pts", static_cast<std::int64_t>(config_.min_pts)},
                {"object_min_fraction", config_.object_min_fraction},
                {"combine", std::string(config_.combine == CfpCombine::And ? "and" : "or")},
                {"tau_Re", threshold_re()},
                {"tau_Re_px2", threshold_re_px2()},
                {"tau_D", threshold_d()},
                {"tau_D_px", threshold_d_px()},
                {"train_accuracy", train_accuracy_}};
    }
    /// Points one classify(batch) call processes: the population of the batch's boxes (what
    /// DBSCAN runs on) plus the batch's points outside every box, for times per point.
    [[nodiscard]] std::size_t work_points(const PointBatch& batch) {
        if (!batch.has_box_context) return batch.size();
        needed_.assign(batch.group_depths.group_count(), 0);
        std::size_t outside = 0;
        for (auto g : batch.group) {
            if (g < needed_.size()) needed_[g] = 1;
            else ++outside;
        }
        std::size_t points = outside;
        for (std::size_t g = 0; g < needed_.size(); ++g)
            if (needed_[g]) points += batch.group_depths.depths(g).size();
        return points;
    }

    /// Tunes tau_Re and tau_D for the current clustering settings on training points whose object
    /// flags are given (fit_cfp_thresholds). Returns the training accuracy.
    /// @throws InvalidArgument when sizes differ or there are no points.
    double fit_thresholds(FeatureView train, std::span<const std::uint8_t> is_object,
                          std::span<const std::uint8_t> labels, std::size_t max_d_cuts = 128) {
        const CfpThresholds t =
            fit_cfp_thresholds(train, is_object, labels, scaling_, config_.combine, {tau_re_, tau_d_, 0.0}, max_d_cuts);
        tau_re_ = t.tau_re, tau_d_ = t.tau_d;
        return t.accuracy;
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
    CfpFitGrid grid_;
    double train_accuracy_ = 0.0;
    std::vector<float> range_lo_, range_hi_;
    std::vector<std::uint8_t> needed_;
    std::vector<std::uint32_t> order_;
    std::vector<float> depths_;
    std::vector<int> cluster_;
    std::vector<std::size_t> sizes_;
    std::vector<std::uint8_t> mask_;
};

}  // namespace mlpslam
