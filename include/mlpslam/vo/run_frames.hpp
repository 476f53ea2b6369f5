#pragma once
/// @file vo/run_frames.hpp
/// A run's frames as a CSV file, one line per frame: the per-frame times (every RunModule), the
/// map's size after the frame and whether a local BA was written back in it. What the scaling
/// measurements (scripts/measure_scaling.sh) and anyone plotting a run's latency read. Written
/// atomically (a temporary file renamed over the target). Part of mlpslam::opencv.

#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/vo/run.hpp>

#include <cstddef>
#include <filesystem>
#include <ostream>

namespace mlpslam::vo {

/// The header line of write_frames_csv.
inline void write_frames_csv_header(std::ostream& out) {
    out << "frame,tracked,map_tracked,keyframe,keyframes,map_points,ba_finished,ba_interrupted,ba_solve_ms,far_check_points,far_bias_px,far_evidence_px,far_stereo,close_points,far_points,refused_consensus";
    for (const std::string_view name : kRunModuleNames) out << ',' << name << "_ms";
    out << '\n';
}

/// Writes every frame of `run` to `path` (CSV with a header line; times in milliseconds).
/// @throws DataError naming the file when it cannot be written (nothing is left behind).
inline void write_frames_csv(const std::filesystem::path& path, const SequenceRun& run) {
    write_file_atomically(path, [&](std::ostream& out) {
        write_frames_csv_header(out);
        for (const RunFrame& f : run.frames) {
            out << f.index << ',' << f.tracked << ',' << f.map_tracked << ',' << f.keyframe << ',' << f.keyframes << ','
                << f.map_points << ',' << f.ba_finished << ',' << f.ba_interrupted << ',' << f.ba_solve_ms << ','
                << f.far_check_points << ',' << f.far_bias_px << ',' << f.far_evidence_px << ',' << f.far_stereo << ','
                << f.scene.close << ',' << f.scene.far << ',' << f.refused_consensus;
            for (const double ms : f.ms) out << ',' << ms;
            out << '\n';
        }
    });
}

}  // namespace mlpslam::vo
