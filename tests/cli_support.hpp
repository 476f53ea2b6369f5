#pragma once
// Helpers of the command-line tests: run `mlpslam` in-process, and a fresh scratch folder.

#include "mlpslam/cli.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace mlpslam::test {

/// Runs `mlpslam ARGS...` in-process; its stdout and stderr go to `out` and `err`.
inline int run_cli(const std::vector<std::string>& args, std::string& out, std::string& err) {
    std::ostringstream o, e;
    std::vector<std::string> full{"mlpslam"};
    full.insert(full.end(), args.begin(), args.end());
    const int status = cli::run(full, o, e);
    out = o.str();
    err = e.str();
    return status;
}

/// The whole content of file `p` (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// An empty folder `name` under the temporary directory (emptied when it exists).
inline std::filesystem::path scratch(const char* name) {
    const auto dir = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace mlpslam::test
