#pragma once
/// @file stages/box_context_inputs.hpp
/// The names of what a point's box says about it: the per-point box grouping (BoxContext,
/// BoxGroups), the box-context inputs an MLP can take beside the three errors (BoxContextFeature,
/// their names as model files and JSON spell them), and the joining of the chosen inputs after
/// the errors. The numbers themselves are computed by BoxContextFeatures (stages/box_context.hpp).

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// Non-owning per-point box grouping: point i belongs to group group[i] (one box in one frame)
/// and has depth depth_m[i] (<= 0 or non-finite: no depth). kNoGroup marks a point in no box.
struct BoxContext {
    static constexpr std::uint32_t kNoGroup = std::numeric_limits<std::uint32_t>::max();
    std::span<const std::uint32_t> group;
    std::span<const float> depth_m;

    [[nodiscard]] std::size_t size() const noexcept { return group.size(); }
};

/// Owning grouping of a whole dataset: group ids are dense, 0..group_count-1, numbered in order of
/// first appearance, so the same file always gives the same ids.
struct BoxGroups {
    std::vector<std::uint32_t> group;
    std::vector<float> depth_m;
    std::size_t group_count = 0;

    [[nodiscard]] BoxContext view() const noexcept { return {group, depth_m}; }
};

/// The box-context features, in the order of their rows.
enum class BoxContextFeature : std::uint8_t {
    DepthZ,        ///< (z - mu) / sigma over the box's valid depths (DepthFilter's statistic); 0 if sigma = 0
    DepthRobustZ,  ///< (z - median) / (1.4826 MAD); 0 if MAD = 0
    BoxU,          ///< u2 relative to the box, 0 (left) .. 1 (right); 0.5 for a box of zero width
    BoxV,          ///< v2 relative to the box, 0 (top) .. 1 (bottom); 0.5 for zero height
    DepthM,        ///< the point's depth z1 in metres (0 when it has none)
    GroupSize,     ///< number of points in the box (valid depth or not)
    /// median over the box's points with a valid depth of log1p(e_Re / px^2); 0 without errors
    BoxReprojection,
    BoxEpipolar,   ///< median over the box's points with a valid depth of e_D in px; 0 without errors
};
/// Number of box-context features.
inline constexpr std::size_t kBoxContextFeatureCount = 8;
/// Names of the box-context features (for model files, JSON, tables).
inline constexpr std::array<std::string_view, kBoxContextFeatureCount> kBoxContextFeatureNames{
    "depth_z", "depth_robust_z", "box_u", "box_v", "depth_m", "group_size", "box_e_re", "box_e_d"};

/// Every box-context feature name in row order, joined by `separator` (messages, help texts).
[[nodiscard]] inline std::string box_context_feature_list(std::string_view separator = ", ") {
    std::string out;
    for (auto k : kBoxContextFeatureNames) (out += out.empty() ? "" : separator) += k;
    return out;
}

/// Parses a box-context feature name.
/// @throws InvalidArgument for an unknown name.
[[nodiscard]] inline BoxContextFeature parse_box_context_feature(std::string_view name) {
    for (std::size_t k = 0; k < kBoxContextFeatureCount; ++k)
        if (kBoxContextFeatureNames[k] == name) return static_cast<BoxContextFeature>(k);
    throw InvalidArgument("unknown box-context feature '" + std::string(name) + "' (" + box_context_feature_list() + ")");
}

/// What the box-relative position is relative to.
enum class BoxPositionReference : std::uint8_t {
    PointExtent,  ///< the bounding range of the box's points (all a labelled CSV knows)
    Rectangle,    ///< the detector's 2-D box (live frames only)
};

/// `errors` (its rows, usually the 3 errors) followed by the chosen rows of `context`, so a
/// classifier with D = errors.dims + selected.size() reads it.
/// @throws InvalidArgument when the point counts differ.
inline void append_box_context(FeatureView errors, FeatureView context, std::span<const BoxContextFeature> selected,
                               FeatureBatch& out) {
    if (errors.count != context.count)
        throw InvalidArgument("append_box_context: " + std::to_string(errors.count) + " error columns but " +
                              std::to_string(context.count) + " context columns");
    out.resize(errors.dims + selected.size(), errors.count);
    for (std::size_t d = 0; d < errors.dims; ++d) std::copy_n(errors.row(d).data(), errors.count, out.row(d).data());
    for (std::size_t k = 0; k < selected.size(); ++k)
        std::copy_n(context.row(static_cast<std::size_t>(selected[k])).data(), errors.count,
                    out.row(errors.dims + k).data());
}

}  // namespace mlpslam
