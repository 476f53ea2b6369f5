#pragma once
// The detector stand-in's flags, one set for every command that takes boxes (run, label):
// --detector ideal|noisy, and --detector-seed, -miss, -jitter-px, -false-positives, -min-hits,
// which need --detector noisy; and the JSON block that reports what the stand-in did.

#include "mlpslam/cli.hpp"

#include <mlpslam/detection/stand_in.hpp>
#include <mlpslam/error.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace mlpslam::cli {

struct DetectorOptions {
    std::string kind = "ideal";
    DetectorStandInConfig config;  // kind set by resolve(); seed and noise by the flags
    std::vector<CLI::Option*> noise_options;

    /// Adds the flags to `cmd`; call resolve() in the command's callback.
    void add(CLI::App* cmd, const std::string& what_noisy_means) {
        cmd->add_option("--detector", kind, "Boxes: ideal (the labels) or noisy (" + what_noisy_means + ")")
            ->check(CLI::IsMember({"ideal", "noisy"}))
            ->capture_default_str();
        noise_options = {
            cmd->add_option("--detector-seed", config.seed, "Seed of the detector noise (with --detector noisy)")
                ->capture_default_str(),
            cmd->add_option("--detector-miss", config.noise.miss_rate,
                            "Probability a true box is missed (with --detector noisy)")
                ->check(CLI::Range(0.0, 1.0))
                ->capture_default_str(),
            cmd->add_option("--detector-jitter-px", config.noise.jitter_px,
                            "Sd of a detected box centre per axis, px (with --detector noisy)")
                ->check(finite_non_negative())
                ->capture_default_str(),
            cmd->add_option("--detector-false-positives", config.noise.false_positive_rate,
                            "Expected false positives per frame per true box of the frame (with --detector noisy)")
                ->check(CLI::Range(0.0, 10.0))
                ->capture_default_str(),
            cmd->add_option("--detector-min-hits", config.tracker.min_hits,
                            "Detections before the SORT tracker outputs a track (with --detector noisy; 2 before "
                            "session 19: a new object unmasked in its first frame)")
                ->check(CLI::Range(1, 10))
                ->capture_default_str()};
    }

    /// Sets config.kind from --detector.
    /// @throws InvalidArgument when a noise flag is given without --detector noisy.
    void resolve() {
        config.kind = *parse_detector_kind(kind);
        if (config.kind == DetectorKind::Ideal)
            for (const CLI::Option* option : noise_options)
                if (option->count() > 0)
                    throw InvalidArgument(option->get_name() + " sets the detector noise: it needs --detector noisy");
    }

    /// The kind, the noise (Noisy only) and the stand-in's counts.
    [[nodiscard]] nlohmann::json json(const DetectorStandInStats& s) const {
        nlohmann::json j{{"kind", kind}};
        if (config.kind == DetectorKind::Noisy) {
            const auto& n = config.noise;
            j["seed"] = config.seed;
            j["miss_rate"] = n.miss_rate, j["jitter_px"] = n.jitter_px, j["scale_jitter"] = n.scale_jitter;
            j["false_positive_rate"] = n.false_positive_rate, j["class_confusion"] = n.class_confusion;
            j["min_hits"] = config.tracker.min_hits, j["max_age"] = config.tracker.max_age;
        }
        j["truth_boxes"] = s.truth_boxes, j["detections"] = s.detections, j["missed"] = s.missed;
        j["false_positives"] = s.false_positives, j["output_boxes"] = s.output_boxes;
        j["output_false"] = s.output_false, j["output_coasting"] = s.output_coasting, j["tracks"] = s.tracks;
        return j;
    }
};

}  // namespace mlpslam::cli
