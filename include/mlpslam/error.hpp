#pragma once
/// @file error.hpp
/// Errors raised at the library's edges (file readers, loaders, configuration checks).
/// Hot paths never throw; they report through flags or documented safe values.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mlpslam {

/// Base of every exception the library throws.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad input from a file: the message names the file and, where known, the 1-based line.
class DataError : public Error {
public:
    DataError(std::string file, std::size_t line, std::string_view what)
        : Error(format(file, line, what)), file_(std::move(file)), line_(line) {}

    /// File the error is in.
    [[nodiscard]] const std::string& file() const noexcept { return file_; }
    /// 1-based line number, 0 when the error is not tied to a line.
    [[nodiscard]] std::size_t line() const noexcept { return line_; }

private:
    static std::string format(const std::string& file, std::size_t line, std::string_view what) {
        std::string s = file;
        if (line > 0) {  // two appends: GCC 12 misreports "literal" + string&& under -Wrestrict
            s += ':';
            s += std::to_string(line);
        }
        s += ": ";
        s += what;
        return s;
    }
    std::string file_;
    std::size_t line_;
};

/// A configuration value or argument that cannot be used (NaN, negative size, mismatched shapes).
class InvalidArgument : public Error {
public:
    using Error::Error;
};

}  // namespace mlpslam
