#pragma once
/// @file pipeline/modes.hpp
/// What FilterPipeline can do with a frame (its modes), what it reports per stage (timings) and
/// its settings.

#include <mlpslam/baselines/rules.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/stages/depth_filter.hpp>
#include <mlpslam/stages/error_features.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace mlpslam {

/// Which points each of the two poses uses, and what judges the in-box candidates.
/// @note The paper's Tables 2 and 5: "ORB-SLAM2" = None, DynaSLAM-like = BoxDrop, "object
/// tracking only" = Boxes, "MLP only" = ClassifierOnly, the paper's system = Full; its Table 1
/// rules in the MLP's place = Epipolar, PointSlot, Cfp.
enum class FilterMode : std::uint8_t {
    None,            ///< every point, one pose (no filter: ORB-SLAM2-like)
    Oracle,          ///< drop the points in boxes of objects that truly move (ground truth; diagnosis only)
    BoxDrop,         ///< drop every point in a box of a potentially dynamic class (DynaSLAM-like)
    Boxes,           ///< drop in-box points except DepthFilter background (the paper's "object tracking only")
    ClassifierOnly,  ///< no boxes: coarse pose from every point, the classifier judges every point ("MLP only")
    Full,            ///< DepthFilter, coarse pose, errors, classifier on the candidates, fine pose (the paper)
    Epipolar,        ///< Full with the EpipolarOnly rule as the classifier
    PointSlot,       ///< Full with the PointSlotLike rule as the classifier
    Cfp,             ///< Full with the CfpLike rule as the classifier
};

/// What a mode is and what it needs: the one table every parser, message and check reads.
struct FilterModeInfo {
    FilterMode mode;
    std::string_view name;         ///< as the command line spells it
    FilterMode stages;             ///< the stage order it runs (a rule mode runs Full's)
    bool needs_boxes;              ///< reads object boxes
    bool needs_classifier;         ///< judges points with a classifier (the MLP or a rule)
    bool needs_mlp;                ///< the classifier is the MLP (weights)
    std::optional<Rule> rule;      ///< the classifier is this rule, fitted on a labelled CSV
    /// The evidence stage acts unless told otherwise (DynamicBeliefConfig::enabled unset): the
    /// mode its settings were chosen for on the training streets (docs/belief.md). The other
    /// classifier modes are single-frame baselines unless it is switched on.
    bool evidence_by_default;
    std::string_view description;  ///< one line for help texts
};

/// Every mode, in FilterMode order.
inline constexpr std::array<FilterModeInfo, 9> kFilterModes{{
    {FilterMode::None, "none", FilterMode::None, false, false, false, std::nullopt, false, "every point, one pose (no filter)"},
    {FilterMode::Oracle, "oracle", FilterMode::Oracle, true, false, false, std::nullopt, false,
     "drop the boxes of truly moving objects (ground truth)"},
    {FilterMode::BoxDrop, "boxdrop", FilterMode::BoxDrop, true, false, false, std::nullopt, false,
     "drop every potentially dynamic box (DynaSLAM-like)"},
    {FilterMode::Boxes, "boxes", FilterMode::Boxes, true, false, false, std::nullopt, false,
     "drop in-box points but the depth filter's background"},
    {FilterMode::ClassifierOnly, "mlp", FilterMode::ClassifierOnly, false, true, true, std::nullopt, false,
     "no boxes, the MLP judges every point"},
    {FilterMode::Full, "full", FilterMode::Full, true, true, true, std::nullopt, true, "the paper's pipeline with the MLP"},
    {FilterMode::Epipolar, "epipolar", FilterMode::Full, true, true, false, Rule::Epipolar, false,
     "the full pipeline with the e_D rule"},
    {FilterMode::PointSlot, "pointslot", FilterMode::Full, true, true, false, Rule::PointSlot, false,
     "the full pipeline with the PointSLOT-like rule"},
    {FilterMode::Cfp, "cfp", FilterMode::Full, true, true, false, Rule::Cfp, false, "the full pipeline with the CFP-like rule"},
}};

static_assert(
    [] {
        for (std::size_t k = 0; k < kFilterModes.size(); ++k)
            if (kFilterModes[k].mode != static_cast<FilterMode>(k)) return false;
        return true;
    }(),
    "kFilterModes must list the modes in FilterMode order");

/// The table row of a mode.
[[nodiscard]] constexpr const FilterModeInfo& mode_info(FilterMode m) noexcept {
    return kFilterModes[static_cast<std::size_t>(m)];
}

/// Name of a mode as the command line spells it ("mlp" for ClassifierOnly).
[[nodiscard]] constexpr std::string_view to_string(FilterMode m) noexcept { return mode_info(m).name; }

/// Parses a mode name (see kFilterModes); nullopt for anything else.
[[nodiscard]] constexpr std::optional<FilterMode> parse_filter_mode(std::string_view s) noexcept {
    for (const FilterModeInfo& i : kFilterModes)
        if (i.name == s) return i.mode;
    return std::nullopt;
}

/// Every mode name, comma-separated, for messages and help texts.
[[nodiscard]] inline std::string filter_mode_names() {
    std::string out;
    for (const FilterModeInfo& i : kFilterModes) (out += out.empty() ? "" : ", ") += i.name;
    return out;
}

/// The stage order a mode runs (Full for the rule modes).
[[nodiscard]] constexpr FilterMode stage_order(FilterMode m) noexcept { return mode_info(m).stages; }
/// True for the modes whose labels come from a classifier (the MLP or a rule).
[[nodiscard]] constexpr bool uses_classifier(FilterMode m) noexcept { return mode_info(m).needs_classifier; }
/// True for the modes whose classifier is the MLP.
[[nodiscard]] constexpr bool uses_mlp(FilterMode m) noexcept { return mode_info(m).needs_mlp; }
/// The rule of a rule mode; nullopt otherwise.
[[nodiscard]] constexpr std::optional<Rule> rule_of(FilterMode m) noexcept { return mode_info(m).rule; }
/// True for the mode whose evidence stage acts unless told otherwise (Full).
[[nodiscard]] constexpr bool evidence_by_default(FilterMode m) noexcept { return mode_info(m).evidence_by_default; }
/// Whether evidence over time acts in mode `m` given the user's setting
/// (DynamicBeliefConfig::enabled): never in a mode without a classifier; unset, the mode's
/// default. The one rule FilterPipeline::belief_active and the reports of `run` and
/// `run_orbslam2` follow.
[[nodiscard]] constexpr bool evidence_active(FilterMode m, std::optional<bool> setting) noexcept {
    return uses_classifier(m) && setting.value_or(evidence_by_default(m));
}
/// Refuses evidence over time asked for (`setting` true) in a mode without a classifier, where
/// FilterPipeline would ignore it: what the runners (vo::VoRunConfig, the ORB-SLAM2 hooks) check.
/// @throws InvalidArgument naming the mode.
inline void check_evidence_setting(FilterMode m, std::optional<bool> setting) {
    if (setting.value_or(false) && !uses_classifier(m))
        throw InvalidArgument("evidence over time (--belief) needs a mode with a classifier, and '" +
                              std::string(to_string(m)) + "' has none");
}
/// True for the modes that read object boxes.
[[nodiscard]] constexpr bool uses_boxes(FilterMode m) noexcept { return mode_info(m).needs_boxes; }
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

/// Who solves the frame's final pose (the fine pose, or the only pose of the one-pose modes).
enum class FinalPose : std::uint8_t {
    Solve,  ///< the pipeline's solver (the default)
    /// The host: a SLAM system that optimises the pose itself over the points the pipeline keeps
    /// (ORB-SLAM2's Optimizer::PoseOptimization, examples/orbslam2/) asks the pipeline for the
    /// labels only. The coarse pose of the classifier modes is still solved (the errors need
    /// it); the final solve is skipped: report.fine is the coarse pose (one-pose modes: not
    /// solved, ok false, failure None) and frame.fine_motion the coarse motion (or the prior).
    Host,
};

/// Settings of FilterPipeline.
struct PipelineConfig {
    FilterMode mode = FilterMode::Full;
    FinalPose final_pose = FinalPose::Solve;
    DepthFilterConfig depth_filter;
    ErrorFeatureConfig error_features;
    /// Boxes of classes that are not potentially dynamic (Misc, Unknown) are ignored by every mode.
    bool ignore_static_classes = true;
};

}  // namespace mlpslam
