// The optional Ceres part through the installed package: one free keyframe, one fixed, four points.
#include <mlpslam/ceres/local_ba.hpp>

#include <cstdio>

int main() {
    mlpslam::BundleProblem problem;
    problem.camera = {700.0, 700.0, 600.0, 180.0, 0.5, 1200, 360};
    problem.keyframe_poses = {mlpslam::RigidMotion::identity(), mlpslam::RigidMotion::identity()};
    problem.keyframe_poses[1].translation = {0.0, 0.0, -1.0};
    problem.keyframe_fixed = {1, 0};
    for (int i = 0; i < 8; ++i) problem.points_world.emplace_back(-2.0 + i % 4, -1.0 + i / 4, 10.0 + i);
    for (std::uint32_t k = 0; k < 2; ++k)
        for (std::uint32_t p = 0; p < problem.points_world.size(); ++p) {
            const Eigen::Vector3d y = problem.keyframe_poses[k] * problem.points_world[p];
            const Eigen::Vector2d uv = problem.camera.project(y);
            problem.observations.push_back({k, p, uv.x(), uv.y(), uv.x() - problem.camera.bf() / y.z(), 0});
        }
    problem.keyframe_poses[1].translation.x() += 0.05;  // perturbed: the adjuster must undo it
    mlpslam::CeresLocalBundleAdjuster adjuster;
    const mlpslam::BundleResult result = adjuster.adjust(problem);
    const double error_m = (problem.keyframe_poses[1].translation - Eigen::Vector3d(0.0, 0.0, -1.0)).norm();
    std::printf("ok=%d iterations=%zu error=%.2e m\n", result.ok ? 1 : 0, result.iterations, error_m);
    return result.ok && error_m < 1e-4 ? 0 : 1;
}
