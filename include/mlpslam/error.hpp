#pragma once
/// @file error.hpp
/// Errors raised at the library's edges (file readers, loaders, configuration checks).
/// Hot paths never throw; they report through flags or documented safe values.

#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mlpslam {

/// Base of every exception the library throws.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad input from a file: the message names the file and, where known, the 1-based line and
/// column ("file:line:column: what").
class DataError : public Error {
public:
    DataError(std::string file, std::size_t line, std::string_view what)
        : Error(format(file, line, 0, what)), file_(std::move(file)), line_(line) {}
    /// With a 1-based column (field of a CSV row, token of a number row).
    DataError(std::string file, std::size_t line, std::size_t column, std::string_view what)
        : Error(format(file, line, column, what)), file_(std::move(file)), line_(line), column_(column) {}

    /// File the error is in.
    [[nodiscard]] const std::string& file() const noexcept { return file_; }
    /// 1-based line number, 0 when the error is not tied to a line.
    [[nodiscard]] std::size_t line() const noexcept { return line_; }
    /// 1-based column, 0 when the error is not tied to a column.
    [[nodiscard]] std::size_t column() const noexcept { return column_; }

private:
    static std::string format(const std::string& file, std::size_t line, std::size_t column, std::string_view what) {
        std::string s = file;
        if (line > 0) {  // two appends: GCC 12 misreports "literal" + string&& under -Wrestrict
            s += ':';
            s += std::to_string(line);
            if (column > 0) {
                s += ':';
                s += std::to_string(column);
            }
        }
        s += ": ";
        s += what;
        return s;
    }
    std::string file_;
    std::size_t line_;
    std::size_t column_ = 0;
};

namespace detail {
/// A number for a message: 9 significant digits, exponent when needed (1e-300, not 0.000000).
[[nodiscard]] inline std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}
}  // namespace detail

/// A configuration value or argument that cannot be used (NaN, negative size, mismatched shapes).
class InvalidArgument : public Error {
public:
    using Error::Error;
};

}  // namespace mlpslam
