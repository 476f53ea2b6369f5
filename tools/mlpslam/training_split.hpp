#pragma once
// The split `mlpslam train` fits on, in one place for every command that must use the same one
// (train, calibrate): each --data value one source (its comma-separated files pooled), split on
// its own by eval::EvalProtocol with the same filters and seed.

#include <mlpslam/error.hpp>
#include <mlpslam/eval/data.hpp>
#include <mlpslam/eval/protocol.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace mlpslam::cli {

/// Loads each --data value as one source (comma-separated files pooled into one).
/// @throws InvalidArgument for an empty file name or a value naming none; DataError from the CSVs.
inline std::vector<std::unique_ptr<eval::EvalData>> load_training_sources(const std::vector<std::string>& data) {
    std::vector<std::unique_ptr<eval::EvalData>> sources;
    for (const auto& list : data) {
        std::vector<std::filesystem::path> files;
        std::stringstream ss(list);
        for (std::string f; std::getline(ss, f, ',');) {
            if (f.empty()) throw InvalidArgument("--data: empty file name in '" + list + "'");
            files.emplace_back(f);
        }
        if (files.empty()) throw InvalidArgument("--data names no file");
        sources.push_back(std::make_unique<eval::EvalData>(eval::EvalData::load_pool(files)));
    }
    return sources;
}

/// The split's settings: --drop-ambiguous, --min-motion-px and --seed.
[[nodiscard]] inline eval::ProtocolConfig training_split(bool drop_ambiguous, std::optional<double> min_motion_px,
                                                         std::uint64_t seed) {
    eval::ProtocolConfig c;
    c.filter.drop_ambiguous = drop_ambiguous;
    c.filter.min_motion_px = min_motion_px;
    c.first_seed = seed;
    return c;
}

}  // namespace mlpslam::cli
