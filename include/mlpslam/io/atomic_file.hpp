#pragma once
/// @file io/atomic_file.hpp
/// The one way the library writes a file: into a temporary beside the target, then rename, so a
/// failed or interrupted write never corrupts or loses the file the user had. Temporaries are
/// named TARGET.tmp-PID-N: a write removes the ones left by processes that no longer run (killed
/// with SIGKILL, say), and remove_temporaries_on_signals() makes SIGINT, SIGTERM and SIGHUP
/// remove the running process's own before it dies.

#include <mlpslam/error.hpp>

#include <atomic>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#if defined(__unix__) || defined(__APPLE__)
#include <cerrno>
#include <csignal>
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>
#define MLPSLAM_POSIX_FILES 1
#else
#define MLPSLAM_POSIX_FILES 0
#endif

namespace mlpslam {

namespace detail {

/// Temporaries being written, for the signal handler: fixed slots, no allocation, so the handler
/// only reads plain memory and calls unlink(), both async-signal-safe.
struct PendingTemporaries {
    static constexpr std::size_t kSlots = 64;
    static constexpr std::size_t kPathBytes = 4096;
    std::atomic<int> state[kSlots] = {};  ///< 0 free, 1 being filled, 2 armed (the handler may unlink it)
    char path[kSlots][kPathBytes] = {};
};
inline PendingTemporaries g_pending_temporaries;
inline std::atomic<unsigned long long> g_temporary_counter{0};

/// Records `tmp` for the signal handler; the slot index, or -1 when all slots are taken or the
/// path is too long (the temporary is then only removed by a later run).
inline int arm_temporary(const std::filesystem::path& tmp) noexcept {
    auto& p = g_pending_temporaries;
    const std::string& s = tmp.native();
    if (s.size() + 1 > PendingTemporaries::kPathBytes) return -1;
    for (std::size_t i = 0; i < PendingTemporaries::kSlots; ++i) {
        int expected = 0;
        if (p.state[i].compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
            std::memcpy(p.path[i], s.c_str(), s.size() + 1);
            p.state[i].store(2, std::memory_order_release);
            return static_cast<int>(i);
        }
    }
    return -1;
}

/// Frees the slot of arm_temporary (after the rename or the removal).
inline void disarm_temporary(int slot) noexcept {
    if (slot >= 0) g_pending_temporaries.state[static_cast<std::size_t>(slot)].store(0, std::memory_order_release);
}

#if MLPSLAM_POSIX_FILES
/// The handler of remove_temporaries_on_signals: unlinks every armed temporary, then dies of the
/// same signal with its default action.
inline void remove_temporaries_and_reraise(int sig) noexcept {
    auto& p = g_pending_temporaries;
    for (std::size_t i = 0; i < PendingTemporaries::kSlots; ++i)
        if (p.state[i].load(std::memory_order_acquire) == 2) ::unlink(p.path[i]);
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}
#endif

/// Removes TARGET.tmp-PID-N files beside `path` whose process PID no longer runs.
inline void remove_stale_temporaries(const std::filesystem::path& path) noexcept {
#if MLPSLAM_POSIX_FILES
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    const std::string prefix = path.filename().string() + ".tmp-";
    fs::directory_iterator it(parent, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
        std::size_t i = prefix.size();
        long long pid = 0;
        while (i < name.size() && name[i] >= '0' && name[i] <= '9' && pid < (1LL << 40)) pid = pid * 10 + (name[i++] - '0');
        if (i == prefix.size() || i >= name.size() || name[i] != '-' || pid <= 0) continue;  // not our pattern
        if (static_cast<pid_t>(pid) == ::getpid()) continue;
        if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
            std::error_code rm;
            fs::remove(it->path(), rm);
        }
    }
#else
    (void)path;
#endif
}

/// Whether `path` exists and is not a regular file or a folder (a device, a FIFO, a socket):
/// outputs are written straight into it, never renamed over it.
[[nodiscard]] inline bool is_device_or_pipe(const std::filesystem::path& path) noexcept {
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    return !ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st) &&
           !std::filesystem::is_directory(st);
}

}  // namespace detail

/// Makes SIGINT, SIGTERM and SIGHUP remove the temporaries of unfinished write_file_atomically
/// calls before the process dies (with the signal's usual exit status). Only signals whose
/// handler is still the default are taken, so a program's own handlers are left alone. Call it
/// once from main(); without it, a later write of the same target removes what a killed process
/// left. No-op where POSIX signals are missing.
inline void remove_temporaries_on_signals() noexcept {
#if MLPSLAM_POSIX_FILES
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction old {};
        if (::sigaction(sig, nullptr, &old) != 0) continue;
        if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
        struct sigaction sa {};
        sa.sa_handler = &detail::remove_temporaries_and_reraise;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = 0;
        ::sigaction(sig, &sa, nullptr);
    }
#endif
}

/// Checks, before any work, that `path` can be written: its folder exists and is writable and
/// `path` itself is not a folder.
/// @throws DataError naming the file otherwise.
inline void check_output_path(const std::filesystem::path& path) {
    namespace fs = std::filesystem;
    if (path.empty()) throw DataError("(empty output path)", 0, "no output file given");
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(parent, ec)) throw DataError(path.string(), 0, "folder does not exist: " + parent.string());
    if (fs::is_directory(path, ec)) throw DataError(path.string(), 0, "is a folder, expected a file to write");
#if MLPSLAM_POSIX_FILES
    // a device or a pipe is written straight through (write_file_atomically): only it must be writable
    if (detail::is_device_or_pipe(path)) {
        if (::access(path.c_str(), W_OK) != 0) throw DataError(path.string(), 0, "is not writable");
        return;
    }
    if (::access(parent.c_str(), W_OK | X_OK) != 0)
        throw DataError(path.string(), 0, "folder is not writable: " + parent.string());
    if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0 && ::geteuid() != 0)
        throw DataError(path.string(), 0, "file exists and is not writable");
#endif
}

/// Calls `write(std::ostream&)` on a temporary file next to `path` (TARGET.tmp-PID-N), flushes
/// it, and renames it over `path`. On any failure (the callback throws, the disk is full, the
/// folder is missing) the temporary is removed, `path` is untouched, and DataError names the file.
/// A `path` that exists and is not a regular file (/dev/null, /dev/stdout, a FIFO) is written
/// straight through: renaming over it would replace the device or pipe with a file.
template <class WriteFn>
void write_file_atomically(const std::filesystem::path& path, WriteFn&& write) {
    namespace fs = std::filesystem;
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(parent, ec)) throw DataError(path.string(), 0, "folder does not exist: " + parent.string());
    if (fs::is_directory(path, ec)) throw DataError(path.string(), 0, "is a folder, expected a file to write");
    if (detail::is_device_or_pipe(path)) {
        std::ofstream out(path, std::ios::binary);
        if (!out) throw DataError(path.string(), 0, "cannot open for writing");
        std::forward<WriteFn>(write)(static_cast<std::ostream&>(out));
        out.flush();
        if (!out) throw DataError(path.string(), 0, "write failed (I/O error)");
        return;
    }
    detail::remove_stale_temporaries(path);
    fs::path tmp = path;
#if MLPSLAM_POSIX_FILES
    const long long pid = static_cast<long long>(::getpid());
#else
    const long long pid = 1;
#endif
    tmp += ".tmp-" + std::to_string(pid) + "-" + std::to_string(detail::g_temporary_counter.fetch_add(1) + 1);
    const int slot = detail::arm_temporary(tmp);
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
        detail::disarm_temporary(slot);
        throw;
    }
    detail::disarm_temporary(slot);
}

}  // namespace mlpslam
