#pragma once
/// @file baselines/rules.hpp
/// The three rules of Table 1 by name, and the one factory that builds them: what `mlpslam run`
/// puts in the classifier's place in a rule mode and what the evaluation protocol fits.

#include <mlpslam/baselines/cfp_like.hpp>
#include <mlpslam/baselines/error_threshold.hpp>
#include <mlpslam/classify/normalization.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <variant>

namespace mlpslam {

/// A rule-based classifier of the paper's Table 1.
enum class Rule : std::uint8_t {
    Epipolar,   ///< EpipolarOnly: e_D above a threshold (DS-SLAM)
    PointSlot,  ///< PointSlotLike: e_Re above a threshold, PointSLOT's per-object vote
    Cfp,        ///< CfpLike: DBSCAN on the box's depths, then e_Re and e_D thresholds (CFP-SLAM)
};

/// The names of the rules, in Rule order (the command line's spelling).
inline constexpr std::array<std::string_view, 3> kRuleNames{"epipolar", "pointslot", "cfp"};

/// Name of a rule.
[[nodiscard]] constexpr std::string_view to_string(Rule r) noexcept { return kRuleNames[static_cast<std::size_t>(r)]; }

/// Parses a rule name; nullopt for anything else.
[[nodiscard]] constexpr std::optional<Rule> parse_rule(std::string_view s) noexcept {
    for (std::size_t k = 0; k < kRuleNames.size(); ++k)
        if (kRuleNames[k] == s) return static_cast<Rule>(k);
    return std::nullopt;
}

/// Any of the rules (unfitted until fit() is called on it).
using RuleClassifier = std::variant<EpipolarOnly, PointSlotLike, CfpLike>;

/// Builds rule `r` on errors scaled by `scaling`; `cfp` configures CfpLike only.
[[nodiscard]] inline RuleClassifier make_rule(Rule r, ErrorScaling scaling, const CfpLikeConfig& cfp = {}) {
    switch (r) {
        case Rule::Epipolar: return RuleClassifier(std::in_place_type<EpipolarOnly>, scaling);
        case Rule::PointSlot: return RuleClassifier(std::in_place_type<PointSlotLike>, scaling);
        case Rule::Cfp: break;
    }
    return RuleClassifier(std::in_place_type<CfpLike>, scaling, cfp);
}

}  // namespace mlpslam
