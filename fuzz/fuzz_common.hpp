#pragma once
// Shared by the harnesses: the input as a stream, and a check that aborts (a libFuzzer crash,
// the input saved) when an invariant fails.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam_fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
    return std::string(reinterpret_cast<const char*>(data), size);
}

/// Aborts with `what` when `ok` is false.
inline void require(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "invariant failed: %s\n", what);
        std::abort();
    }
}

/// Splits `text` at every "\n--\n" into at most `parts` pieces (the last keeps the rest).
inline std::vector<std::string> split_parts(const std::string& text, std::size_t parts) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (out.size() + 1 < parts) {
        const std::size_t at = text.find("\n--\n", start);
        if (at == std::string::npos) break;
        out.push_back(text.substr(start, at - start));
        start = at + 4;
    }
    out.push_back(text.substr(start));
    return out;
}

}  // namespace mlpslam_fuzz
