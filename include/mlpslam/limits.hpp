#pragma once
/// @file limits.hpp
/// The largest inputs the library and the programs accept, stated once. Readers and commands
/// refuse anything beyond these with a message that names the limit and the file (and line).
/// They exist so that damaged or hostile input (a 2 GB line, a model of 10^10 weights) fails
/// early and clearly instead of exhausting memory.

#include <cstddef>

namespace mlpslam::limits {

/// Longest text line any reader accepts, bytes (CSV rows, pose rows, calibration lines, weights).
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
/// Widest MLP layer (input, hidden or output), neurons.
inline constexpr std::size_t kMaxMlpLayerWidth = 4096;
/// Most MLP layers (hidden + output).
inline constexpr std::size_t kMaxMlpLayers = 16;
/// Most rows of a labelled dataset.
inline constexpr std::size_t kMaxDatasetRows = std::size_t{20'000'000};
/// Largest image side, pixels.
inline constexpr int kMaxImageSidePx = 16384;
/// Smallest image side the stereo frontend can extract features from, pixels (ORB's edge and
/// patch need at least this at level 0).
inline constexpr int kMinImageSidePx = 64;
/// Most frames of a sequence, a drive or a trajectory file.
inline constexpr std::size_t kMaxFrames = std::size_t{1'000'000};
/// Most correspondences of one frame handed to the pipeline.
inline constexpr std::size_t kMaxPointsPerFrame = std::size_t{1'000'000};

}  // namespace mlpslam::limits
