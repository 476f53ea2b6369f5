#pragma once
/// @file stages/box_context.hpp
/// What a point's box says about it, computed: the per-point box-context features an MLP can
/// take beside the three errors (`mlp+`): the depth z-score the DepthFilter looks at, its robust
/// (median/MAD) variant, the position inside the box, the depth itself, the number of points in
/// the box, and the box's median errors (how the box as a whole moves against the ego motion:
/// PointSLOT's per-object vote as an input, so a parked truck and a moving one differ by a
/// measurement, not a prior). Their names, the grouping of points by box and frame (also CfpLike's
/// depth clustering's) and the joining after the errors: stages/box_context_inputs.hpp.
///
/// The same numbers come from any grouping (a labelled dataset's rows grouped by (id2, track):
/// eval/dataset_batch.hpp) and from a live frame (DepthFilter's assignment and BoxDepthStats), so
/// a model trained on the CSV can be fed by the pipeline. Nothing here reads files.

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/stages/box_context_inputs.hpp>
#include <mlpslam/stages/depth_filter.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam {

/// Computes the kBoxContextFeatureCount rows for every point. Keeps its scratch between calls, so
/// a warmed-up instance does not allocate.
class BoxContextFeatures {
public:
    /// From a grouping (a dataset's, or any): `u2`, `v2` are the points' current pixels, `errors`
    /// their three raw error rows (e_I, e_D, e_Re; empty: the box's median errors are 0). Points
    /// with kNoGroup get zeros. `out` becomes kBoxContextFeatureCount x n.
    /// @throws InvalidArgument when the spans' sizes differ.
    void compute(BoxContext context, std::span<const float> u2, std::span<const float> v2, FeatureBatch& out,
                 FeatureView errors = {}) {
        const std::size_t n = context.size();
        if (context.depth_m.size() != n || u2.size() != n || v2.size() != n)
            throw InvalidArgument("BoxContextFeatures::compute: group, depth, u2 and v2 must have the same size");
        if (errors.count != 0 && (errors.count != n || errors.dims < kErrorFeatureCount))
            throw InvalidArgument("BoxContextFeatures::compute: " + std::to_string(errors.count) + " error columns of " +
                                  std::to_string(errors.dims) + " rows for " + std::to_string(n) +
                                  " points (give 3 rows per point, or none)");
        set_errors(errors, n);
        std::size_t groups = 0;
        for (auto g : context.group)
            if (g != BoxContext::kNoGroup) groups = std::max<std::size_t>(groups, std::size_t{g} + 1);
        gather(context.group, context.depth_m, u2, v2, groups);
        // mean and population standard deviation of the valid depths (two-pass, in double)
        stats_.assign(groups, Stats{});
        for (std::size_t g = 0; g < groups; ++g) {
            const auto [b, e] = range(g);
            std::size_t valid = 0;
            double sum = 0.0;
            for (std::size_t k = b; k < e; ++k)
                if (is_valid_depth(depth_[k])) ++valid, sum += depth_[k];
            Stats& s = stats_[g];
            s.points = e - b;
            if (valid == 0) continue;
            s.mean = sum / static_cast<double>(valid);
            double ss = 0.0;
            for (std::size_t k = b; k < e; ++k)
                if (is_valid_depth(depth_[k])) ss += (depth_[k] - s.mean) * (depth_[k] - s.mean);
            s.stddev = valid > 1 ? std::sqrt(ss / static_cast<double>(valid)) : 0.0;
        }
        finish(context.group, context.depth_m, u2, v2, {}, out);
    }

    /// From a live frame after DepthFilter: groups are frame.box_of_point, mean and standard
    /// deviation come from `stats` (DepthFilter::box_stats()), the robust statistics and the
    /// extent from the frame's points, the box's median errors from frame.errors (every in-box
    /// point's: ErrorFeatureGenerator computes them for the Background points too; an empty
    /// frame.errors gives 0). Points outside every box get zeros; `out` becomes
    /// kBoxContextFeatureCount x frame.correspondences.size().
    /// @throws InvalidArgument when box_of_point does not match the correspondences, or a box
    /// index is out of range of `stats`.
    void compute(const FrameData& frame, std::span<const BoxDepthStats> stats, FeatureBatch& out,
                 BoxPositionReference reference = BoxPositionReference::PointExtent) {
        const std::size_t n = frame.correspondences.size();
        if (frame.box_of_point.size() != n)
            throw InvalidArgument("BoxContextFeatures::compute: box_of_point has " +
                                  std::to_string(frame.box_of_point.size()) + " entries for " + std::to_string(n) +
                                  " correspondences (run DepthFilter first)");
        group_.resize(n);
        depth_in_.resize(n);
        u_in_.resize(n);
        v_in_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const int b = frame.box_of_point[i];
            if (b >= 0 && static_cast<std::size_t>(b) >= stats.size())
                throw InvalidArgument("BoxContextFeatures::compute: box index " + std::to_string(b) + " but " +
                                      std::to_string(stats.size()) + " box statistics");
            group_[i] = b < 0 ? BoxContext::kNoGroup : static_cast<std::uint32_t>(b);
            depth_in_[i] = frame.correspondences[i].depth1_m;
            u_in_[i] = frame.correspondences[i].u2;
            v_in_[i] = frame.correspondences[i].v2;
        }
        const bool has_errors = frame.errors.size() == n;
        error_in_.resize(has_errors ? 2 * n : 0);
        if (has_errors)
            for (std::size_t i = 0; i < n; ++i) {
                error_in_[i] = frame.errors[i].epipolar_px;
                error_in_[n + i] = frame.errors[i].reprojection_px2;
            }
        gather(group_, depth_in_, u_in_, v_in_, stats.size());
        stats_.assign(stats.size(), Stats{});
        for (std::size_t g = 0; g < stats.size(); ++g) {
            stats_[g].points = stats[g].points;
            stats_[g].mean = stats[g].mean_m;
            stats_[g].stddev = stats[g].stddev_m;
        }
        finish(group_, depth_in_, u_in_, v_in_, reference == BoxPositionReference::Rectangle ? frame.boxes
                                                                                            : std::span<const ObjectBox>{},
               out);
    }

private:
    struct Stats {
        std::size_t points = 0;
        double mean = 0.0, stddev = 0.0;
        double median = 0.0, mad = 0.0;
        float u_min = 0, u_max = 0, v_min = 0, v_max = 0;
        float reprojection = 0, epipolar = 0;  // the box's median log1p(e_Re) and e_D
    };

    // The e_D and e_Re of the points (error_in_: n e_D values, then n e_Re values; empty: none).
    void set_errors(FeatureView errors, std::size_t n) {
        error_in_.resize(errors.count == 0 ? 0 : 2 * n);
        if (errors.count == 0) return;
        std::copy_n(errors.row(kEpipolarFeature).data(), n, error_in_.begin());
        std::copy_n(errors.row(kReprojectionFeature).data(), n, error_in_.begin() + static_cast<std::ptrdiff_t>(n));
    }

    [[nodiscard]] std::pair<std::size_t, std::size_t> range(std::size_t g) const noexcept {
        return {offset_[g], offset_[g + 1]};
    }

    // Counting sort of the points by group: depth_, u_, v_ hold each group's values contiguously.
    void gather(std::span<const std::uint32_t> group, std::span<const float> depth, std::span<const float> u,
                std::span<const float> v, std::size_t groups) {
        offset_.assign(groups + 1, 0);
        for (auto g : group)
            if (g != BoxContext::kNoGroup) ++offset_[g + 1];
        for (std::size_t g = 0; g < groups; ++g) offset_[g + 1] += offset_[g];
        cursor_.assign(offset_.begin(), offset_.end() - 1);
        depth_.resize(offset_[groups]);
        u_.resize(offset_[groups]);
        v_.resize(offset_[groups]);
        const bool errors = !error_in_.empty();
        epipolar_.resize(errors ? offset_[groups] : 0);
        reprojection_.resize(errors ? offset_[groups] : 0);
        const std::size_t n = group.size();
        for (std::size_t i = 0; i < n; ++i) {
            const auto g = group[i];
            if (g == BoxContext::kNoGroup) continue;
            const std::size_t k = cursor_[g]++;
            depth_[k] = depth[i];
            u_[k] = u[i];
            v_[k] = v[i];
            if (errors) epipolar_[k] = error_in_[i], reprojection_[k] = error_in_[n + i];
        }
    }

    // Median of `values` (mean of the two middle ones for an even count); reorders them; 0 when empty.
    static double median_of(std::span<float> values) noexcept { return values.empty() ? 0.0 : median_in_place(values); }

    void finish(std::span<const std::uint32_t> group, std::span<const float> depth, std::span<const float> u,
                std::span<const float> v, std::span<const ObjectBox> rectangles, FeatureBatch& out) {
        const std::size_t groups = stats_.size();
        for (std::size_t g = 0; g < groups; ++g) {
            const auto [b, e] = range(g);
            Stats& s = stats_[g];
            if (b == e) continue;
            s.u_min = *std::min_element(u_.begin() + static_cast<std::ptrdiff_t>(b), u_.begin() + static_cast<std::ptrdiff_t>(e));
            s.u_max = *std::max_element(u_.begin() + static_cast<std::ptrdiff_t>(b), u_.begin() + static_cast<std::ptrdiff_t>(e));
            s.v_min = *std::min_element(v_.begin() + static_cast<std::ptrdiff_t>(b), v_.begin() + static_cast<std::ptrdiff_t>(e));
            s.v_max = *std::max_element(v_.begin() + static_cast<std::ptrdiff_t>(b), v_.begin() + static_cast<std::ptrdiff_t>(e));
            if (g < rectangles.size()) {
                s.u_min = rectangles[g].box.x_min, s.u_max = rectangles[g].box.x_max;
                s.v_min = rectangles[g].box.y_min, s.v_max = rectangles[g].box.y_max;
            }
            if (!epipolar_.empty()) {
                // the box's median errors over its points with a depth (e_Re is 0 without one)
                scratch_.clear();
                for (std::size_t k = b; k < e; ++k)
                    if (is_valid_depth(depth_[k])) scratch_.push_back(finite_or_zero(std::log1p(std::max(reprojection_[k], 0.0f))));
                s.reprojection = static_cast<float>(median_of(scratch_));
                scratch_.clear();
                for (std::size_t k = b; k < e; ++k)
                    if (is_valid_depth(depth_[k])) scratch_.push_back(finite_or_zero(epipolar_[k]));
                s.epipolar = static_cast<float>(median_of(scratch_));
            }
            scratch_.clear();
            for (std::size_t k = b; k < e; ++k)
                if (is_valid_depth(depth_[k])) scratch_.push_back(depth_[k]);
            if (scratch_.empty()) continue;
            s.median = median_of(scratch_);
            for (auto& x : scratch_) x = static_cast<float>(std::abs(x - s.median));
            s.mad = median_of(scratch_);
        }
        const std::size_t n = group.size();
        out.resize(kBoxContextFeatureCount, n);
        auto relative = [](float x, float lo, float hi) {
            return hi > lo ? (x - lo) / (hi - lo) : 0.5f;
        };
        for (std::size_t i = 0; i < n; ++i) {
            const auto g = group[i];
            if (g == BoxContext::kNoGroup) continue;  // rows are zero after resize
            const Stats& s = stats_[g];
            const float z = depth[i];
            const bool has_depth = is_valid_depth(z);
            out(row(BoxContextFeature::DepthZ), i) =
                has_depth && s.stddev > 0.0 ? static_cast<float>((z - s.mean) / s.stddev) : 0.0f;
            out(row(BoxContextFeature::DepthRobustZ), i) =
                has_depth && s.mad > 0.0 ? static_cast<float>((z - s.median) / (1.4826 * s.mad)) : 0.0f;
            out(row(BoxContextFeature::BoxU), i) = relative(u[i], s.u_min, s.u_max);
            out(row(BoxContextFeature::BoxV), i) = relative(v[i], s.v_min, s.v_max);
            out(row(BoxContextFeature::DepthM), i) = has_depth ? z : 0.0f;
            out(row(BoxContextFeature::GroupSize), i) = static_cast<float>(s.points);
            out(row(BoxContextFeature::BoxReprojection), i) = s.reprojection;
            out(row(BoxContextFeature::BoxEpipolar), i) = s.epipolar;
        }
    }

    [[nodiscard]] static float finite_or_zero(float x) noexcept { return std::isfinite(x) ? x : 0.0f; }

    static constexpr std::size_t row(BoxContextFeature f) noexcept { return static_cast<std::size_t>(f); }

    std::vector<std::size_t> offset_, cursor_;
    std::vector<float> depth_, u_, v_, epipolar_, reprojection_, scratch_;
    std::vector<float> error_in_;  // e_D then e_Re of the points being computed (empty: none)
    std::vector<Stats> stats_;
    std::vector<std::uint32_t> group_;
    std::vector<float> depth_in_, u_in_, v_in_;
};

}  // namespace mlpslam
