#pragma once
/// @file io/text_reader.hpp
/// The one line reader, tokeniser and number parser of every text reader of the library (the
/// labelled CSV, KITTI calibration, times, poses and OXTS files, TUM trajectories): LF, CRLF and
/// CR-only line ends, a UTF-8 byte-order mark at the start skipped, no line longer than
/// limits::kMaxLineBytes ever held in memory, and every failure a DataError naming the file and line.

#include <mlpslam/error.hpp>
#include <mlpslam/limits.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace mlpslam {

/// Reads a text stream line by line. A line ends at LF, CRLF or a lone CR; the last line needs no
/// end. A UTF-8 byte-order mark (EF BB BF) at the very start is dropped.
class LineReader {
public:
    /// `name` (the file) is used in messages; `in` must outlive the reader.
    LineReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

    /// The next line without its end into `line` (valid until the next call); false at the end.
    /// @throws DataError naming the file and line for a line longer than limits::kMaxLineBytes
    /// (found before more than the cap is held) or a read error.
    bool next(std::string_view& line) {
        line_.clear();
        bool any = false;
        for (;;) {
            if (pos_ == end_ && !fill()) break;
            any = true;
            const char* const begin = buffer_ + pos_;
            const char* const stop = buffer_ + end_;
            const char* const eol = std::find_if(begin, stop, [](char c) { return c == '\n' || c == '\r'; });
            append(begin, eol);
            pos_ = static_cast<std::size_t>(eol - buffer_);
            if (eol == stop) continue;
            ++pos_;
            if (*eol == '\r') {  // CRLF: swallow the LF, which may sit in the next block
                if (pos_ == end_) fill();
                if (pos_ < end_ && buffer_[pos_] == '\n') ++pos_;
            }
            return finish(line);
        }
        if (in_.bad()) throw DataError(name_, line_no_ + 1, "read error");
        if (!any) return false;
        return finish(line);
    }

    /// 1-based number of the line last returned (0 before the first).
    [[nodiscard]] std::size_t line_number() const noexcept { return line_no_; }
    /// The name used in messages.
    [[nodiscard]] const std::string& name() const noexcept { return name_; }

private:
    bool fill() {
        if (in_.eof() || in_.fail()) return false;
        in_.read(buffer_, sizeof buffer_);
        pos_ = 0;
        end_ = static_cast<std::size_t>(in_.gcount());
        return end_ > 0;
    }
    void append(const char* begin, const char* end) {
        const auto n = static_cast<std::size_t>(end - begin);
        if (line_.size() + n > limits::kMaxLineBytes)
            throw DataError(name_, line_no_ + 1,
                            "line is longer than " + std::to_string(limits::kMaxLineBytes) +
                                " bytes (limits::kMaxLineBytes): not a text file of this format?");
        line_.append(begin, n);
    }
    bool finish(std::string_view& line) {
        ++line_no_;
        std::string_view view(line_);
        if (line_no_ == 1 && view.substr(0, 3) == "\xEF\xBB\xBF") view.remove_prefix(3);
        line = view;
        return true;
    }

    std::istream& in_;
    std::string name_;
    std::string line_;
    std::size_t line_no_ = 0;
    char buffer_[1 << 14];
    std::size_t pos_ = 0, end_ = 0;
};

/// Opens a text file for LineReader. Character devices and pipes are read too (a reader on
/// /dev/zero stops at the line cap).
/// @throws DataError naming the file when it does not exist, is a folder, or cannot be opened;
/// `what` says what the file was meant to be ("calibration file").
[[nodiscard]] inline std::ifstream open_text_file(const std::filesystem::path& path, std::string_view what) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw DataError(path.string(), 0, "missing " + std::string(what) + " (no such file)");
    if (std::filesystem::is_directory(status))
        throw DataError(path.string(), 0, "is a folder, expected a " + std::string(what));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw DataError(path.string(), 0, "cannot open " + std::string(what) + " for reading");
    return in;
}

/// Splits `line` into `fields` (cleared first; views into `line`). With `collapse` (blank-
/// separated files: poses, calibration), runs of blanks (space, tab) and of the characters in
/// `separators` part the fields and no field is empty. Without it (CSV), every separator parts
/// two fields, each field is trimmed of blanks, and empty fields are kept.
inline void split_fields(std::string_view line, std::string_view separators, bool collapse,
                         std::vector<std::string_view>& fields) {
    fields.clear();
    auto is_blank = [](char c) { return c == ' ' || c == '\t'; };
    auto is_separator = [&](char c) { return separators.find(c) != std::string_view::npos; };
    std::size_t i = 0;
    const std::size_t n = line.size();
    if (collapse) {
        while (i < n) {
            while (i < n && (is_blank(line[i]) || is_separator(line[i]))) ++i;
            const std::size_t start = i;
            while (i < n && !is_blank(line[i]) && !is_separator(line[i])) ++i;
            if (i > start) fields.push_back(line.substr(start, i - start));
        }
        return;
    }
    for (;;) {
        std::size_t j = i;
        while (j < n && !is_separator(line[j])) ++j;
        std::string_view f = line.substr(i, j - i);
        while (!f.empty() && is_blank(f.front())) f.remove_prefix(1);
        while (!f.empty() && is_blank(f.back())) f.remove_suffix(1);
        fields.push_back(f);
        if (j >= n) return;
        i = j + 1;
    }
}

/// Parses a whole token as a finite double (a leading '+' allowed; no blanks, no hex, no inf or nan).
[[nodiscard]] inline bool parse_finite(std::string_view s, double& v) noexcept {
    if (!s.empty() && s.front() == '+') {
        s.remove_prefix(1);
        if (!s.empty() && (s.front() == '+' || s.front() == '-')) return false;
    }
    if (s.empty()) return false;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    return res.ec == std::errc{} && res.ptr == s.data() + s.size() && std::isfinite(v);
}

/// Outcome of parse_finite_float.
enum class FloatParse {
    Ok,           ///< a finite float (correctly rounded; magnitudes below the smallest float become 0 or subnormal)
    NotANumber,   ///< not a finite number at all
    OutOfRange,   ///< a finite number beyond the float range (|v| > 3.4e38)
};

/// Parses a whole token as a finite float: correctly rounded, so every float's shortest text
/// (3.4028235e+38 for the largest) reads back to it; what rounds beyond the largest float is
/// OutOfRange, magnitudes below the smallest subnormal become 0.
[[nodiscard]] inline FloatParse parse_finite_float(std::string_view s, float& v) noexcept {
    double d = 0;
    if (!parse_finite(s, d)) return FloatParse::NotANumber;
    if (s.front() == '+') s.remove_prefix(1);
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);  // direct: no double rounding
    if (res.ec == std::errc{} && res.ptr == s.data() + s.size() && std::isfinite(v)) return FloatParse::Ok;
    if (std::abs(d) >= 1.0) return FloatParse::OutOfRange;  // overflow
    v = static_cast<float>(d);                              // underflow: 0 or subnormal
    return FloatParse::Ok;
}

}  // namespace mlpslam
