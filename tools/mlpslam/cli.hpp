#pragma once
// The command line's plumbing: a registry of subcommands, the run context (streams, --quiet,
// terminal or not), progress on stderr, and the exit-status convention
// (0 success, 1 failure, 2 bad input or usage).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace mlpslam::cli {

/// Exit status of a command whose input was malformed or missing (DataError, usage).
inline constexpr int kExitBadInput = 2;

/// What a command may use while it runs.
struct Context {
    std::ostream& out;        ///< results: one JSON object with --json, human text otherwise
    std::ostream& err;        ///< messages and progress
    bool quiet = false;       ///< --quiet given
    bool interactive = false; ///< stdout is a terminal (progress is shown only then and without --quiet)

    [[nodiscard]] bool show_progress() const noexcept { return interactive && !quiet; }
};

/// Adds one subcommand to the application; called once per run.
using AddCommand = std::function<void(CLI::App& app, Context& context)>;

/// Registers a subcommand at static-initialisation time: `static const Register r{"name", fn};`.
struct Register {
    Register(std::string name, AddCommand add);
};

/// Builds the application, parses `args` (args[0] is the program name) and runs the chosen
/// subcommand. Never throws: errors are printed on `err` with the exit status.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, bool interactive = false);

/// CLI11 checks for numeric options that also refuse NaN and infinities (CLI11's PositiveNumber
/// and NonNegativeNumber let "nan" through).
[[nodiscard]] CLI::Validator finite_number();
[[nodiscard]] CLI::Validator finite_positive();
[[nodiscard]] CLI::Validator finite_non_negative();

/// Writes `j` as one line of JSON on the context's output (through json_text).
void print_json(Context& context, const nlohmann::json& j);

/// `j` as JSON text (`indent` as nlohmann's dump); bytes that are not UTF-8 (in a file name, a
/// CSV header, a model's provenance) become U+FFFD instead of an exception. Every JSON the
/// commands print or write goes through it.
[[nodiscard]] std::string json_text(const nlohmann::json& j, int indent = -1);

/// Checks, before any work, that the file of output option `option` ("--out") can be written
/// (mlpslam::check_output_path).
/// @throws DataError naming the file and the option otherwise.
void check_output(const std::string& path, const std::string& option);

/// Progress meter on stderr, silent unless context.show_progress(): "label: done/total, ETA".
class Progress {
public:
    Progress(Context& context, std::string label, std::size_t total);
    void update(std::size_t done);
    void finish();

private:
    Context& context_;
    std::string label_;
    std::size_t total_;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_;
    bool active_;
};

}  // namespace mlpslam::cli
