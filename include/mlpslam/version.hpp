#pragma once
/// @file version.hpp
/// Library version.

#define MLPSLAM_VERSION_MAJOR 0
#define MLPSLAM_VERSION_MINOR 2
#define MLPSLAM_VERSION_PATCH 0

namespace mlpslam {
/// "major.minor.patch".
inline constexpr const char* kVersion = "0.2.0";
}  // namespace mlpslam
