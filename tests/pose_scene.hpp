#pragma once
// Synthetic pose scenes with an exact motion, for the pose tests and bench_pose: random 3-D
// points in front of a KITTI-like stereo camera, moved by a random motion, observed in both
// frames (stereo or mono in the current one), with optional pixel noise and gross outliers.

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/pose/se3.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace mlpslam::test {

struct PoseSceneOptions {
    std::size_t points = 500;
    double min_depth_m = 2.0;
    double max_depth_m = 80.0;
    double max_translation_m = 3.0;
    double max_rotation_rad = 10.0 * 3.14159265358979323846 / 180.0;
    double stereo_fraction = 0.7;    // the rest are mono in the current frame
    int max_octave = 7;
    double noise_px = 0.0;           // Gaussian std on the current observation u2, v2, right_u2
    double previous_noise_px = 0.0;  // Gaussian std on the previous pixel u1, v1 (errors the residual does not model)
    double outlier_fraction = 0.0;   // gross outliers: current pixel replaced far from the truth
};

struct PoseScene {
    StereoCamera camera{718.856, 718.856, 607.1928, 185.2157, 0.5372, 1241, 376};
    RigidMotion truth;
    std::vector<Correspondence> points;
    std::vector<std::uint8_t> outlier;  // 1 for the gross outliers
};

inline RigidMotion random_motion(Rng& rng, double max_translation_m, double max_rotation_rad) {
    Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
    axis.normalize();
    Eigen::Vector3d dir(rng.normal(), rng.normal(), rng.normal());
    dir.normalize();
    return {so3_exp(axis * rng.uniform(0.0, max_rotation_rad)), dir * rng.uniform(0.0, max_translation_m)};
}

inline PoseScene make_pose_scene(Rng& rng, const PoseSceneOptions& o) {
    PoseScene s;
    s.truth = random_motion(rng, o.max_translation_m, o.max_rotation_rad);
    const StereoCamera& cam = s.camera;
    const double w = cam.width_px, h = cam.height_px;
    auto inside = [&](double u, double v) { return u >= 0 && u <= w - 1 && v >= 0 && v <= h - 1; };
    while (s.points.size() < o.points) {
        const double u1 = rng.uniform(0.0, w - 1), v1 = rng.uniform(0.0, h - 1);
        const double z1 = rng.uniform(o.min_depth_m, o.max_depth_m);
        const Eigen::Vector3d y = s.truth * cam.back_project(u1, v1, z1);
        if (y.z() < 1.0) continue;
        const Eigen::Vector2d q = cam.project(y);
        if (!inside(q.x(), q.y())) continue;
        Correspondence c;
        c.u1 = static_cast<float>(u1 + o.previous_noise_px * rng.normal());
        c.v1 = static_cast<float>(v1 + o.previous_noise_px * rng.normal());
        c.depth1_m = static_cast<float>(z1);
        c.u2 = static_cast<float>(q.x() + o.noise_px * rng.normal());
        c.v2 = static_cast<float>(q.y() + o.noise_px * rng.normal());
        c.octave = static_cast<int>(rng.uniform_index(static_cast<std::uint64_t>(o.max_octave) + 1));
        const double ur = q.x() - cam.bf() / y.z();
        if (rng.uniform() < o.stereo_fraction && ur >= 0.0) c.right_u2 = static_cast<float>(ur + o.noise_px * rng.normal());
        s.points.push_back(c);
        s.outlier.push_back(0);
    }
    // Gross outliers: a random current pixel at least 30 px from the true one.
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        if (!(rng.uniform() < o.outlier_fraction)) continue;
        Correspondence& c = s.points[i];
        double u, v;
        do {
            u = rng.uniform(0.0, w - 1);
            v = rng.uniform(0.0, h - 1);
        } while ((u - c.u2) * (u - c.u2) + (v - c.v2) * (v - c.v2) < 30.0 * 30.0);
        c.u2 = static_cast<float>(u);
        c.v2 = static_cast<float>(v);
        if (c.has_right_u2()) c.right_u2 = static_cast<float>(u - rng.uniform(1.0, 100.0));
        s.outlier[i] = 1;
    }
    return s;
}

inline double translation_error_m(const RigidMotion& a, const RigidMotion& b) {
    return (a.translation - b.translation).norm();
}
inline double rotation_error_rad(const RigidMotion& a, const RigidMotion& b) {
    return so3_log(a.rotation.transpose() * b.rotation).norm();
}

// A street seen from a camera that moved by `ego` (T_{t<-t-1}): `statics` points of the world and
// `movers` points of one object that moved by `object_shift_m` (in camera t-1) besides, as a bus
// crossing ahead; 0.5 px of noise, 70 % stereo.
inline std::vector<Correspondence> two_motion_street(Rng& rng, const StereoCamera& cam, const RigidMotion& ego,
                                                     std::size_t statics, std::size_t movers, const Eigen::Vector3d& object_shift_m) {
    std::vector<Correspondence> points;
    for (std::size_t i = 0; i < statics + movers; ++i) {
        const bool mover = i >= statics;
        const double z = mover ? rng.uniform(9.0, 13.0) : rng.uniform(4.0, 30.0);
        const Eigen::Vector3d x = cam.back_project(rng.uniform(50.0, 1190.0), rng.uniform(40.0, 330.0), z);
        const Eigen::Vector3d y = ego * (mover ? Eigen::Vector3d(x + object_shift_m) : x);
        if (!(y.z() > 1.0)) continue;
        Correspondence c;
        const Eigen::Vector2d uv1 = cam.project(x), uv2 = cam.project(y);
        c.u1 = static_cast<float>(uv1.x()), c.v1 = static_cast<float>(uv1.y()), c.depth1_m = static_cast<float>(x.z());
        c.u2 = static_cast<float>(uv2.x() + 0.5 * rng.normal()), c.v2 = static_cast<float>(uv2.y() + 0.5 * rng.normal());
        if (rng.uniform(0.0, 1.0) < 0.7) c.right_u2 = static_cast<float>(uv2.x() - cam.bf() / y.z() + 0.5 * rng.normal());
        points.push_back(c);
    }
    return points;
}

}  // namespace mlpslam::test
