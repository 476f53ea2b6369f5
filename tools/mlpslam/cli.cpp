#include "mlpslam/cli.hpp"

#include <mlpslam/error.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/version.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

namespace mlpslam::cli {
namespace {

std::map<std::string, AddCommand>& registry() {
    static std::map<std::string, AddCommand> commands;  // sorted by name: stable --help
    return commands;
}

}  // namespace

Register::Register(std::string name, AddCommand add) { registry().emplace(std::move(name), std::move(add)); }

namespace {
CLI::Validator number_check(std::string name, bool (*ok)(double), std::string expected) {
    return CLI::Validator(
        [ok, expected](std::string& text) -> std::string {
            double v = 0;
            std::size_t used = 0;
            try {
                v = std::stod(text, &used);
            } catch (const std::exception&) {
                return "'" + text + "' is not a number";
            }
            if (used != text.size()) return "'" + text + "' is not a number";
            if (!std::isfinite(v) || !ok(v)) return "'" + text + "' is not " + expected;
            return {};
        },
        expected, std::move(name));
}
}  // namespace

CLI::Validator finite_number() {
    return number_check("FINITE", [](double) { return true; }, "a finite number");
}
CLI::Validator finite_positive() {
    return number_check("POSITIVE", [](double v) { return v > 0; }, "a finite number > 0");
}
CLI::Validator finite_non_negative() {
    return number_check("NON-NEGATIVE", [](double v) { return v >= 0; }, "a finite number >= 0");
}

std::string json_text(const nlohmann::json& j, int indent) {
    return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

void print_json(Context& context, const nlohmann::json& j) { context.out << json_text(j) << '\n'; }

void check_output(const std::string& path, const std::string& option) {
    try {
        check_output_path(path);
    } catch (const DataError& e) {
        throw DataError(e.file(), 0, option + ": " + std::string(e.what()).substr(e.file().size() + 2));
    }
}

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, bool interactive) {
    Context context{out, err, false, interactive};
    CLI::App app{"mlpslam: dynamic feature filters for stereo visual odometry (MLP-SLAM)", "mlpslam"};
    app.set_version_flag("--version", std::string(kVersion));
    app.add_flag("--quiet,-q", context.quiet, "No progress on stderr");
    app.require_subcommand(1);
    for (auto& [name, add] : registry()) add(app, context);

    std::vector<std::string> reversed(args.size() > 1 ? args.begin() + 1 : args.end(), args.end());
    std::reverse(reversed.begin(), reversed.end());
    try {
        app.parse(reversed);
    } catch (const CLI::CallForHelp& e) {
        out << app.help();
        return 0;
    } catch (const CLI::CallForAllHelp& e) {
        out << app.help("", CLI::AppFormatMode::All);
        return 0;
    } catch (const CLI::CallForVersion& e) {
        out << kVersion << '\n';
        return 0;
    } catch (const CLI::ParseError& e) {
        // Subcommand help (--help after a subcommand) arrives here too, as CallForHelp from a sub-app.
        if (e.get_exit_code() == 0) {
            const CLI::App* sub = &app;
            for (auto* s = app.get_subcommands().empty() ? nullptr : app.get_subcommands().front(); s;
                 s = s->get_subcommands().empty() ? nullptr : s->get_subcommands().front())
                sub = s;
            out << sub->help();
            return 0;
        }
        err << "mlpslam: " << e.what() << "\n";
        err << "Run with --help for usage.\n";
        return kExitBadInput;
    } catch (const DataError& e) {
        err << "mlpslam: error: " << e.what() << '\n';
        return kExitBadInput;
    } catch (const InvalidArgument& e) {
        err << "mlpslam: error: " << e.what() << '\n';
        return kExitBadInput;
    } catch (const std::exception& e) {
        err << "mlpslam: error: " << e.what() << '\n';
        return 1;
    }
    return 0;
}

Progress::Progress(Context& context, std::string label, std::size_t total)
    : context_(context), label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()),
      last_(start_), active_(context.show_progress()) {}

void Progress::update(std::size_t done) {
    if (!active_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::ostringstream line;
    line << '\r' << label_ << ": " << done << '/' << total_;
    if (done > 0 && done < total_) {
        const double eta = elapsed / static_cast<double>(done) * static_cast<double>(total_ - done);
        line << ", ETA " << std::fixed << std::setprecision(0) << eta << " s   ";
    } else {
        line << ", " << std::fixed << std::setprecision(1) << elapsed << " s   ";
    }
    context_.err << line.str() << std::flush;
}

void Progress::finish() {
    if (!active_) return;
    update(total_);
    context_.err << '\n';
    active_ = false;
}

}  // namespace mlpslam::cli
