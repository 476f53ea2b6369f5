#pragma once
/// @file eval/suite/plan.hpp
/// The evidence suite's jobs as shell lines: first the simulations, then one `mlpslam run` per
/// (scenario or drive, replicate, mode). Layout:
///
///     DATA/NAME_sSEED_fFRAMES/               a simulated sequence (KITTI odometry layout, sequence 00)
///     DATA/trajectories/NAME_sSEED_fFRAMES/MODE.txt   its runs' trajectories
///     DATA/trajectories/DRIVE_firstK/MODE.txt         a drive's
///     RUNS/NAME/REPLICATE/MODE.json          what `mlpslam run --json` printed
///
/// The frame count is in the sequence's name so two suites that simulate the same seed at
/// different lengths never share a folder. Every output appears whole or not at all: a sequence
/// is simulated into NAME.tmp and renamed, a run's JSON goes to MODE.json.tmp and is renamed once
/// the run succeeded. A run whose JSON is complete (the caller's predicate) is left out, and so is
/// a simulation no remaining run needs or whose folder is there; a sequence the caller calls stale
/// (rendered by another simulator version) is rendered again, replacing it, with every run on it.
/// Eigen/std only.

#include <mlpslam/eval/suite/spec.hpp>
#include <mlpslam/pipeline/modes.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::eval {

/// Where the jobs read and write, as the shell lines spell them (relative paths are relative to
/// the folder the lines run in, normally the repository root).
struct SuitePlanPaths {
    std::filesystem::path data;                                  ///< simulated sequences, trajectories
    std::filesystem::path runs;                                  ///< the runs' JSON
    std::string binary = "build/release/bin/mlpslam";            ///< the mlpslam program
    std::filesystem::path kitti_raw_root = "../shared/data/kitti_raw";  ///< holds the drives' DATE_DIRs
    std::filesystem::path repo = ".";                            ///< the model and fit-on paths are relative to it
};

/// Where a simulated sequence stands.
enum class SequenceState : std::uint8_t {
    Missing,  ///< not there: rendered when a run needs it
    Current,  ///< there, rendered by this simulator
    Stale,    ///< there, rendered by another simulator version: rendered again, replacing it, and
              ///< every run on it done again, complete or not
};

/// What is done already; an unset predicate means nothing is.
struct SuitePlanState {
    /// True when the run's JSON (`json`) exists and holds a complete result.
    std::function<bool(const SuiteEntry& entry, std::uint64_t replicate, FilterMode mode,
                       const std::filesystem::path& json)>
        run_done;
    /// Where the simulated sequence `dir` of `entry` stands.
    std::function<SequenceState(const SuiteEntry& entry, const std::filesystem::path& dir)> sequence;
};

enum class SuiteJobKind : std::uint8_t { Simulate, Run };

/// One job: what it makes and the shell line that makes it.
struct SuiteJob {
    SuiteJobKind kind = SuiteJobKind::Run;
    std::string entry;
    std::uint64_t replicate = 0;
    std::string mode;                ///< runs only
    std::filesystem::path output;    ///< the sequence folder, or the run's JSON
    std::string command;             ///< one shell line
};

/// The jobs still to do.
struct SuitePlan {
    std::vector<SuiteJob> simulate;
    std::vector<SuiteJob> run;
    std::size_t runs_done = 0;         ///< runs left out as complete
    std::size_t simulations_done = 0;  ///< sequences left out (there, or no run needs them)
    std::size_t simulations_stale = 0; ///< sequences of another simulator version, rendered again

    /// `# simulate`, one line per simulation, `# run`, one line per run.
    [[nodiscard]] std::string text() const {
        std::string out = "# simulate\n";
        for (const SuiteJob& j : simulate) out += j.command + '\n';
        out += "# run\n";
        for (const SuiteJob& j : run) out += j.command + '\n';
        return out;
    }
};

/// `s` as one POSIX shell word: as it is when it holds only safe characters, else single-quoted.
[[nodiscard]] inline std::string shell_quote(std::string_view s) {
    const bool safe = !s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                        "0123456789_./-+=:,@%") == std::string_view::npos;
    if (safe) return std::string(s);
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

/// RUNS/NAME/REPLICATE/MODE.json.
[[nodiscard]] inline std::filesystem::path suite_run_json(const std::filesystem::path& runs, const SuiteEntry& e,
                                                          std::uint64_t replicate, FilterMode mode) {
    return runs / e.name / std::to_string(replicate) / (std::string(to_string(mode)) + ".json");
}

/// DATA/NAME_sSEED_fFRAMES, the simulated sequence of a scenario's seed.
[[nodiscard]] inline std::filesystem::path suite_sequence_dir(const std::filesystem::path& data, const SuiteEntry& e,
                                                              std::uint64_t seed) {
    return data / (e.name + "_s" + std::to_string(seed) + "_f" + std::to_string(e.frames));
}

/// Where a run writes its trajectory: DATA/trajectories/NAME_sSEED_fFRAMES/MODE.txt, or
/// DATA/trajectories/DRIVE_firstK/MODE.txt (beside the sequences, never in them: a sequence's
/// folder appears only when its simulation succeeded).
[[nodiscard]] inline std::filesystem::path suite_trajectory(const std::filesystem::path& data, const SuiteEntry& e,
                                                            std::uint64_t replicate, FilterMode mode) {
    const std::string file = std::string(to_string(mode)) + ".txt";
    const std::string run = e.is_drive() ? e.name + "_first" + std::to_string(replicate)
                                         : suite_sequence_dir({}, e, replicate).string();
    return data / "trajectories" / run / file;
}

/// The jobs of `spec` still to do.
[[nodiscard]] inline SuitePlan plan_suite(const SuiteSpec& spec, const SuitePlanPaths& paths,
                                          const SuitePlanState& state = {}) {
    namespace fs = std::filesystem;
    SuitePlan plan;
    const std::string bin = shell_quote(paths.binary);
    auto q = [](const fs::path& p) { return shell_quote(p.lexically_normal().string()); };
    for (const SuiteEntry& e : spec.entries)
        for (std::uint64_t rep : e.replicates) {
            std::size_t remaining = 0;
            const fs::path seq = e.is_drive() ? fs::path() : suite_sequence_dir(paths.data, e, rep);
            const SequenceState seq_state =
                e.is_drive() || !state.sequence ? SequenceState::Missing : state.sequence(e, seq);
            const bool stale = seq_state == SequenceState::Stale;
            for (FilterMode mode : spec.modes) {
                const fs::path json = suite_run_json(paths.runs, e, rep, mode);
                if (!stale && state.run_done && state.run_done(e, rep, mode, json)) {
                    ++plan.runs_done;
                    continue;
                }
                ++remaining;
                const fs::path traj = suite_trajectory(paths.data, e, rep, mode);
                fs::path tmp = json;
                tmp += ".tmp";
                std::string c = "mkdir -p " + q(json.parent_path()) + " " + q(traj.parent_path()) + " && " + bin +
                                " --quiet run --threads 1 ";
                if (e.is_drive())
                    c += "--kitti-raw " + q(paths.kitti_raw_root / e.date_dir) + " --drive " + shell_quote(e.name) +
                         " --first " + std::to_string(rep);
                else
                    c += "--kitti-odom " + q(seq) + " --seq 00";
                c += " --mode " + std::string(to_string(mode));
                if (uses_mlp(mode) && !uses_boxes(mode)) c += " --model " + q(paths.repo / spec.model_without_boxes);
                if (rule_of(mode)) c += " --fit-on " + q(paths.repo / spec.fit_on);
                c += " --json --out " + q(traj) + " > " + q(tmp) + " && mv " + q(tmp) + " " + q(json);
                plan.run.push_back({SuiteJobKind::Run, e.name, rep, std::string(to_string(mode)), json, std::move(c)});
            }
            if (e.is_drive()) continue;
            if (!stale && (remaining == 0 || seq_state == SequenceState::Current)) {
                ++plan.simulations_done;
                continue;
            }
            plan.simulations_stale += stale;
            fs::path tmp = seq;
            tmp += ".tmp";
            std::string c = bin + " --quiet simulate --out " + q(tmp) + " --seq 00 --scenario " + shell_quote(e.name) +
                            " --frames " + std::to_string(e.frames) + " --seed " + std::to_string(rep) + " > /dev/null && " +
                            (stale ? "rm -rf " + q(seq) + " && " : std::string()) + "mv -T " + q(tmp) + " " + q(seq);
            plan.simulate.push_back({SuiteJobKind::Simulate, e.name, rep, {}, seq, std::move(c)});
        }
    return plan;
}

}  // namespace mlpslam::eval
