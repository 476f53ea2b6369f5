// KITTI pose files: every pose accepted is a finite rigid motion within the coordinate limit,
// and relative motions between them stay finite.
#include "fuzz_common.hpp"

#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/limits.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    std::vector<RigidMotion> poses;
    try {
        poses = parse_kitti_poses(in, "poses.txt");
    } catch (const DataError&) {
        return 0;
    }
    for (std::size_t i = 0; i < poses.size(); ++i) {
        mlpslam_fuzz::require(poses[i].is_valid(1e-3), "an invalid pose accepted");
        mlpslam_fuzz::require(poses[i].translation.cwiseAbs().maxCoeff() <= limits::kMaxCoordinateM, "position beyond the limit");
        if (i > 0) {
            const RigidMotion rel = poses[i - 1].inverse() * poses[i];
            mlpslam_fuzz::require(rel.rotation.allFinite() && rel.translation.allFinite(), "non-finite relative motion");
        }
    }
    if (poses.size() >= 2) {
        TrajectoryEvaluationOptions o;
        const TrajectoryEvaluation e = evaluate_trajectory(poses, poses, o);
        mlpslam_fuzz::require(std::isfinite(e.ate_rmse_m) && std::isfinite(e.rpe.translation_rmse_m), "non-finite errors");
    }
    return 0;
}
