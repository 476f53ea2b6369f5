#pragma once
/// @file kitti/text.hpp
/// Readers for KITTI's small text files: "KEY: v v v" calibration files, whitespace-separated
/// number rows (poses, OXTS packets), timestamps. Every failure is a DataError naming the file
/// and, where there is one, the 1-based line. Part of mlpslam::opencv (the KITTI loaders).

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>

#include <Eigen/Core>

#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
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

/// Opens `path` for reading or throws DataError naming it (missing or unreadable).
inline std::ifstream open_text(const std::filesystem::path& path, std::string_view what) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw DataError(path.string(), 0, "missing " + std::string(what) + " (no such file)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw DataError(path.string(), 0, "cannot open " + std::string(what) + " for reading");
    return in;
}

/// Parses one number token (finite); false when it is not one.
inline bool parse_double(std::string_view s, double& v) noexcept {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return false;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    return res.ec == std::errc{} && res.ptr == s.data() + s.size() && std::isfinite(v);
}

/// Splits on blanks (space, tab, CR).
inline void split_blanks(std::string_view line, std::vector<std::string_view>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const std::size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > start) out.push_back(line.substr(start, i - start));
    }
}

}  // namespace detail

/// Reads a "KEY: v1 v2 ..." file. Lines without a colon are an error; empty lines are skipped.
/// @throws DataError naming the file for a missing file or a line without "KEY:".
[[nodiscard]] inline KeyValueFile read_key_value_file(const std::filesystem::path& path) {
    std::ifstream in = detail::open_text(path, "calibration file");
    KeyValueFile f;
    f.path = path.string();
    std::string line;
    std::size_t line_no = 0;
    std::vector<std::string_view> tokens;
    while (std::getline(in, line)) {
        ++line_no;
        std::string_view view(line);
        detail::split_blanks(view, tokens);
        if (tokens.empty()) continue;
        const std::size_t colon = view.find(':');
        if (colon == std::string_view::npos || colon == 0)
            throw DataError(f.path, line_no, "expected 'KEY: values', got '" + line + "'");
        std::string key(view.substr(0, colon));
        while (!key.empty() && (key.front() == ' ' || key.front() == '\t')) key.erase(key.begin());
        KeyValueFile::Entry e;
        e.line = line_no;
        detail::split_blanks(view.substr(colon + 1), tokens);
        for (auto t : tokens) {
            double v = 0;
            if (!detail::parse_double(t, v)) {
                e.numeric = false;
                break;
            }
            e.values.push_back(v);
        }
        f.entries[key] = std::move(e);
    }
    if (in.bad()) throw DataError(f.path, line_no, "read error");
    return f;
}

/// Reads a file of number rows, each with exactly `columns` numbers (0: any count, but the same
/// on every row). Empty lines are skipped.
/// @throws DataError naming the file and line for a missing file, a non-number or a wrong count.
[[nodiscard]] inline std::vector<std::vector<double>> read_number_rows(const std::filesystem::path& path,
                                                                        std::size_t columns, std::string_view what) {
    std::ifstream in = detail::open_text(path, what);
    std::vector<std::vector<double>> rows;
    std::string line;
    std::size_t line_no = 0;
    std::vector<std::string_view> tokens;
    while (std::getline(in, line)) {
        ++line_no;
        detail::split_blanks(line, tokens);
        if (tokens.empty()) continue;
        if (columns != 0 && tokens.size() != columns)
            throw DataError(path.string(), line_no, "expected " + std::to_string(columns) + " numbers, got " +
                                                        std::to_string(tokens.size()));
        std::vector<double> row(tokens.size());
        for (std::size_t i = 0; i < tokens.size(); ++i)
            if (!detail::parse_double(tokens[i], row[i]))
                throw DataError(path.string(), line_no,
                                "value " + std::to_string(i + 1) + " is not a finite number: '" + std::string(tokens[i]) + "'");
        if (columns == 0) columns = row.size();
        rows.push_back(std::move(row));
    }
    if (in.bad()) throw DataError(path.string(), line_no, "read error");
    return rows;
}

/// Reads a KITTI pose file: one row-major 3x4 camera-to-world matrix [R | t] per line.
/// @throws DataError naming the file and line for a wrong count or a rotation that is not orthonormal.
[[nodiscard]] inline std::vector<RigidMotion> read_kitti_poses(const std::filesystem::path& path) {
    const auto rows = read_number_rows(path, 12, "pose file");
    std::vector<RigidMotion> poses;
    poses.reserve(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        Eigen::Matrix<double, 3, 4> m;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) m(r, c) = rows[i][static_cast<std::size_t>(r * 4 + c)];
        RigidMotion p = RigidMotion::from_matrix3x4(m);
        if (!p.is_valid(1e-4)) throw DataError(path.string(), i + 1, "rotation is not orthonormal with det +1");
        poses.push_back(p);
    }
    return poses;
}

/// Reads KITTI raw timestamps ("YYYY-MM-DD HH:MM:SS.fffffffff" per line) as seconds since the
/// first one (the first is 0). Date changes are honoured through the day count.
/// @throws DataError naming the file and line for a malformed line.
[[nodiscard]] inline std::vector<double> read_raw_timestamps(const std::filesystem::path& path) {
    std::ifstream in = detail::open_text(path, "timestamps file");
    std::vector<double> seconds;
    std::string line;
    std::size_t line_no = 0;
    double first = 0;
    while (std::getline(in, line)) {
        ++line_no;
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (line.empty()) continue;
        int y = 0, mo = 0, d = 0, h = 0, mi = 0;
        double s = 0;
        char dash1 = 0, dash2 = 0, colon1 = 0, colon2 = 0;
        bool ok = line.size() >= 19;
        if (ok) {
            auto num = [&](std::size_t pos, std::size_t len, int& out) {
                const auto r = std::from_chars(line.data() + pos, line.data() + pos + len, out);
                return r.ec == std::errc{} && r.ptr == line.data() + pos + len;
            };
            dash1 = line[4], dash2 = line[7], colon1 = line[13], colon2 = line[16];
            ok = num(0, 4, y) && num(5, 2, mo) && num(8, 2, d) && num(11, 2, h) && num(14, 2, mi) &&
                 detail::parse_double(std::string_view(line).substr(17), s) && dash1 == '-' && dash2 == '-' &&
                 colon1 == ':' && colon2 == ':' && line[10] == ' ' && mo >= 1 && mo <= 12 && d >= 1 && d <= 31 &&
                 h >= 0 && h < 24 && mi >= 0 && mi < 60 && s >= 0 && s < 61;
        }
        if (!ok) throw DataError(path.string(), line_no, "expected 'YYYY-MM-DD HH:MM:SS.fff', got '" + line + "'");
        // Days from civil (proleptic Gregorian), Howard Hinnant's algorithm.
        const int yy = mo <= 2 ? y - 1 : y;
        const int era = (yy >= 0 ? yy : yy - 399) / 400;
        const int yoe = yy - era * 400;
        const int doy = (153 * (mo + (mo > 2 ? -3 : 9)) + 2) / 5 + d - 1;
        const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
        const double days = static_cast<double>(era) * 146097.0 + static_cast<double>(doe);
        const double t = days * 86400.0 + h * 3600.0 + mi * 60.0 + s;
        if (seconds.empty()) first = t;
        seconds.push_back(t - first);
    }
    if (in.bad()) throw DataError(path.string(), line_no, "read error");
    return seconds;
}

}  // namespace mlpslam::kitti
