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

// Plausible ranges of physical values read from files. Values outside them are not wrong as
// numbers but make every later result meaningless (a baseline of 1e-300 m gives infinite
// depths, a position of 1e300 m loses every digit of a relative motion), so readers refuse them.

/// Focal lengths fx, fy and the principal point's |cx|, |cy| of a calibration, pixels.
inline constexpr double kMinFocalPx = 1.0;
inline constexpr double kMaxFocalPx = 1e6;
/// Stereo baseline of a calibration, metres (1 mm to 1 km).
inline constexpr double kMinBaselineM = 1e-3;
inline constexpr double kMaxBaselineM = 1e3;
/// Largest |coordinate| of a position in a pose file, a calibration translation or a tracklet, metres.
inline constexpr double kMaxCoordinateM = 1e8;
/// OXTS altitude, metres (below the Dead Sea to above any aircraft).
inline constexpr double kMinAltitudeM = -1e3;
inline constexpr double kMaxAltitudeM = 1e5;
/// Largest |roll|, |pitch|, |yaw| of an OXTS packet, radians (KITTI writes them in [-pi, pi]).
inline constexpr double kMaxOxtsAngleRad = 6.2831853071795865;

}  // namespace mlpslam::limits
