#pragma once
/// @file pipeline/modes.hpp
/// What FilterPipeline can do with a frame (its modes), what it reports per stage (timings) and
/// its settings.

#include <mlpslam/depth_filter.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/error_features.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace mlpslam {

/// Which points each of the two poses uses.
/// @note The paper's Tables 2 and 5: "ORB-SLAM2" = None, DynaSLAM-like = BoxDrop, "object
/// tracking only" = Boxes, "MLP only" = ClassifierOnly, the paper's system = Full.
enum class FilterMode : std::uint8_t {
    None,            ///< every point, one pose (no filter: ORB-SLAM2-like)
    Oracle,          ///< drop the points in boxes of objects that truly move (ground truth; diagnosis only)
    BoxDrop,         ///< drop every point in a box of a potentially dynamic class (DynaSLAM-like)
    Boxes,           ///< drop in-box points except DepthFilter background (the paper's "object tracking only")
    ClassifierOnly,  ///< no boxes: coarse pose from every point, the classifier judges every point ("MLP only")
    Full,            ///< DepthFilter, coarse pose, errors, classifier on the candidates, fine pose (the paper)
};

inline constexpr std::array<std::string_view, 6> kFilterModeNames{"none", "oracle", "boxdrop", "boxes", "mlp", "full"};

/// Name of a mode as the command line spells it ("mlp" for ClassifierOnly).
[[nodiscard]] constexpr std::string_view to_string(FilterMode m) noexcept {
    return kFilterModeNames[static_cast<std::size_t>(m)];
}

/// Parses a mode name (see kFilterModeNames); nullopt for anything else.
[[nodiscard]] constexpr std::optional<FilterMode> parse_filter_mode(std::string_view s) noexcept {
    for (std::size_t k = 0; k < kFilterModeNames.size(); ++k)
        if (kFilterModeNames[k] == s) return static_cast<FilterMode>(k);
    return std::nullopt;
}

/// True for the modes whose labels come from a classifier.
[[nodiscard]] constexpr bool uses_classifier(FilterMode m) noexcept {
    return m == FilterMode::ClassifierOnly || m == FilterMode::Full;
}
/// True for the modes that read object boxes.
[[nodiscard]] constexpr bool uses_boxes(FilterMode m) noexcept {
    return m == FilterMode::Oracle || m == FilterMode::BoxDrop || m == FilterMode::Boxes || m == FilterMode::Full;
}
/// True for the modes that solve two poses (a coarse one, then a fine one from it).
[[nodiscard]] constexpr bool coarse_to_fine(FilterMode m) noexcept { return uses_classifier(m); }

/// Wall-clock time of each stage of one FilterPipeline::process call, milliseconds. A stage a
/// mode does not run reads 0.
struct StageTimings {
    double depth_filter_ms = 0;
    double coarse_pose_ms = 0;
    double error_features_ms = 0;
    double box_context_ms = 0;
    double classifier_ms = 0;
    double fine_pose_ms = 0;  ///< the only pose of the one-pose modes
    double total_ms = 0;

    /// What the filters add to a plain tracker (everything but the coarse pose, which a tracker
    /// without filters solves anyway): depth filter, errors, box context, classifier, fine pose.
    [[nodiscard]] double filter_overhead_ms() const noexcept {
        return depth_filter_ms + error_features_ms + box_context_ms + classifier_ms + fine_pose_ms;
    }
};

/// Settings of FilterPipeline.
struct PipelineConfig {
    FilterMode mode = FilterMode::Full;
    DepthFilterConfig depth_filter;
    ErrorFeatureConfig error_features;
    /// Boxes of classes that are not potentially dynamic (Misc, Unknown) are ignored by every mode.
    bool ignore_static_classes = true;
};

}  // namespace mlpslam
