#pragma once
/// @file stages/point_batch.hpp
/// PointBatch: the one input every classifier reads. Per point the three raw errors
/// (feature-major, the layout the MLP kernels read), the box-context rows, the box (group) it
/// belongs to and its depth; and per group the sorted depths of every point of that box, which
/// the depth clustering of CfpLike runs on (a batch may hold only some points of a box, as a
/// test split or a frame's candidates do, while the clustering must see them all).
///
/// PointBatchBuilder fills one from per-point arrays (a labelled dataset's rows: see
/// eval/dataset_batch.hpp), from a live frame after DepthFilter and ErrorFeatureGenerator, or as a
/// subset of another batch. It keeps its scratch, so once warmed up it does not allocate.

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/stages/box_context.hpp>
#include <mlpslam/stages/depth_filter.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// The valid depths of every point of each group, sorted ascending per group (compressed rows:
/// group g's depths are depth_m[offset[g] .. offset[g + 1])).
struct GroupDepths {
    std::vector<std::size_t> offset{0};
    std::vector<float> depth_m;

    /// Number of groups.
    [[nodiscard]] std::size_t group_count() const noexcept { return offset.empty() ? 0 : offset.size() - 1; }
    /// The sorted valid depths of group g (empty for a group out of range).
    [[nodiscard]] std::span<const float> depths(std::size_t g) const noexcept {
        if (g >= group_count()) return {};
        return {depth_m.data() + offset[g], offset[g + 1] - offset[g]};
    }
};

/// One batch of points for a classifier (see the file comment).
struct PointBatch {
    FeatureBatch errors;                    ///< kErrorFeatureCount x n, raw, rows e_I, e_D, e_Re
    FeatureBatch box_context;               ///< kBoxContextFeatureCount x n when has_box_context, else 0 x n
    std::vector<std::uint32_t> group;       ///< box of each point (BoxContext::kNoGroup: none); empty without boxes
    std::vector<float> depth_m;             ///< depth of each point (<= 0 or non-finite: none)
    std::vector<std::size_t> source_index;  ///< the point's index in what it was built from (dataset row, frame point)
    GroupDepths group_depths;               ///< per group, the depths the clustering sees
    bool has_box_context = false;           ///< box_context, group and group_depths are filled

    /// Number of points.
    [[nodiscard]] std::size_t size() const noexcept { return errors.count(); }
    [[nodiscard]] bool empty() const noexcept { return size() == 0; }
    /// The grouping as a view (empty spans without box context).
    [[nodiscard]] BoxContext context() const noexcept {
        if (!has_box_context) return {};
        return {group, depth_m};
    }
};

/// Which points of a live frame a batch holds.
enum class FramePoints : std::uint8_t {
    Candidates,  ///< labels[i] == Candidate: what the classifier judges in the pipeline
    All,         ///< every correspondence
};

/// Builds PointBatches; reuses its buffers, so it allocates only while a batch outgrows them.
class PointBatchBuilder {
public:
    /// From per-point arrays: `errors` has the 3 error rows for n points; `group` (n entries, or
    /// empty for no box information), `depth_m`, `u2`, `v2` (n entries each). Every point is in
    /// the batch and in the clustering population. Box context is computed when `group` is given.
    /// @throws InvalidArgument when sizes differ or `errors` has fewer than 3 rows.
    void build(FeatureView errors, std::span<const std::uint32_t> group, std::span<const float> depth_m,
               std::span<const float> u2, std::span<const float> v2, PointBatch& out) {
        const std::size_t n = errors.count;
        if (errors.dims < kErrorFeatureCount)
            throw InvalidArgument("PointBatchBuilder: the errors have " + std::to_string(errors.dims) + " rows, expected 3");
        if (depth_m.size() != n || (!group.empty() && (group.size() != n || u2.size() != n || v2.size() != n)))
            throw InvalidArgument("PointBatchBuilder: errors, groups, depths and pixels differ in size");
        copy_errors(errors, out);
        out.depth_m.assign(depth_m.begin(), depth_m.end());
        out.source_index.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.source_index[i] = i;
        out.has_box_context = !group.empty();
        if (!out.has_box_context) {
            clear_context(out);
            return;
        }
        out.group.assign(group.begin(), group.end());
        context_.compute(BoxContext{group, depth_m}, u2, v2, out.box_context, errors);
        fill_group_depths(group, depth_m, out.group_depths);
    }

    /// From a live frame after DepthFilter (labels, box_of_point, `stats` = box_stats()) and
    /// ErrorFeatureGenerator (errors): the points chosen by `points`, their errors, and box context
    /// computed over every point of each box (groups are box indices).
    /// @throws InvalidArgument when the frame's per-point results do not match its correspondences
    /// (run DepthFilter and ErrorFeatureGenerator first).
    void build(const FrameData& frame, std::span<const BoxDepthStats> stats, PointBatch& out,
               FramePoints points = FramePoints::Candidates,
               BoxPositionReference reference = BoxPositionReference::PointExtent) {
        const std::size_t n = frame.correspondences.size();
        if (frame.labels.size() != n || frame.errors.size() != n || frame.box_of_point.size() != n)
            throw InvalidArgument("PointBatchBuilder: the frame's labels, errors and box_of_point must have one entry "
                                  "per correspondence (run DepthFilter and ErrorFeatureGenerator first)");
        context_.compute(frame, stats, all_context_, reference);  // validates box indices
        selected_.clear();
        for (std::size_t i = 0; i < n; ++i)
            if (points == FramePoints::All || frame.labels[i] == PointLabel::Candidate) selected_.push_back(i);
        const std::size_t m = selected_.size();
        out.errors.resize(kErrorFeatureCount, m);
        out.group.resize(m);
        out.depth_m.resize(m);
        out.source_index.assign(selected_.begin(), selected_.end());
        for (std::size_t k = 0; k < m; ++k) {
            const std::size_t i = selected_[k];
            const ErrorFeature& e = frame.errors[i];
            out.errors(kIntensityFeature, k) = e.intensity;
            out.errors(kEpipolarFeature, k) = e.epipolar_px;
            out.errors(kReprojectionFeature, k) = e.reprojection_px2;
            const int b = frame.box_of_point[i];
            out.group[k] = b < 0 ? BoxContext::kNoGroup : static_cast<std::uint32_t>(b);
            out.depth_m[k] = frame.correspondences[i].depth1_m;
        }
        gather_points(all_context_, selected_, out.box_context);
        group_all_.resize(n);
        depth_all_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const int b = frame.box_of_point[i];
            group_all_[i] = b < 0 ? BoxContext::kNoGroup : static_cast<std::uint32_t>(b);
            depth_all_[i] = frame.correspondences[i].depth1_m;
        }
        fill_group_depths(group_all_, depth_all_, out.group_depths, stats.size());
        out.has_box_context = true;
    }

    /// The points `rows` of `all`, in that order; the clustering population (group_depths) is
    /// kept whole, so a subset clusters its boxes as the full batch does. source_index follows
    /// `all`'s.
    /// @throws InvalidArgument for a row out of range.
    void select(const PointBatch& all, std::span<const std::size_t> rows, PointBatch& out) {
        gather_points(all.errors, rows, out.errors);
        out.depth_m.resize(rows.size());
        out.source_index.resize(rows.size());
        for (std::size_t k = 0; k < rows.size(); ++k) {
            out.depth_m[k] = all.depth_m[rows[k]];
            out.source_index[k] = all.source_index[rows[k]];
        }
        out.has_box_context = all.has_box_context;
        if (!all.has_box_context) {
            clear_context(out);
            return;
        }
        gather_points(all.box_context, rows, out.box_context);
        out.group.resize(rows.size());
        for (std::size_t k = 0; k < rows.size(); ++k) out.group[k] = all.group[rows[k]];
        out.group_depths.offset.assign(all.group_depths.offset.begin(), all.group_depths.offset.end());
        out.group_depths.depth_m.assign(all.group_depths.depth_m.begin(), all.group_depths.depth_m.end());
    }

    /// Appends the points of `more` to `out` (training data pooled from several sources). The
    /// groups of `more` are renumbered after those of `out`, so the boxes of different sources
    /// stay apart, and its clustering population comes along; source_index is kept as it was in
    /// each (it indexes its own source).
    /// @throws InvalidArgument when one batch has box context and the other, not empty, has none.
    static void append(const PointBatch& more, PointBatch& out) {
        if (more.empty() && more.group_depths.group_count() == 0) return;
        if (out.empty() && out.group_depths.group_count() == 0) {
            out = more;
            return;
        }
        if (out.has_box_context != more.has_box_context)
            throw InvalidArgument("PointBatchBuilder::append: one batch has box context, the other has none");
        const std::size_t n0 = out.size(), n1 = more.size();
        auto concat = [&](const FeatureBatch& a, const FeatureBatch& b) {
            FeatureBatch c(a.dims(), n0 + n1);
            for (std::size_t d = 0; d < a.dims(); ++d) {
                std::copy_n(a.row(d).data(), n0, c.row(d).data());
                std::copy_n(b.row(d).data(), n1, c.row(d).data() + n0);
            }
            return c;
        };
        out.errors = concat(out.errors, more.errors);
        out.box_context = concat(out.box_context, more.box_context);
        out.depth_m.insert(out.depth_m.end(), more.depth_m.begin(), more.depth_m.end());
        out.source_index.insert(out.source_index.end(), more.source_index.begin(), more.source_index.end());
        if (!out.has_box_context) return;
        const auto first_group = static_cast<std::uint32_t>(out.group_depths.group_count());
        for (auto g : more.group) out.group.push_back(g == BoxContext::kNoGroup ? g : g + first_group);
        const std::size_t depth0 = out.group_depths.depth_m.size();
        for (std::size_t g = 1; g < more.group_depths.offset.size(); ++g)
            out.group_depths.offset.push_back(depth0 + more.group_depths.offset[g]);
        out.group_depths.depth_m.insert(out.group_depths.depth_m.end(), more.group_depths.depth_m.begin(),
                                        more.group_depths.depth_m.end());
    }

private:
    static void copy_errors(FeatureView errors, PointBatch& out) {
        out.errors.resize(kErrorFeatureCount, errors.count);
        for (std::size_t d = 0; d < kErrorFeatureCount; ++d)
            std::copy_n(errors.row(d).data(), errors.count, out.errors.row(d).data());
    }
    static void clear_context(PointBatch& out) {
        out.box_context.resize(0, out.errors.count());
        out.group.clear();
        out.group_depths.offset.assign(1, 0);
        out.group_depths.depth_m.clear();
    }
    // Counting sort of the valid depths by group, then a sort inside each group.
    static void fill_group_depths(std::span<const std::uint32_t> group, std::span<const float> depth_m, GroupDepths& out,
                                  std::size_t min_groups = 0) {
        std::size_t groups = min_groups;
        for (auto g : group)
            if (g != BoxContext::kNoGroup) groups = std::max<std::size_t>(groups, std::size_t{g} + 1);
        out.offset.assign(groups + 1, 0);
        for (std::size_t i = 0; i < group.size(); ++i)
            if (group[i] != BoxContext::kNoGroup && is_valid_depth(depth_m[i])) ++out.offset[group[i] + 1];
        for (std::size_t g = 0; g < groups; ++g) out.offset[g + 1] += out.offset[g];
        out.depth_m.resize(out.offset[groups]);
        std::size_t* cursor = out.offset.data();  // offset[g] advanced while filling, restored below
        for (std::size_t i = 0; i < group.size(); ++i)
            if (group[i] != BoxContext::kNoGroup && is_valid_depth(depth_m[i])) out.depth_m[cursor[group[i]]++] = depth_m[i];
        // cursor[g] now equals the old offset[g + 1]: shift back
        for (std::size_t g = groups; g-- > 0;) out.offset[g + 1] = out.offset[g];
        out.offset[0] = 0;
        for (std::size_t g = 0; g < groups; ++g)
            std::sort(out.depth_m.begin() + static_cast<std::ptrdiff_t>(out.offset[g]),
                      out.depth_m.begin() + static_cast<std::ptrdiff_t>(out.offset[g + 1]));
    }

    BoxContextFeatures context_;
    FeatureBatch all_context_;
    std::vector<std::size_t> selected_;
    std::vector<std::uint32_t> group_all_;
    std::vector<float> depth_all_;
};

}  // namespace mlpslam
