// TUM trajectories: timestamps strictly increase, quaternions give rotations, positions stay
// within the coordinate limit, and associating a trajectory with itself pairs every pose.
#include "fuzz_common.hpp"

#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/limits.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    std::vector<TimedPose> poses;
    try {
        poses = parse_tum_trajectory(in, "t.txt");
    } catch (const DataError&) {
        return 0;
    }
    for (std::size_t i = 0; i < poses.size(); ++i) {
        mlpslam_fuzz::require(poses[i].pose.is_valid(1e-6), "a quaternion that is not a rotation");
        mlpslam_fuzz::require(i == 0 || poses[i].timestamp_s > poses[i - 1].timestamp_s, "timestamps do not increase");
        mlpslam_fuzz::require(poses[i].pose.translation.cwiseAbs().maxCoeff() <= limits::kMaxCoordinateM, "position beyond the limit");
    }
    const auto pairs = associate_by_timestamp(poses, poses, 0.0);
    mlpslam_fuzz::require(pairs.size() == poses.size(), "self-association lost a pose");
    return 0;
}
