#pragma once
/// @file eval/suite/summary.hpp
/// The evidence suite's numbers: one RunResult per (scenario or drive, replicate, mode), their
/// order statistics per scenario and mode (n, median, quartiles, min, max, the live scores' medians),
/// and the paired comparison of `full` with `none`, `boxdrop` and `oracle` on the same replicates.
/// Eigen/std only; the order statistics are statistics.hpp's SampleStats.

#include <mlpslam/eval/suite/spec.hpp>
#include <mlpslam/pipeline/modes.hpp>
#include <mlpslam/statistics.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::eval {

/// Live labels scored against the ground truth, dynamic positive (one of `mlpslam run --json`'s
/// live_labels.candidates or live_labels.observable).
struct SuiteLiveLabels {
    double precision = 0;
    double recall = 0;
    double f1 = 0;
    std::size_t points = 0;
};

/// One run of the suite.
struct SuiteRunResult {
    std::string name;             ///< the scenario or the drive (SuiteEntry::name)
    std::uint64_t replicate = 0;  ///< the seed, or the drive's first frame
    std::string mode;             ///< as the command line spells it
    double ate_rmse_m = std::numeric_limits<double>::quiet_NaN();
    std::size_t frames = 0;
    std::size_t failures = 0;  ///< frames the tracker failed on
    std::size_t translation_unobservable_frames = 0;
    std::optional<SuiteLiveLabels> live;  ///< the points the classifier judged; absent when the run scores none
    /// Those of them whose motion the frame pair can show (live_labels.observable, the issue's
    /// live F1); absent when the run does not report it.
    std::optional<SuiteLiveLabels> observable;
    /// The share of static in-box points refused (live_labels.static_point_loss); NaN when absent.
    double static_point_loss = std::numeric_limits<double>::quiet_NaN();
};

/// One mode of one scenario or drive.
struct SuiteModeSummary {
    std::string mode;
    SampleStats ate;                       ///< ATE RMSE over the replicates, m
    std::vector<std::uint64_t> replicates; ///< the replicates that have a run, in the suite's order
    std::vector<double> ate_values;        ///< their ATE, in the same order
    double live_f1_median = std::numeric_limits<double>::quiet_NaN();  ///< NaN when no run scores labels
    /// Medians over the runs that score observable candidates (NaN when none does).
    double observable_precision_median = std::numeric_limits<double>::quiet_NaN();
    double observable_recall_median = std::numeric_limits<double>::quiet_NaN();
    double observable_f1_median = std::numeric_limits<double>::quiet_NaN();
    /// Median over the runs that report it (NaN when none does).
    double static_point_loss_median = std::numeric_limits<double>::quiet_NaN();
    std::size_t failures = 0;                        ///< failed frames over every run
    std::size_t translation_unobservable_frames = 0; ///< over every run
};

/// `mode` (full) against `other` on the replicates both have.
struct SuitePairedComparison {
    std::string mode;
    std::string other;
    std::size_t paired = 0;  ///< replicates with a finite ATE in both
    std::size_t wins = 0;    ///< of them, those where `mode`'s ATE is strictly lower
    double median_ratio = std::numeric_limits<double>::quiet_NaN();  ///< median of ATE(mode) / ATE(other)

    [[nodiscard]] double win_fraction() const noexcept {
        return paired > 0 ? static_cast<double>(wins) / static_cast<double>(paired) : 0.0;
    }
};

/// One scenario or drive: its modes in the suite's order and the paired comparisons.
struct SuiteEntrySummary {
    const SuiteEntry* entry = nullptr;  ///< into the SuiteSpec summarised (must outlive this)
    std::vector<SuiteModeSummary> modes;
    std::vector<SuitePairedComparison> paired;

    /// The summary of `mode`, or nullptr when the suite does not run it.
    [[nodiscard]] const SuiteModeSummary* find(std::string_view mode) const noexcept {
        for (const SuiteModeSummary& m : modes)
            if (m.mode == mode) return &m;
        return nullptr;
    }
    /// The median ATE of `mode`; NaN when the suite does not run it or it has no run.
    [[nodiscard]] double median(std::string_view mode) const noexcept {
        const SuiteModeSummary* m = find(mode);
        return m != nullptr ? m->ate.median : std::numeric_limits<double>::quiet_NaN();
    }
    /// The paired comparison of full with `other`, or nullptr.
    [[nodiscard]] const SuitePairedComparison* pair(std::string_view other) const noexcept {
        for (const SuitePairedComparison& p : paired)
            if (p.other == other) return &p;
        return nullptr;
    }
};

/// The modes `full` is compared with, on the same replicates.
inline constexpr std::array<FilterMode, 3> kSuitePairedWith{FilterMode::None, FilterMode::BoxDrop, FilterMode::Oracle};

/// `mode` against `other` of one entry, pairing their runs by replicate.
[[nodiscard]] inline SuitePairedComparison paired_comparison(const SuiteModeSummary& mode, const SuiteModeSummary& other) {
    SuitePairedComparison p;
    p.mode = mode.mode, p.other = other.mode;
    std::vector<double> ratios;
    for (std::size_t i = 0; i < mode.replicates.size(); ++i) {
        const auto it = std::find(other.replicates.begin(), other.replicates.end(), mode.replicates[i]);
        if (it == other.replicates.end()) continue;
        const double a = mode.ate_values[i], b = other.ate_values[static_cast<std::size_t>(it - other.replicates.begin())];
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        ++p.paired;
        p.wins += a < b;
        if (b > 0) ratios.push_back(a / b);
    }
    if (!ratios.empty()) p.median_ratio = median_of(ratios);
    return p;
}

/// Summarises `results` per entry of `spec` and mode of `spec.modes` (a result of another entry or
/// mode is left out). The returned summaries point into `spec`.
[[nodiscard]] inline std::vector<SuiteEntrySummary> summarise_suite(const SuiteSpec& spec,
                                                                    std::span<const SuiteRunResult> results) {
    std::vector<SuiteEntrySummary> out;
    for (const SuiteEntry& e : spec.entries) {
        SuiteEntrySummary s;
        s.entry = &e;
        for (FilterMode mode : spec.modes) {
            SuiteModeSummary m;
            m.mode = std::string(to_string(mode));
            std::vector<double> f1, obs_p, obs_r, obs_f1, loss;
            for (std::uint64_t rep : e.replicates)
                for (const SuiteRunResult& r : results) {
                    if (r.name != e.name || r.replicate != rep || r.mode != m.mode) continue;
                    m.replicates.push_back(rep);
                    m.ate_values.push_back(r.ate_rmse_m);
                    m.failures += r.failures;
                    m.translation_unobservable_frames += r.translation_unobservable_frames;
                    if (r.live && r.live->points > 0) f1.push_back(r.live->f1);
                    if (r.observable && r.observable->points > 0) {
                        obs_p.push_back(r.observable->precision);
                        obs_r.push_back(r.observable->recall);
                        obs_f1.push_back(r.observable->f1);
                    }
                    if (std::isfinite(r.static_point_loss)) loss.push_back(r.static_point_loss);
                    break;
                }
            m.ate = sample_stats(m.ate_values);
            auto median_or_nan = [](std::vector<double>& v) {
                return v.empty() ? std::numeric_limits<double>::quiet_NaN() : median_of(v);
            };
            m.live_f1_median = median_or_nan(f1);
            m.observable_precision_median = median_or_nan(obs_p);
            m.observable_recall_median = median_or_nan(obs_r);
            m.observable_f1_median = median_or_nan(obs_f1);
            m.static_point_loss_median = median_or_nan(loss);
            s.modes.push_back(std::move(m));
        }
        if (const SuiteModeSummary* full = s.find(to_string(FilterMode::Full)))
            for (FilterMode other : kSuitePairedWith)
                if (const SuiteModeSummary* o = s.find(to_string(other))) s.paired.push_back(paired_comparison(*full, *o));
        out.push_back(std::move(s));
    }
    return out;
}

}  // namespace mlpslam::eval
