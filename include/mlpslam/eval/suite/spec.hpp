#pragma once
/// @file eval/suite/spec.hpp
/// The evidence suite's file: which simulated scenarios (at which seeds, how many frames) and
/// which KITTI raw drives (at which start frames) to run in which filter modes, and what each of
/// them must show (its purpose). Plain text, one statement a line, `#` starts a comment:
///
///     scenario parked 1-5 120 movers-hurt      # NAME SEEDS FRAMES PURPOSE
///     drive 2011_09_26 2011_09_26_drive_0001_sync 0-4 none   # DATE_DIR DRIVE FIRSTS PURPOSE
///     modes none,oracle,boxdrop,full           # default: every mode
///     model-without-boxes data/models/mlp_kitti_0001_k1.txt
///     fit-on data/kitti_raw_2011_09_26_0001_k1.csv
///
/// SEEDS and FIRSTS are a comma-separated list of numbers and inclusive ranges (`1-5`, `1,3,7`,
/// `1-3,9`). Every error is a DataError naming the file, the line and the bad value. Eigen/std only.

#include <mlpslam/error.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/pipeline/modes.hpp>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace mlpslam::eval {

/// What a scenario or drive must show.
enum class SuitePurpose : std::uint8_t {
    None,        ///< nothing asserted beyond the oracle ceiling
    MoversHurt,  ///< moving objects hurt the unfiltered tracker: median(none) >= 1.5 x median(oracle)
    BoxesHurt,   ///< dropping every box hurts: median(boxdrop) >= 1.3 x median(oracle)
};

/// The name a suite file spells a purpose with.
[[nodiscard]] constexpr std::string_view to_string(SuitePurpose p) noexcept {
    switch (p) {
        case SuitePurpose::MoversHurt: return "movers-hurt";
        case SuitePurpose::BoxesHurt: return "boxes-hurt";
        case SuitePurpose::None: break;
    }
    return "none";
}

/// Parses a purpose name; nullopt for anything else.
[[nodiscard]] constexpr std::optional<SuitePurpose> parse_suite_purpose(std::string_view s) noexcept {
    for (SuitePurpose p : {SuitePurpose::None, SuitePurpose::MoversHurt, SuitePurpose::BoxesHurt})
        if (to_string(p) == s) return p;
    return std::nullopt;
}

/// A simulated scenario or a real drive.
enum class SuiteEntryKind : std::uint8_t { Scenario, Drive };

/// One `scenario` or `drive` line.
struct SuiteEntry {
    SuiteEntryKind kind = SuiteEntryKind::Scenario;
    /// The scenario's name, or the drive's folder (DRIVE): the runs folder's NAME.
    std::string name;
    std::string date_dir;                   ///< drives: the date folder under the data root
    std::vector<std::uint64_t> replicates;  ///< scenarios: the seeds; drives: the first frames
    std::size_t frames = 0;                 ///< scenarios: frames simulated; drives: 0 (to the end)
    SuitePurpose purpose = SuitePurpose::None;
    std::size_t line = 0;  ///< 1-based line in the suite file

    [[nodiscard]] bool is_drive() const noexcept { return kind == SuiteEntryKind::Drive; }
    /// "seed" or "first frame".
    [[nodiscard]] std::string_view replicate_word() const noexcept { return is_drive() ? "first frame" : "seed"; }
};

/// The default modes: every one of pipeline/modes.hpp.
[[nodiscard]] inline std::vector<FilterMode> all_filter_modes() {
    std::vector<FilterMode> modes;
    for (const FilterModeInfo& i : kFilterModes) modes.push_back(i.mode);
    return modes;
}

/// A suite file, read.
struct SuiteSpec {
    std::string file;                ///< the file it was read from (for messages)
    std::vector<SuiteEntry> entries; ///< scenarios and drives in file order
    std::vector<FilterMode> modes = all_filter_modes();
    std::string model_without_boxes = "data/models/mlp_kitti_0001_k1.txt";  ///< --model of mode mlp
    std::string fit_on = "data/kitti_raw_2011_09_26_0001_k1.csv";           ///< --fit-on of the rules

    [[nodiscard]] bool has_mode(FilterMode m) const noexcept {
        return std::find(modes.begin(), modes.end(), m) != modes.end();
    }
    /// The entry called `name`, or nullptr.
    [[nodiscard]] const SuiteEntry* find(std::string_view name) const noexcept {
        for (const SuiteEntry& e : entries)
            if (e.name == name) return &e;
        return nullptr;
    }
    /// Runs the suite asks for: replicates x modes over every entry.
    [[nodiscard]] std::size_t run_count() const noexcept {
        std::size_t n = 0;
        for (const SuiteEntry& e : entries) n += e.replicates.size() * modes.size();
        return n;
    }
};

namespace detail {
/// Parses a whole token of decimal digits (no sign, no blanks) that fits 64 bits.
[[nodiscard]] inline bool parse_count(std::string_view s, std::uint64_t& v) noexcept {
    if (s.empty() || s.front() < '0' || s.front() > '9') return false;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc{} && r.ptr == s.data() + s.size();
}
}  // namespace detail

/// Most replicates one line may ask for (a typo like `1-100000` is refused, not run).
inline constexpr std::size_t kMaxSuiteReplicates = 1000;

/// The replicates a list is for (`1-5`, `1,3,7`, `1-3,9`): numbers and inclusive ranges in the order
/// written. Returns an empty vector and sets `error` for an empty item, a non-number, a range whose
/// end is below its start, a value given twice, or more than kMaxSuiteReplicates values.
[[nodiscard]] inline std::vector<std::uint64_t> parse_replicate_list(std::string_view text, std::string& error) {
    std::vector<std::uint64_t> out;
    error.clear();
    auto number = [](std::string_view s, std::uint64_t& v) { return detail::parse_count(s, v); };
    auto fail = [&](std::string what) {
        error = std::move(what);
        out.clear();
        return out;
    };
    std::size_t i = 0;
    for (;;) {
        const std::size_t comma = std::min(text.find(',', i), text.size());
        const std::string_view item = text.substr(i, comma - i);
        if (item.empty()) return fail("empty item in '" + std::string(text) + "'");
        const std::size_t dash = item.find('-');
        std::uint64_t lo = 0, hi = 0;
        if (dash == std::string_view::npos) {
            if (!number(item, lo)) return fail("'" + std::string(item) + "' is not a non-negative whole number");
            hi = lo;
        } else {
            const std::string_view a = item.substr(0, dash), b = item.substr(dash + 1);
            if (!number(a, lo) || !number(b, hi))
                return fail("range '" + std::string(item) + "' is not FIRST-LAST with whole numbers");
            if (hi < lo)
                return fail("range '" + std::string(item) + "' ends (" + std::to_string(hi) + ") below its start (" +
                            std::to_string(lo) + ")");
        }
        if (hi - lo >= kMaxSuiteReplicates || out.size() + (hi - lo) + 1 > kMaxSuiteReplicates)
            return fail("'" + std::string(text) + "' asks for more than " + std::to_string(kMaxSuiteReplicates) +
                        " replicates (kMaxSuiteReplicates)");
        for (std::uint64_t v = lo;; ++v) {
            if (std::find(out.begin(), out.end(), v) != out.end())
                return fail(std::to_string(v) + " is given twice in '" + std::string(text) + "'");
            out.push_back(v);
            if (v == hi) break;
        }
        if (comma >= text.size()) break;
        i = comma + 1;
    }
    return out;
}

namespace detail {

/// True for a name that is safe as one path component and one shell word: letters, digits and
/// `_ . -`, not starting with `-` or `.`.
[[nodiscard]] inline bool is_suite_name(std::string_view s) noexcept {
    if (s.empty() || s.size() > 200 || s.front() == '-' || s.front() == '.') return false;
    for (char c : s)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
              c == '-'))
            return false;
    return true;
}

}  // namespace detail

/// Parses a suite file's text; `name` is used in messages.
/// @throws DataError naming `name`, the line and (as the column) the bad word's position for an
/// unknown keyword, a wrong number of words, a bad seed or start list, zero or too many frames,
/// an unknown purpose or mode, a scenario or drive given twice, a keyword line given twice, a
/// purpose whose check needs a mode the `modes` line leaves out, or a suite with no scenario or drive.
[[nodiscard]] inline SuiteSpec parse_suite(std::istream& in, const std::string& name) {
    SuiteSpec spec;
    spec.file = name;
    LineReader reader(in, name);
    std::string_view raw;
    std::vector<std::string_view> words;
    std::size_t modes_line = 0, model_line = 0, fit_line = 0;
    while (reader.next(raw)) {
        const std::size_t line = reader.line_number();
        const std::string_view text = raw.substr(0, raw.find('#'));
        split_fields(text, "", true, words);
        if (words.empty()) continue;
        const std::string_view key = words[0];
        auto bad = [&](std::size_t word, const std::string& what) { return DataError(name, line, word + 1, what); };
        auto expect_words = [&](std::size_t n, const char* usage) {
            if (words.size() != n)
                throw DataError(name, line, "'" + std::string(key) + "' takes " + std::to_string(n - 1) + " values (" +
                                                usage + "), got " + std::to_string(words.size() - 1));
        };
        auto once = [&](std::size_t& seen) {
            if (seen != 0)
                throw DataError(name, line, "'" + std::string(key) + "' is given twice (first on line " +
                                                std::to_string(seen) + ")");
            seen = line;
        };
        if (key == "scenario" || key == "drive") {
            SuiteEntry e;
            e.line = line;
            e.kind = key == "drive" ? SuiteEntryKind::Drive : SuiteEntryKind::Scenario;
            std::size_t w = 1;
            if (e.is_drive()) {
                expect_words(5, "DATE_DIR DRIVE FIRSTS PURPOSE");
                e.date_dir = std::string(words[w]);
                if (!detail::is_suite_name(e.date_dir))
                    throw bad(w, "date folder '" + e.date_dir + "' must be one folder name (letters, digits, _ . -)");
                ++w;
            } else {
                expect_words(5, "NAME SEEDS FRAMES PURPOSE");
            }
            e.name = std::string(words[w]);
            if (!detail::is_suite_name(e.name))
                throw bad(w, std::string(e.is_drive() ? "drive" : "scenario") + " name '" + e.name +
                                 "' must be letters, digits, _ . - (it names a folder)");
            if (const SuiteEntry* first = spec.find(e.name))
                throw bad(w, "'" + e.name + "' is given twice (first on line " + std::to_string(first->line) + ")");
            ++w;
            std::string error;
            e.replicates = parse_replicate_list(words[w], error);
            if (e.replicates.empty())
                throw bad(w, std::string(e.is_drive() ? "bad first-frame list: " : "bad seed list: ") + error);
            ++w;
            if (!e.is_drive()) {
                std::uint64_t frames = 0;
                if (!detail::parse_count(words[w], frames))
                    throw bad(w, "frame count '" + std::string(words[w]) + "' is not a whole number");
                if (frames == 0) throw bad(w, "frame count is 0: a scenario needs at least 1 frame");
                if (frames > limits::kMaxFrames)
                    throw bad(w, "frame count " + std::to_string(frames) + " is above limits::kMaxFrames = " +
                                     std::to_string(limits::kMaxFrames));
                e.frames = static_cast<std::size_t>(frames);
                ++w;
            }
            const auto purpose = parse_suite_purpose(words[w]);
            if (!purpose)
                throw bad(w, "unknown purpose '" + std::string(words[w]) + "' (movers-hurt, boxes-hurt, none)");
            e.purpose = *purpose;
            spec.entries.push_back(std::move(e));
        } else if (key == "modes") {
            expect_words(2, "a comma-separated list of filter modes");
            once(modes_line);
            spec.modes.clear();
            std::vector<std::string_view> names;
            split_fields(words[1], ",", false, names);
            for (std::string_view m : names) {
                const auto mode = parse_filter_mode(m);
                if (!mode) throw bad(1, "unknown mode '" + std::string(m) + "' (" + filter_mode_names() + ")");
                if (spec.has_mode(*mode)) throw bad(1, "mode '" + std::string(m) + "' is given twice");
                spec.modes.push_back(*mode);
            }
        } else if (key == "model-without-boxes") {
            expect_words(2, "a path from the repository root");
            once(model_line);
            spec.model_without_boxes = std::string(words[1]);
        } else if (key == "fit-on") {
            expect_words(2, "a path from the repository root");
            once(fit_line);
            spec.fit_on = std::string(words[1]);
        } else {
            throw DataError(name, line, 1,
                            "unknown keyword '" + std::string(key) +
                                "' (scenario, drive, modes, model-without-boxes, fit-on)");
        }
    }
    if (spec.entries.empty()) throw DataError(name, 0, "no scenario or drive line: nothing to run");
    for (const SuiteEntry& e : spec.entries) {
        std::vector<FilterMode> needed;
        if (e.purpose == SuitePurpose::MoversHurt) needed = {FilterMode::None, FilterMode::Oracle};
        if (e.purpose == SuitePurpose::BoxesHurt) needed = {FilterMode::BoxDrop, FilterMode::Oracle};
        for (FilterMode m : needed)
            if (!spec.has_mode(m))
                throw DataError(name, e.line,
                                "purpose " + std::string(to_string(e.purpose)) + " needs mode '" +
                                    std::string(to_string(m)) + "', which the modes line (line " +
                                    std::to_string(modes_line) + ") leaves out");
    }
    return spec;
}

/// Reads a suite file (see parse_suite).
/// @throws DataError naming the file when it cannot be opened or is malformed.
[[nodiscard]] inline SuiteSpec read_suite(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "suite file");
    return parse_suite(in, path.string());
}

/// The suite's text parsed from a string (tests, generated suites).
[[nodiscard]] inline SuiteSpec parse_suite_text(std::string_view text, const std::string& name = "(suite)") {
    std::istringstream in{std::string(text)};
    return parse_suite(in, name);
}

}  // namespace mlpslam::eval
