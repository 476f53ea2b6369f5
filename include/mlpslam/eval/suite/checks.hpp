#pragma once
/// @file eval/suite/checks.hpp
/// What each scenario of the evidence suite must show, checked on its summary:
/// - purpose (fatal: the scenario does not do what it is for): `movers-hurt`: median(none) >=
///   1.5 x median(oracle); `boxes-hurt`: median(boxdrop) >= 1.3 x median(oracle);
/// - oracle ceiling (reported, every scenario and drive): median(oracle) <= 1.1 x the best mode's median;
/// - targets (reported): full's median <= 1.05 x min(median none, median boxdrop); where
///   movers-hurt: full <= 1.25 x oracle and full below none on >= 80 % of the paired replicates
///   (4 of 5); where boxes-hurt: full below boxdrop on >= 80 %; on a drive: full's median <=
///   none's and < boxdrop's (instead of the 1.05 one).
/// A check whose modes the suite does not run is left out; one whose modes have no run fails.

#include <mlpslam/eval/suite/spec.hpp>
#include <mlpslam/eval/suite/summary.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::eval {

/// How much a check weighs.
enum class SuiteCheckKind : std::uint8_t {
    Purpose,        ///< what the scenario is for: a failure fails the suite
    OracleCeiling,  ///< the oracle near the best mode (reported)
    Target,         ///< what the paper's pipeline should reach (reported)
};

[[nodiscard]] constexpr std::string_view to_string(SuiteCheckKind k) noexcept {
    switch (k) {
        case SuiteCheckKind::Purpose: return "purpose";
        case SuiteCheckKind::OracleCeiling: return "oracle ceiling";
        case SuiteCheckKind::Target: break;
    }
    return "target";
}

/// One check of one scenario or drive.
struct SuiteCheck {
    std::string entry;  ///< the scenario or drive
    std::string name;   ///< "movers-hurt", "oracle-ceiling", "full-vs-none", ...
    SuiteCheckKind kind = SuiteCheckKind::Target;
    bool passed = false;
    double value = std::numeric_limits<double>::quiet_NaN();  ///< the measured ratio or fraction (NaN: no runs)
    double threshold = std::numeric_limits<double>::quiet_NaN();
    std::string numbers;   ///< the medians and the ratio, e.g. "none 0.912 m / oracle 0.304 m = 3.00 x (>= 1.50 x)"
    std::string sentence;  ///< what it means, one sentence

    [[nodiscard]] bool fatal() const noexcept { return kind == SuiteCheckKind::Purpose; }
};

/// The thresholds of the checks (the suite's definition; see the file comment).
struct SuiteCheckThresholds {
    double movers_hurt = 1.5;            ///< none / oracle at least
    double boxes_hurt = 1.3;             ///< boxdrop / oracle at least
    double oracle_ceiling = 1.1;         ///< oracle / best at most
    double full_vs_baselines = 1.05;     ///< full / min(none, boxdrop) at most
    double full_vs_oracle = 1.25;        ///< full / oracle at most, where movers hurt
    double paired_win_fraction = 0.8;    ///< share of paired replicates full must win
};

namespace detail {

/// `v` with three decimals ("-" for NaN).
[[nodiscard]] inline std::string fixed3(double v) {
    if (std::isnan(v)) return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", v);
    return b;
}
[[nodiscard]] inline std::string metres(double v) { return std::isnan(v) ? "no runs" : fixed3(v) + " m"; }
[[nodiscard]] inline std::string times(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f x", v);
    return b;
}
[[nodiscard]] inline std::string percent(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f %%", 100.0 * v);
    return b;
}

/// a / b as a check: a ratio `a`/`b` compared with `limit` (at least, or at most).
[[nodiscard]] inline SuiteCheck ratio_check(const SuiteEntrySummary& s, std::string name, SuiteCheckKind kind,
                                            std::string_view a_name, double a, std::string_view b_name, double b,
                                            double limit, bool at_least, std::string_view pass_text,
                                            std::string_view fail_text) {
    SuiteCheck c;
    c.entry = s.entry->name, c.name = std::move(name), c.kind = kind, c.threshold = limit;
    c.numbers = std::string(a_name) + " " + metres(a) + " / " + std::string(b_name) + " " + metres(b);
    if (std::isnan(a) || std::isnan(b) || !(b > 0)) {
        c.passed = false;
        c.numbers += " (" + std::string(at_least ? ">= " : "<= ") + times(limit) + ")";
        c.sentence = "Cannot be checked: " + std::string(std::isnan(a) ? a_name : b_name) +
                     (std::isnan(a) || std::isnan(b) ? " has no run." : " has a zero median.");
        return c;
    }
    c.value = a / b;
    c.passed = at_least ? c.value >= limit : c.value <= limit;
    c.numbers += " = " + times(c.value) + " (" + (at_least ? ">= " : "<= ") + times(limit) + ")";
    c.sentence = std::string(c.passed ? pass_text : fail_text);
    return c;
}

/// Full below `other` on at least `fraction` of the paired replicates.
[[nodiscard]] inline SuiteCheck win_check(const SuiteEntrySummary& s, const SuitePairedComparison& p, double fraction,
                                          std::string_view why) {
    SuiteCheck c;
    c.entry = s.entry->name, c.name = "full-beats-" + p.other, c.kind = SuiteCheckKind::Target, c.threshold = fraction;
    c.value = p.paired > 0 ? p.win_fraction() : std::numeric_limits<double>::quiet_NaN();
    c.passed = p.paired > 0 && p.win_fraction() >= fraction - 1e-12;
    c.numbers = "full lower on " + std::to_string(p.wins) + " of " + std::to_string(p.paired) + " paired " +
                std::string(s.entry->replicate_word()) + "s (>= " + percent(fraction) + ")";
    c.sentence = p.paired == 0 ? "Cannot be checked: no replicate has both runs."
                 : c.passed   ? "full beats " + p.other + " on most replicates, " + std::string(why) + "."
                              : "full does not beat " + p.other + " often enough, " + std::string(why) + ".";
    return c;
}

}  // namespace detail

/// Runs every check on every summary, in the order: purpose, oracle ceiling, targets.
[[nodiscard]] inline std::vector<SuiteCheck> check_suite(std::span<const SuiteEntrySummary> summaries,
                                                         const SuiteCheckThresholds& t = {}) {
    using detail::ratio_check;
    std::vector<SuiteCheck> out;
    for (const SuiteEntrySummary& s : summaries) {
        const SuiteEntry& e = *s.entry;
        const bool has_none = s.find("none"), has_oracle = s.find("oracle"), has_boxdrop = s.find("boxdrop"),
                   has_full = s.find("full");
        const double none = s.median("none"), oracle = s.median("oracle"), boxdrop = s.median("boxdrop"),
                     full = s.median("full");
        if (e.purpose == SuitePurpose::MoversHurt && has_none && has_oracle)
            out.push_back(ratio_check(s, "movers-hurt", SuiteCheckKind::Purpose, "none", none, "oracle", oracle,
                                      t.movers_hurt, true,
                                      "Moving objects hurt the unfiltered tracker: the scenario shows what it is for.",
                                      "Moving objects barely hurt the unfiltered tracker: the scenario does not show "
                                      "what it is for."));
        if (e.purpose == SuitePurpose::BoxesHurt && has_boxdrop && has_oracle)
            out.push_back(ratio_check(s, "boxes-hurt", SuiteCheckKind::Purpose, "boxdrop", boxdrop, "oracle", oracle,
                                      t.boxes_hurt, true,
                                      "Dropping every box costs the tracker accuracy: the scenario shows what it is for.",
                                      "Dropping every box barely costs anything: the scenario does not show what it "
                                      "is for."));
        if (has_oracle) {
            const SuiteModeSummary* best = nullptr;
            for (const SuiteModeSummary& m : s.modes)
                if (!std::isnan(m.ate.median) && (best == nullptr || m.ate.median < best->ate.median)) best = &m;
            const std::string best_name = best != nullptr ? "best (" + best->mode + ")" : std::string("best");
            out.push_back(ratio_check(s, "oracle-ceiling", SuiteCheckKind::OracleCeiling, "oracle", oracle, best_name,
                                      best != nullptr ? best->ate.median : std::numeric_limits<double>::quiet_NaN(),
                                      t.oracle_ceiling, false,
                                      "The oracle is at or near the best mode: dropping the truly moving boxes is the "
                                      "ceiling it should be.",
                                      "A mode beats the oracle by a wide margin: what limits the tracker here is not "
                                      "the moving objects alone."));
        }
        if (!has_full) continue;
        if (e.is_drive()) {
            if (has_none && has_boxdrop) {
                SuiteCheck c;
                c.entry = e.name, c.name = "full-vs-none-and-boxdrop", c.kind = SuiteCheckKind::Target;
                c.numbers = "full " + detail::metres(full) + ", none " + detail::metres(none) + ", boxdrop " +
                            detail::metres(boxdrop) + " (full <= none and < boxdrop)";
                c.passed = full <= none && full < boxdrop;  // false for any NaN
                c.value = full;
                c.sentence = c.passed ? "On the real drive full is at least as good as no filter and better than "
                                        "dropping every box."
                                      : "On the real drive full is worse than no filter or not better than dropping "
                                        "every box.";
                out.push_back(std::move(c));
            }
        } else if (has_none || has_boxdrop) {
            // the better of the two baselines the suite runs (a baseline without runs: not checkable)
            double base = has_none ? none : boxdrop;
            std::string base_name = has_none ? "none" : "boxdrop";
            if (has_none && has_boxdrop) {
                if (std::isnan(none) && !std::isnan(boxdrop)) base = boxdrop, base_name = "boxdrop";
                if (!std::isnan(none) && !std::isnan(boxdrop))
                    base = std::fmin(none, boxdrop), base_name = boxdrop < none ? "boxdrop" : "none";
            }
            out.push_back(ratio_check(s, "full-vs-baselines", SuiteCheckKind::Target, "full", full, base_name, base,
                                      t.full_vs_baselines, false,
                                      "full is as good as the better baseline (" + base_name + ").",
                                      "full is worse than the better baseline (" + base_name + ")."));
        }
        if (e.purpose == SuitePurpose::MoversHurt) {
            if (has_oracle)
                out.push_back(ratio_check(s, "full-vs-oracle", SuiteCheckKind::Target, "full", full, "oracle", oracle,
                                          t.full_vs_oracle, false, "full comes close to the oracle where movers hurt.",
                                          "full stays far from the oracle where movers hurt."));
            if (const SuitePairedComparison* p = s.pair("none"))
                out.push_back(detail::win_check(s, *p, t.paired_win_fraction, "where movers hurt"));
        }
        if (e.purpose == SuitePurpose::BoxesHurt)
            if (const SuitePairedComparison* p = s.pair("boxdrop"))
                out.push_back(detail::win_check(s, *p, t.paired_win_fraction, "where dropping every box hurts"));
    }
    return out;
}

/// The fatal checks that failed.
[[nodiscard]] inline std::vector<const SuiteCheck*> failed_purposes(std::span<const SuiteCheck> checks) {
    std::vector<const SuiteCheck*> out;
    for (const SuiteCheck& c : checks)
        if (c.fatal() && !c.passed) out.push_back(&c);
    return out;
}

}  // namespace mlpslam::eval
