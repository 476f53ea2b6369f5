#pragma once
/// @file atomic_file.hpp
/// The one way the library writes a file: into a temporary beside the target, then rename, so a
/// failed or interrupted write never corrupts or loses the file the user had.

#include <mlpslam/error.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>

namespace mlpslam {

/// Calls `write(std::ostream&)` on a temporary file next to `path`, flushes it, and renames it
/// over `path`. On any failure (the callback throws, the disk is full, the folder is missing)
/// the temporary is removed, `path` is untouched, and DataError names the file.
template <class WriteFn>
void write_file_atomically(const std::filesystem::path& path, WriteFn&& write) {
    namespace fs = std::filesystem;
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(parent, ec)) throw DataError(path.string(), 0, "folder does not exist: " + parent.string());
    fs::path tmp = path;
    tmp += ".tmp-" + std::to_string(static_cast<unsigned long long>(
                         std::hash<std::string>{}(path.string()) ^
                         static_cast<unsigned long long>(fs::file_time_type::clock::now().time_since_epoch().count())));
    try {
        {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            if (!out) throw DataError(path.string(), 0, "cannot open a temporary file for writing: " + tmp.string());
            std::forward<WriteFn>(write)(static_cast<std::ostream&>(out));
            out.flush();
            if (!out) throw DataError(path.string(), 0, "write failed (disk full or I/O error)");
        }
        fs::rename(tmp, path, ec);
        if (ec) throw DataError(path.string(), 0, "cannot replace the file: " + ec.message());
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
}

}  // namespace mlpslam
