// mlpslam simulate --out ROOT --seq NN --scenario NAME --frames N --seed S [--json]
// Renders a simulated stereo street sequence in the KITTI odometry layout (kitti/sim_writer.hpp).

#include "mlpslam/cli.hpp"

#include <mlpslam/kitti/sim_writer.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/sim/sequence.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace mlpslam::cli {
namespace {

// Every scenario name, comma-separated (sim::kScenarioNames).
std::string scenario_list() {
    std::string out;
    for (const std::string_view name : sim::kScenarioNames) (out += out.empty() ? "" : ", ") += name;
    return out;
}

struct SimulateOptions {
    std::string out;
    std::string seq = "00";
    std::string scenario = "parked";
    std::size_t frames = 100;
    std::uint64_t seed = 1;
    bool json = false;
};

void run_simulate(Context& context, const SimulateOptions& o) {
    const auto scenario = sim::parse_scenario(o.scenario);
    if (!scenario) throw InvalidArgument("--scenario must be one of " + scenario_list() + "; got '" + o.scenario + "'");
    const std::size_t max_frames = std::min(limits::kMaxFrames, sim::kMaxSimFrames);
    if (o.frames < 1 || o.frames > max_frames)
        throw InvalidArgument("--frames must be in [1, " + std::to_string(max_frames) + "], got " + std::to_string(o.frames));
    sim::SimConfig config;
    config.scenario = *scenario, config.seed = o.seed, config.frames = o.frames;
    const auto start = std::chrono::steady_clock::now();
    sim::StereoSimulator simulator(config);
    Progress progress(context, "simulate " + o.scenario, o.frames);
    const kitti::SimWriteSummary s =
        kitti::write_simulated_sequence(simulator, o.out, o.seq, [&](std::size_t done, std::size_t) { progress.update(done); });
    progress.finish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.json) {
        print_json(context, {{"out", o.out},
                             {"sequence", o.seq},
                             {"sequence_dir", s.sequence_dir.string()},
                             {"scenario", o.scenario},
                             {"seed", o.seed},
                             {"frames", s.frames},
                             {"labels", s.labels},
                             {"moving_labels", s.moving_labels},
                             {"tracks", s.tracks},
                             {"moving_tracks", s.moving_tracks},
                             {"seconds", seconds}});
        return;
    }
    context.out << s.sequence_dir.string() << ": " << s.frames << " frames of '" << o.scenario << "' (seed " << o.seed << "), "
                << s.labels << " object boxes (" << s.moving_labels << " moving) of " << s.tracks << " tracks ("
                << s.moving_tracks << " moving), " << seconds << " s\n";
}

const Register simulate_command{"simulate", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<SimulateOptions>();
    auto* cmd = app.add_subcommand("simulate", "Render a simulated stereo street sequence in the KITTI odometry layout");
    cmd->add_option("--out", o->out, "Output root (gets sequences/NN/ and poses/NN.txt)")->required();
    cmd->add_option("--seq", o->seq, "Sequence name (folder under sequences/)")->capture_default_str();
    cmd->add_option("--scenario", o->scenario, scenario_list() + " (docs/simulator.md)")->capture_default_str();
    cmd->add_option("--frames", o->frames, "Number of frames (10 Hz)")->capture_default_str();
    cmd->add_option("--seed", o->seed, "Random seed: the same seed gives the same bytes")->capture_default_str();
    cmd->add_flag("--json", o->json, "Print the summary as one JSON object");
    cmd->callback([&context, o] { run_simulate(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
