#pragma once
/// @file version.hpp
/// Library version.

#define MLPSLAM_VERSION_MAJOR 0
#define MLPSLAM_VERSION_MINOR 1
#define MLPSLAM_VERSION_PATCH 0

namespace mlpslam {
/// "major.minor.patch".
inline constexpr const char* kVersion = "0.1.0";
}  // namespace mlpslam
