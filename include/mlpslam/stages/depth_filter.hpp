#pragma once
/// @file stages/depth_filter.hpp
/// DepthFilter (the paper's Depth Filter Module, DFM): inside each object box, points whose depth
/// is far from the box's mean depth are background, hence static.

#include <mlpslam/error.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Settings of DepthFilter.
struct DepthFilterConfig {
    double eta = 1.2;                     ///< a point is background when |z - mu| > eta * sigma
    std::size_t min_valid_depths = 5;     ///< n_min: boxes with fewer valid depths pass every point on
};

/// Depth statistics of one box, over the valid depths of the points assigned to it.
struct BoxDepthStats {
    std::size_t points = 0;        ///< points assigned to the box (valid depth or not)
    std::size_t valid_depths = 0;  ///< points with a finite, positive depth
    double mean_m = 0.0;           ///< mu, 0 when valid_depths == 0
    double stddev_m = 0.0;         ///< sigma (population standard deviation), 0 when valid_depths < 2
    bool filtered = false;         ///< valid_depths >= n_min and the box is valid: the rule was applied
};

/// The box a point at (u, v) belongs to: among the valid boxes containing it, the one with the
/// smallest area (ties: the lower index), the usual front-most object in street scenes; -1 when
/// no valid box holds it. DepthFilter's assignment, and what a labeller that groups rows by
/// detected boxes (label/detected_labels.hpp) uses so that its groups are the pipeline's.
[[nodiscard]] inline int box_at(float u, float v, std::span<const ObjectBox> boxes) noexcept {
    int best = -1;
    float best_area = 0.0f;
    for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (!boxes[b].box.is_valid() || !boxes[b].box.contains(u, v)) continue;
        const float area = boxes[b].box.area();
        if (best < 0 || area < best_area) {
            best = static_cast<int>(b);
            best_area = area;
        }
    }
    return best;
}

/// The DFM rule, one pass over the points and one over the boxes.
///
/// Assignment (box_at): a point belongs to the box containing its current pixel (u2, v2); inside
/// several, to the smallest; it counts towards that box's statistics only. Boxes that are not
/// valid (non-finite, empty) get no points. The depth used is depth1_m, the depth the
/// error features are computed with.
///
/// Labels: Outside for points in no box, Background for |z - mu| > eta * sigma in a box with at
/// least n_min valid depths, Candidate for every other in-box point, including points with an
/// invalid depth (0, negative, NaN, inf: never counted, never background). With sigma = 0 (all
/// depths equal) no point is background.
/// @note Paper section "Depth Filter Module"; eta = 1.2 and n_min = 5 are its values.
class DepthFilter {
public:
    /// @throws InvalidArgument when eta is not finite and positive.
    explicit DepthFilter(DepthFilterConfig config = {}) : config_(config) {
        if (!(config_.eta > 0.0) || !std::isfinite(config_.eta))
            throw InvalidArgument("DepthFilterConfig::eta must be finite and > 0, got " + std::to_string(config_.eta));
    }

    [[nodiscard]] const DepthFilterConfig& config() const noexcept { return config_; }

    /// Labels every point and writes the index of its box (-1 outside) into box_of_point.
    /// labels and box_of_point must have points.size() entries (only min of the sizes is written).
    /// Statistics per box are available from box_stats() afterwards. Allocates only when the
    /// number of boxes exceeds every earlier call's.
    void apply(std::span<const Correspondence> points, std::span<const ObjectBox> boxes,
               std::span<PointLabel> labels, std::span<int> box_of_point) {
        const std::size_t n = std::min({points.size(), labels.size(), box_of_point.size()});
        stats_.assign(boxes.size(), BoxDepthStats{});
        sums_.assign(boxes.size(), Accumulator{});
        valid_box_.resize(boxes.size());
        for (std::size_t b = 0; b < boxes.size(); ++b) valid_box_[b] = boxes[b].box.is_valid();

        for (std::size_t i = 0; i < n; ++i) {
            const int b = box_at(points[i].u2, points[i].v2, boxes);
            box_of_point[i] = b;
            if (b < 0) continue;
            auto& s = stats_[static_cast<std::size_t>(b)];
            ++s.points;
            if (points[i].has_depth1()) {
                ++s.valid_depths;
                sums_[static_cast<std::size_t>(b)].add(points[i].depth1_m);
            }
        }
        for (std::size_t b = 0; b < boxes.size(); ++b) {
            auto& s = stats_[b];
            const auto& acc = sums_[b];
            if (s.valid_depths > 0) {
                s.mean_m = acc.mean;
                s.stddev_m = s.valid_depths > 1 ? std::sqrt(acc.m2 / static_cast<double>(s.valid_depths)) : 0.0;
            }
            s.filtered = valid_box_[b] && s.valid_depths >= config_.min_valid_depths;
        }
        for (std::size_t i = 0; i < n; ++i) {
            const int b = box_of_point[i];
            if (b < 0) {
                labels[i] = PointLabel::Outside;
                continue;
            }
            const auto& s = stats_[static_cast<std::size_t>(b)];
            labels[i] = PointLabel::Candidate;
            if (s.filtered && points[i].has_depth1() &&
                std::abs(static_cast<double>(points[i].depth1_m) - s.mean_m) > config_.eta * s.stddev_m)
                labels[i] = PointLabel::Background;
        }
    }

    /// Stage form: labels frame.correspondences against frame.boxes into frame.labels and
    /// frame.box_of_point (resized to the number of correspondences).
    void process(FrameData& frame) {
        frame.prepare();
        apply(frame.correspondences, frame.boxes, frame.labels, frame.box_of_point);
    }

    /// Statistics of each box from the last apply().
    [[nodiscard]] std::span<const BoxDepthStats> box_stats() const noexcept { return stats_; }

private:
    struct Accumulator {  // Welford's running mean and sum of squared deviations
        std::size_t n = 0;
        double mean = 0.0;
        double m2 = 0.0;
        void add(double x) noexcept {
            ++n;
            const double d = x - mean;
            mean += d / static_cast<double>(n);
            m2 += d * (x - mean);
        }
    };

    DepthFilterConfig config_;
    std::vector<BoxDepthStats> stats_;
    std::vector<Accumulator> sums_;
    std::vector<char> valid_box_;
};

}  // namespace mlpslam
