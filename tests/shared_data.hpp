#pragma once
// Where the tests find the shared real data (../shared/data, given by CMake as
// MLPSLAM_SHARED_DATA_DIR): the KITTI raw drive and its reference poses. A test that needs the
// drive calls require_drive(), which fails (never skips) naming the missing path.
// Include after <catch2/catch.hpp>.

#include <filesystem>
#include <string>

namespace mlpslam::test {

inline const std::filesystem::path kSharedData = MLPSLAM_SHARED_DATA_DIR;
inline const std::filesystem::path kDateDir = kSharedData / "kitti_raw" / "2011_09_26";
inline const std::string kDrive = "2011_09_26_drive_0001_sync";
inline const std::filesystem::path kReferencePoses =
    kSharedData / "kitti_raw" / "reference" / "2011_09_26_drive_0001_cam0_poses.txt";

/// Fails the test, naming the path, when the shared drive is not there.
inline void require_drive() {
    INFO("shared KITTI raw drive missing: " << (kDateDir / kDrive).string());
    REQUIRE(std::filesystem::is_directory(kDateDir / kDrive));
}

}  // namespace mlpslam::test
