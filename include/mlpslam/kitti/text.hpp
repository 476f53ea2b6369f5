#pragma once
/// @file kitti/text.hpp
/// Readers for KITTI's small text files: "KEY: v v v" calibration files, whitespace-separated
/// number rows (poses, OXTS packets), timestamps, each as parse_* (a stream, for tests and
/// fuzzing) and read_* (a file). Lines come from LineReader (io/text_reader.hpp). Every failure is
/// a DataError naming the file and, where there is one, the 1-based line. Eigen only, though
/// it belongs to the KITTI loaders of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/limits.hpp>

#include <Eigen/Core>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <span>
#include <vector>

namespace mlpslam::kitti {

/// The entries of a "KEY: v1 v2 ..." file (KITTI's calib.txt and calib_*.txt).
struct KeyValueFile {
    /// Numbers and 1-based line of one key.
    struct Entry {
        std::vector<double> values;
        std::size_t line = 0;
        bool numeric = true;  ///< false when some token is not a number (calib_time: 09-Jan-2012 ...)
    };
    std::string path;
    std::map<std::string, Entry, std::less<>> entries;

    /// True when `key` is present.
    [[nodiscard]] bool has(std::string_view key) const { return entries.find(key) != entries.end(); }

    /// The values of `key`, which must be `count` numbers.
    /// @throws DataError naming the file (and the line) when the key is missing or has another count.
    [[nodiscard]] const std::vector<double>& values(std::string_view key, std::size_t count) const {
        const auto it = entries.find(key);
        if (it == entries.end()) throw DataError(path, 0, "missing entry '" + std::string(key) + "'");
        if (!it->second.numeric || it->second.values.size() != count)
            throw DataError(path, it->second.line,
                            "entry '" + std::string(key) + "': expected " + std::to_string(count) + " numbers, got " +
                                (it->second.numeric ? std::to_string(it->second.values.size()) : std::string("text")));
        return it->second.values;
    }
    /// A row-major R x C matrix from `key`.
    template <int R, int C>
    [[nodiscard]] Eigen::Matrix<double, R, C> matrix(std::string_view key) const {
        const auto& v = values(key, static_cast<std::size_t>(R * C));
        Eigen::Matrix<double, R, C> m;
        for (int r = 0; r < R; ++r)
            for (int c = 0; c < C; ++c) m(r, c) = v[static_cast<std::size_t>(r * C + c)];
        return m;
    }
};

namespace detail {

/// Kept for the readers written against the old helper: parse_finite under its old name.
[[nodiscard]] inline bool parse_double(std::string_view s, double& v) noexcept { return parse_finite(s, v); }

/// Throws unless `times_s` strictly increases; `lines` are their 1-based lines.
inline void require_increasing_times(std::span<const double> times_s, std::span<const std::size_t> lines,
                                     const std::string& name) {
    for (std::size_t i = 1; i < times_s.size(); ++i)
        if (!(times_s[i] > times_s[i - 1]))
            throw DataError(name, i < lines.size() ? lines[i] : 0,
                            "time " + mlpslam::detail::number_text(times_s[i]) + " s does not follow " +
                                mlpslam::detail::number_text(times_s[i - 1]) +
                                " s of the line before: timestamps must strictly increase");
}

}  // namespace detail

/// Parses a "KEY: v1 v2 ..." file. Lines without a colon are an error; empty lines are skipped.
/// @throws DataError naming `name` and the line for a line without "KEY:" or a key given twice.
[[nodiscard]] inline KeyValueFile parse_key_value_file(std::istream& in, const std::string& name) {
    KeyValueFile f;
    f.path = name;
    LineReader reader(in, name);
    std::string_view view;
    std::vector<std::string_view> tokens;
    while (reader.next(view)) {
        const std::size_t line_no = reader.line_number();
        split_fields(view, {}, true, tokens);
        if (tokens.empty()) continue;
        const std::size_t colon = view.find(':');
        std::string key(colon == std::string_view::npos ? std::string_view() : view.substr(0, colon));
        while (!key.empty() && (key.front() == ' ' || key.front() == '\t')) key.erase(key.begin());
        while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.pop_back();
        if (key.empty())
            throw DataError(name, line_no, "expected 'KEY: values', got '" + std::string(view.substr(0, 80)) + "'");
        if (f.entries.count(key) != 0)
            throw DataError(name, line_no, "entry '" + key + "' appears twice (first on line " +
                                               std::to_string(f.entries.find(key)->second.line) + ")");
        KeyValueFile::Entry e;
        e.line = line_no;
        split_fields(view.substr(colon + 1), {}, true, tokens);
        for (auto t : tokens) {
            double v = 0;
            if (!parse_finite(t, v)) {
                e.numeric = false;
                e.values.clear();
                break;
            }
            e.values.push_back(v);
        }
        f.entries[key] = std::move(e);
    }
    return f;
}

/// Reads a "KEY: v1 v2 ..." file (see parse_key_value_file).
/// @throws DataError naming the file for a missing file or a malformed line.
[[nodiscard]] inline KeyValueFile read_key_value_file(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "calibration file");
    return parse_key_value_file(in, path.string());
}

/// Parses number rows, each with exactly `columns` numbers (0: any count, but the same on every
/// row), blank-separated. Empty lines are skipped; `lines`, when given, receives each row's line.
/// @throws DataError naming `name`, the line (and the column) for a non-number, a wrong count,
/// or more than limits::kMaxFrames rows.
[[nodiscard]] inline std::vector<std::vector<double>> parse_number_rows(std::istream& in, const std::string& name,
                                                                         std::size_t columns,
                                                                         std::vector<std::size_t>* lines = nullptr) {
    std::vector<std::vector<double>> rows;
    if (lines) lines->clear();
    LineReader reader(in, name);
    std::string_view line;
    std::vector<std::string_view> tokens;
    while (reader.next(line)) {
        const std::size_t line_no = reader.line_number();
        split_fields(line, {}, true, tokens);
        if (tokens.empty()) continue;
        if (columns != 0 && tokens.size() != columns)
            throw DataError(name, line_no, "expected " + std::to_string(columns) + " numbers, got " +
                                               std::to_string(tokens.size()));
        if (rows.size() >= limits::kMaxFrames)
            throw DataError(name, line_no, "more than " + std::to_string(limits::kMaxFrames) + " rows (limits::kMaxFrames)");
        std::vector<double> row(tokens.size());
        for (std::size_t i = 0; i < tokens.size(); ++i)
            if (!parse_finite(tokens[i], row[i]))
                throw DataError(name, line_no, i + 1,
                                "value " + std::to_string(i + 1) + " is not a finite number: '" + std::string(tokens[i]) + "'");
        if (columns == 0) columns = row.size();
        rows.push_back(std::move(row));
        if (lines) lines->push_back(line_no);
    }
    return rows;
}

/// Reads a file of number rows (see parse_number_rows); `what` names the file's role in messages.
[[nodiscard]] inline std::vector<std::vector<double>> read_number_rows(const std::filesystem::path& path,
                                                                        std::size_t columns, std::string_view what,
                                                                        std::vector<std::size_t>* lines = nullptr) {
    std::ifstream in = open_text_file(path, what);
    return parse_number_rows(in, path.string(), columns, lines);
}

/// Parses KITTI odometry times.txt: one time in seconds per line, strictly increasing.
/// @throws DataError naming `name` and the line for a malformed line, a time that does not
/// increase, or no line at all.
[[nodiscard]] inline std::vector<double> parse_odometry_times(std::istream& in, const std::string& name) {
    std::vector<std::size_t> lines;
    std::vector<double> times;
    for (const auto& row : parse_number_rows(in, name, 1, &lines)) times.push_back(row[0]);
    if (times.empty()) throw DataError(name, 0, "no frames");
    detail::require_increasing_times(times, lines, name);
    return times;
}

/// Reads KITTI odometry times.txt (see parse_odometry_times).
[[nodiscard]] inline std::vector<double> read_odometry_times(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "times file");
    return parse_odometry_times(in, path.string());
}

/// Reads a KITTI pose file: one row-major 3x4 camera-to-world matrix [R | t] per line (the one
/// pose reader: mlpslam::read_kitti_poses of io/trajectory_files.hpp).
/// @throws DataError naming the file and line for a wrong count or a rotation that is not orthonormal.
[[nodiscard]] inline std::vector<RigidMotion> read_kitti_poses(const std::filesystem::path& path) {
    return mlpslam::read_kitti_poses(path);
}

/// One raw timestamp as a day count and the second of that day (an absolute second count would
/// keep only microseconds in a double).
struct RawTime {
    double day = 0;
    double second_of_day = 0;
    /// Seconds from `origin` to this time.
    [[nodiscard]] double seconds_since(const RawTime& origin) const noexcept {
        return (day - origin.day) * 86400.0 + (second_of_day - origin.second_of_day);
    }
};

/// Parses KITTI raw timestamps ("YYYY-MM-DD HH:MM:SS.fffffffff" per line) as seconds since the
/// first one (the first is 0); `first`, when given, receives the first line's time, so that two
/// files (camera and OXTS) can be put on one clock. Date changes are honoured through the day count.
/// @throws DataError naming `name` and the line for a malformed line, a time that does not
/// strictly increase, or more than limits::kMaxFrames lines.
[[nodiscard]] inline std::vector<double> parse_raw_timestamps(std::istream& in, const std::string& name,
                                                              RawTime* first_time = nullptr) {
    std::vector<double> seconds;
    std::vector<std::size_t> lines;
    LineReader reader(in, name);
    std::string_view line;
    double first = 0, first_day = 0;
    while (reader.next(line)) {
        const std::size_t line_no = reader.line_number();
        while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
        if (line.empty()) continue;
        if (seconds.size() >= limits::kMaxFrames)
            throw DataError(name, line_no, "more than " + std::to_string(limits::kMaxFrames) + " timestamps (limits::kMaxFrames)");
        int y = 0, mo = 0, d = 0, h = 0, mi = 0;
        double s = 0;
        bool ok = line.size() >= 19;
        if (ok) {
            auto num = [&](std::size_t pos, std::size_t len, int& out) {
                const auto r = std::from_chars(line.data() + pos, line.data() + pos + len, out);
                return r.ec == std::errc{} && r.ptr == line.data() + pos + len;
            };
            ok = num(0, 4, y) && num(5, 2, mo) && num(8, 2, d) && num(11, 2, h) && num(14, 2, mi) &&
                 parse_finite(line.substr(17), s) && line[4] == '-' && line[7] == '-' && line[13] == ':' &&
                 line[16] == ':' && line[10] == ' ' && y >= 0 && mo >= 1 && mo <= 12 && d >= 1 && d <= 31 && h >= 0 &&
                 h < 24 && mi >= 0 && mi < 60 && s >= 0 && s < 61;
        }
        if (!ok)
            throw DataError(name, line_no, "expected 'YYYY-MM-DD HH:MM:SS.fff', got '" + std::string(line.substr(0, 80)) + "'");
        // Days from civil (proleptic Gregorian), Howard Hinnant's algorithm.
        const int yy = mo <= 2 ? y - 1 : y;
        const int era = (yy >= 0 ? yy : yy - 399) / 400;
        const int yoe = yy - era * 400;
        const int doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1;
        const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
        const double days = static_cast<double>(era) * 146097.0 + static_cast<double>(doe);
        const double second_of_day = h * 3600.0 + mi * 60.0 + s;
        // Relative to the first line's day before adding the seconds: an absolute count
        // (6e10 s since year 0) would keep only microseconds.
        if (seconds.empty()) {
            first_day = days, first = second_of_day;
            if (first_time) *first_time = RawTime{days, second_of_day};
        }
        seconds.push_back((days - first_day) * 86400.0 + (second_of_day - first));
        lines.push_back(line_no);
    }
    detail::require_increasing_times(seconds, lines, name);
    return seconds;
}

/// Reads KITTI raw timestamps (see parse_raw_timestamps).
[[nodiscard]] inline std::vector<double> read_raw_timestamps(const std::filesystem::path& path,
                                                             RawTime* first_time = nullptr) {
    std::ifstream in = open_text_file(path, "timestamps file");
    return parse_raw_timestamps(in, path.string(), first_time);
}

}  // namespace mlpslam::kitti
