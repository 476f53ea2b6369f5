#pragma once
/// @file eval/suite/report.hpp
/// The evidence suite's Markdown report: a table of every check at the top, then per scenario
/// or drive a table (mode | n | median ATE | min-max | live F1 median | failed frames), the
/// paired comparisons of full, its checks with PASS/FAIL and its box plot when there is one;
/// and the plain check table the command prints. Eigen/std only.

#include <mlpslam/eval/suite/checks.hpp>
#include <mlpslam/eval/suite/spec.hpp>
#include <mlpslam/eval/suite/summary.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam::eval {

/// What the report says beyond the numbers.
struct SuiteReportOptions {
    std::string title = "Evidence suite";
    /// (entry name, link to its box plot relative to the report): an image under its section.
    std::vector<std::pair<std::string, std::string>> figures;
    /// The runs the suite asks for that have no result, one line each ("parked seed 3 full: RUNS/parked/3/full.json").
    std::vector<std::string> missing;
};

/// `1-5`, `1,3,7`, `1-3,9`: a replicate list as a suite file writes it.
[[nodiscard]] inline std::string format_replicates(std::span<const std::uint64_t> r) {
    std::string out;
    for (std::size_t i = 0; i < r.size();) {
        std::size_t j = i;
        while (j + 1 < r.size() && r[j + 1] == r[j] + 1) ++j;
        if (!out.empty()) out += ',';
        out += std::to_string(r[i]);
        if (j > i) {  // two appends: GCC 12 misreports "literal" + string&& under -Wstringop-overflow
            out += j == i + 1 ? ',' : '-';
            out += std::to_string(r[j]);
        }
        i = j + 1;
    }
    return out;
}

namespace detail {

[[nodiscard]] inline std::string pass_word(const SuiteCheck& c) { return c.passed ? "PASS" : "FAIL"; }

/// "3 of 4 pass" for the checks of one kind; empty when there is none.
[[nodiscard]] inline std::string tally(std::span<const SuiteCheck> checks, SuiteCheckKind kind) {
    std::size_t n = 0, pass = 0;
    for (const SuiteCheck& c : checks)
        if (c.kind == kind) ++n, pass += c.passed;
    if (n == 0) return {};
    return std::string(to_string(kind)) + ": " + std::to_string(pass) + " of " + std::to_string(n) + " pass";
}

/// "simulated scenario `parked`, seeds 1-5 (5), 120 frames, purpose movers-hurt".
[[nodiscard]] inline std::string describe(const SuiteEntry& e) {
    std::string s = e.is_drive() ? "KITTI raw drive `" + e.date_dir + "/" + e.name + "`, first frames "
                                 : "Simulated scenario `" + e.name + "`, seeds ";
    s += format_replicates(e.replicates) + " (" + std::to_string(e.replicates.size()) + ")";
    if (!e.is_drive()) s += ", " + std::to_string(e.frames) + " frames";
    s += ", purpose " + std::string(to_string(e.purpose));
    return s;
}

}  // namespace detail

/// The plain check table (`suite report` prints it): one line per check, `PASS`/`FAIL`, its
/// kind, scenario, name and numbers, then a line with the tallies.
[[nodiscard]] inline std::string suite_check_table(std::span<const SuiteCheck> checks) {
    std::size_t w_entry = 8, w_name = 5;
    for (const SuiteCheck& c : checks) w_entry = std::max(w_entry, c.entry.size()), w_name = std::max(w_name, c.name.size());
    std::ostringstream out;
    auto pad = [](const std::string& s, std::size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
    out << "result  " << pad("kind", 15) << pad("scenario", w_entry + 2) << pad("check", w_name + 2) << "numbers\n";
    for (const SuiteCheck& c : checks)
        out << pad(detail::pass_word(c), 8) << pad(std::string(to_string(c.kind)), 15) << pad(c.entry, w_entry + 2)
            << pad(c.name, w_name + 2) << c.numbers << '\n';
    std::string sep;
    for (SuiteCheckKind k : {SuiteCheckKind::Purpose, SuiteCheckKind::OracleCeiling, SuiteCheckKind::Target})
        if (const std::string t = detail::tally(checks, k); !t.empty()) out << sep << t, sep = "; ";
    out << '\n';
    return out.str();
}

/// The Markdown report of a summarised and checked suite.
[[nodiscard]] inline std::string suite_report(const SuiteSpec& spec, std::span<const SuiteEntrySummary> summaries,
                                              std::span<const SuiteCheck> checks, const SuiteReportOptions& options = {}) {
    std::ostringstream out;
    std::size_t scenarios = 0, drives = 0;
    for (const SuiteEntry& e : spec.entries) (e.is_drive() ? drives : scenarios) += 1;
    out << "# " << options.title << "\n\n";
    out << "Suite `" << spec.file << "`: " << scenarios << (scenarios == 1 ? " scenario" : " scenarios") << " and "
        << drives << (drives == 1 ? " drive" : " drives") << ", " << spec.modes.size() << " modes, "
        << spec.run_count() << " runs asked for, " << spec.run_count() - std::min(spec.run_count(), options.missing.size())
        << " found. ATE is the RMSE of the absolute trajectory error after alignment, in metres.\n\n";
    std::string tallies;
    for (SuiteCheckKind k : {SuiteCheckKind::Purpose, SuiteCheckKind::OracleCeiling, SuiteCheckKind::Target})
        if (const std::string t = detail::tally(checks, k); !t.empty()) tallies += (tallies.empty() ? "" : "; ") + t;
    out << "Checks: " << (tallies.empty() ? "none" : tallies) << ". A failed purpose check fails the suite; the oracle "
        << "ceiling and the targets are reported.\n\n";
    out << "## Checks\n\n| scenario | check | kind | result | numbers |\n|---|---|---|---|---|\n";
    for (const SuiteCheck& c : checks)
        out << "| " << c.entry << " | " << c.name << " | " << to_string(c.kind) << " | " << (c.passed ? "PASS" : "**FAIL**")
            << " | " << c.numbers << " |\n";
    out << '\n';
    if (!options.missing.empty()) {
        out << "## Missing runs\n\n" << options.missing.size() << " of the runs the suite asks for have no result:\n\n";
        for (const std::string& m : options.missing) out << "- " << m << '\n';
        out << '\n';
    }
    for (const SuiteEntrySummary& s : summaries) {
        const SuiteEntry& e = *s.entry;
        out << "## " << e.name << "\n\n" << detail::describe(e) << ".\n\n";
        out << "| mode | n | median ATE (m) | min-max (m) | live F1 median | observable P / R / F1 (medians) | "
               "static-point loss (median) | failed frames |\n"
            << "|---|---:|---:|---|---:|---:|---:|---:|\n";
        for (const SuiteModeSummary& m : s.modes) {
            const std::string observable =
                std::isnan(m.observable_f1_median)
                    ? std::string("-")
                    : detail::fixed3(m.observable_precision_median) + " / " + detail::fixed3(m.observable_recall_median) +
                          " / " + detail::fixed3(m.observable_f1_median);
            out << "| " << m.mode << " | " << m.ate.n << " | " << detail::fixed3(m.ate.median) << " | "
                << (m.ate.n > 0 ? detail::fixed3(m.ate.min) + "-" + detail::fixed3(m.ate.max) : std::string("-"))
                << " | " << detail::fixed3(m.live_f1_median) << " | " << observable << " | "
                << detail::fixed3(m.static_point_loss_median) << " | " << m.failures << " |\n";
        }
        out << '\n';
        if (!s.paired.empty()) {
            out << "Paired on the same " << e.replicate_word() << "s:\n\n";
            for (const SuitePairedComparison& p : s.paired)
                out << "- " << p.mode << " vs " << p.other << ": " << p.mode << " lower on " << p.wins << " of "
                    << p.paired << ", median ratio " << p.mode << "/" << p.other << " " << detail::fixed3(p.median_ratio)
                    << '\n';
            out << '\n';
        }
        bool any = false;
        for (const SuiteCheck& c : checks) {
            if (c.entry != e.name) continue;
            if (!any) out << "Checks:\n\n", any = true;
            out << "- " << (c.passed ? "PASS" : "**FAIL**") << " " << c.name << " (" << to_string(c.kind)
                << "): " << c.numbers << ". " << c.sentence << '\n';
        }
        if (any) out << '\n';
        for (const auto& [name, link] : options.figures)
            if (name == e.name) out << "![" << e.name << ": ATE per mode](" << link << ")\n\n";
    }
    return out.str();
}

}  // namespace mlpslam::eval
