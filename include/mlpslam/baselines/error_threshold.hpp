#pragma once
/// @file baselines/error_threshold.hpp
/// ErrorThreshold: dynamic when one error (after the evaluation's shared scaling) is above a
/// threshold tuned by the accuracy sweep. EpipolarOnly (DS-SLAM's e_D rule) and PointSlotLike
/// (an e_Re threshold plus PointSLOT's per-object vote) are this rule on their error.
///
/// The rule reads the error rows in the paper's order (0 e_I, 1 e_D, 2 e_Re) and compares the
/// value after the scaling every method of an evaluation shares, so its threshold lives in that
/// space (log1p(px^2) for e_Re under log1p); the raw-unit threshold is the inverse transform.

#include <mlpslam/baselines/threshold_sweep.hpp>
#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// Dynamic when the scaled error of row `error_row` is > tau.
class ErrorThreshold {
public:
    /// `scaling` is the evaluation's transform (only the entry of `error_row` matters); `tau_raw`
    /// is in the error's raw unit (px for e_D, px^2 for e_Re).
    /// @throws InvalidArgument for an error row >= 3.
    ErrorThreshold(std::size_t error_row, ErrorScaling scaling, double tau_raw)
        : row_(checked_row(error_row)), scaling_(scaling[row_]),
          tau_(scale_feature(scaling_, static_cast<float>(tau_raw))) {}

    [[nodiscard]] std::size_t input_dims() const noexcept { return kErrorFeatureCount; }
    /// The error row the rule reads (kEpipolarFeature, kReprojectionFeature, ...).
    [[nodiscard]] std::size_t error_row() const noexcept { return row_; }

    /// Tunes tau on training errors by the accuracy sweep (dynamic above the threshold).
    /// @throws InvalidArgument as fit_threshold_max_accuracy.
    void fit(FeatureView train, std::span<const std::uint8_t> labels) {
        std::vector<float> v(train.count);
        const auto row = train.row(row_);
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = scale_feature(scaling_, row[i]);
        tau_ = fit_threshold_max_accuracy(v, labels, ThresholdSide::Above).threshold;
    }
    /// FittableClassifier form: the sweep on the training batch (no validation, nothing random).
    void fit(const PointBatch& train, std::span<const std::uint8_t> labels, const PointBatch& /*validation*/,
             std::span<const std::uint8_t> /*validation_labels*/, Rng& /*rng*/) {
        fit(train.errors.view(), labels);
    }

    /// labels[i] = 1 when the scaled error of point i is > tau.
    void classify(FeatureView f, std::span<std::uint8_t> labels) const noexcept {
        assert(f.dims >= kErrorFeatureCount && labels.size() >= f.count);
        const auto row = f.row(row_);
        for (std::size_t i = 0; i < f.count; ++i) labels[i] = scale_feature(scaling_, row[i]) > tau_ ? 1 : 0;
    }
    void classify(const PointBatch& batch, std::span<std::uint8_t> labels) const noexcept {
        classify(batch.errors.view(), labels);
    }
    /// Score = the scaled error.
    void dynamic_score(FeatureView f, std::span<float> scores) const noexcept {
        assert(f.dims >= kErrorFeatureCount && scores.size() >= f.count);
        const auto row = f.row(row_);
        for (std::size_t i = 0; i < f.count; ++i) scores[i] = scale_feature(scaling_, row[i]);
    }
    void dynamic_score(const PointBatch& batch, std::span<float> scores) const noexcept {
        dynamic_score(batch.errors.view(), scores);
    }

    /// tau in the scaled space.
    [[nodiscard]] double threshold() const noexcept { return tau_; }
    /// tau in the error's raw unit.
    [[nodiscard]] double threshold_raw() const noexcept { return unscale_feature(scaling_, tau_); }
    /// tau_D / tau_Re (scaled) and tau_D_px / tau_Re_px2 (raw).
    [[nodiscard]] FittedParams params() const {
        static constexpr std::array<std::string_view, kErrorFeatureCount> name{"tau_I", "tau_D", "tau_Re"};
        static constexpr std::array<std::string_view, kErrorFeatureCount> unit{"", "_px", "_px2"};
        const std::string n(name[row_]);
        return {{n, threshold()}, {n + std::string(unit[row_]), threshold_raw()}};
    }

private:
    static std::size_t checked_row(std::size_t row) {
        if (row >= kErrorFeatureCount) throw InvalidArgument("ErrorThreshold: error row must be 0, 1 or 2");
        return row;
    }

    std::size_t row_;
    FeatureScaling scaling_;
    double tau_;
};

/// DS-SLAM's rule: dynamic if e_D > tau_D. The default tau_D is DS-SLAM's 1 px.
class EpipolarOnly : public ErrorThreshold {
public:
    /// `scaling` is the evaluation's transform (only its e_D entry matters); `tau_d_px` is raw pixels.
    explicit EpipolarOnly(ErrorScaling scaling = error_scaling(FeatureScaling::Raw), double tau_d_px = 1.0)
        : ErrorThreshold(kEpipolarFeature, scaling, tau_d_px) {}
    /// tau_D in pixels.
    [[nodiscard]] double threshold_px() const noexcept { return threshold_raw(); }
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
class PointSlotLike : public ErrorThreshold {
public:
    /// `scaling` is the evaluation's transform (its e_Re entry matters); `tau_re_px2` is raw px^2.
    explicit PointSlotLike(ErrorScaling scaling = error_scaling(FeatureScaling::Raw), double tau_re_px2 = 2.0,
                           ObjectVoteConfig vote = {})
        : ErrorThreshold(kReprojectionFeature, scaling, tau_re_px2), vote_(vote) {}

    /// tau_Re in px^2.
    [[nodiscard]] double threshold_px2() const noexcept { return threshold_raw(); }

    /// PointSLOT's object vote on the raw errors of one object's points: drop the errors above
    /// outlier_factor x median, average the rest, dynamic above the vote threshold; no verdict
    /// with fewer than min_points errors. `scratch` must hold errors.size() floats (no allocation).
    /// @note PointSLOT (Zhang et al.) per-object reprojection-error test, as docs/baselines.md summarises it.
    [[nodiscard]] ObjectVote object_vote(std::span<const float> errors, std::span<float> scratch) const noexcept {
        ObjectVote v;
        if (errors.size() < vote_.min_points || scratch.size() < errors.size()) return v;
        std::copy(errors.begin(), errors.end(), scratch.begin());
        const auto s = scratch.first(errors.size());
        const double median = median_in_place(s);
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

    [[nodiscard]] const ObjectVoteConfig& vote_config() const noexcept { return vote_; }
    void set_vote_config(const ObjectVoteConfig& vote) noexcept { vote_ = vote; }

private:
    ObjectVoteConfig vote_;
    std::vector<float> vote_scratch_;
};

}  // namespace mlpslam
