#pragma once
// Synthetic local-BA windows for test_local_ba and bench_local_ba: keyframes driving along a
// street (forward along z, a little yaw), points on the two facades and the road, observed by
// every keyframe that sees them in the image within the stereo range (stereo where the right
// column is in the image and the point is near, mono otherwise or for mono-only points), pixel
// noise scaled by the octave's sigma, optional gross outliers; then the free poses and every
// point perturbed. The truth is kept to score the adjustment.

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/map/bundle.hpp>
#include <mlpslam/pose/se3.hpp>
#include <mlpslam/random.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mlpslam::test {

struct BundleSceneOptions {
    std::size_t keyframes = 8;
    std::size_t fixed_keyframes = 2;   // the first ones are the anchors
    std::size_t points = 500;
    double keyframe_spacing_m = 1.0;
    double observe_probability = 0.8;  // of a visible point in a keyframe
    double stereo_max_depth_m = 40.0;  // farther points are observed mono
    double mono_point_fraction = 0.1;  // points observed mono by every keyframe
    int max_octave = 3;
    double noise_px = 1.0;             // Gaussian std at octave 0, times 1.2^octave
    double outlier_fraction = 0.0;     // observations replaced by a pixel >= 30 px from the truth
    double pose_perturbation_m = 0.1;  // per free keyframe: uniform direction, this length
    double pose_perturbation_rad = 0.01;
    double point_perturbation_m = 0.1; // per point, Gaussian std per axis
};

struct BundleScene {
    BundleProblem problem;  // perturbed: what an adjuster gets
    std::vector<RigidMotion> true_poses;
    std::vector<Eigen::Vector3d> true_points;
    std::vector<std::uint8_t> outlier;  // per observation: 1 for the gross outliers
};

inline Eigen::Vector3d bundle_random_unit(Rng& rng) {
    Eigen::Vector3d v(rng.normal(), rng.normal(), rng.normal());
    return v.normalized();
}

inline BundleScene make_bundle_scene(Rng& rng, const BundleSceneOptions& o) {
    BundleScene s;
    BundleProblem& p = s.problem;
    p.camera = {718.856, 718.856, 607.1928, 185.2157, 0.5372, 1241, 376};
    const StereoCamera& cam = p.camera;
    // T_{camera<-world} of a camera at z = k * spacing, yawing slowly (a gentle curve).
    for (std::size_t k = 0; k < o.keyframes; ++k) {
        const double yaw = 0.01 * static_cast<double>(k);
        const RigidMotion camera_to_world{so3_exp(Eigen::Vector3d(0.0, yaw, 0.0)),
                                          Eigen::Vector3d(0.3 * yaw, 0.0, o.keyframe_spacing_m * static_cast<double>(k))};
        s.true_poses.push_back(camera_to_world.inverse());
    }
    const double street_end_m = o.keyframe_spacing_m * static_cast<double>(o.keyframes) + 45.0;
    auto inside = [&](const Eigen::Vector2d& q) {
        return q.x() >= 0 && q.x() <= cam.width_px - 1 && q.y() >= 0 && q.y() <= cam.height_px - 1;
    };
    while (s.true_points.size() < o.points) {
        Eigen::Vector3d x;
        const double pick = rng.uniform();
        const double z = rng.uniform(3.0, street_end_m);
        if (pick < 0.8) {  // facades 7 m left or right, 1.6 m below to 6 m above the camera
            x = {(rng.uniform() < 0.5 ? -7.0 : 7.0) + rng.uniform(-0.5, 0.5), rng.uniform(-6.0, 1.6), z};
        } else {  // road, 1.65 m below the camera
            x = {rng.uniform(-6.0, 6.0), 1.65, z};
        }
        const bool mono_point = rng.uniform() < o.mono_point_fraction;
        const std::size_t first_observation = p.observations.size();
        const auto point_index = static_cast<std::uint32_t>(s.true_points.size());
        for (std::size_t k = 0; k < o.keyframes; ++k) {
            const Eigen::Vector3d y = s.true_poses[k] * x;
            if (!(y.z() > 1.0) || y.z() > 60.0) continue;
            const Eigen::Vector2d q = cam.project(y);
            if (!inside(q) || !(rng.uniform() < o.observe_probability)) continue;
            BundleObservation b;
            b.keyframe = static_cast<std::uint32_t>(k);
            b.point = point_index;
            b.octave = static_cast<int>(rng.uniform_index(static_cast<std::uint64_t>(o.max_octave) + 1));
            const double sigma = o.noise_px * std::pow(1.2, b.octave);
            b.u = q.x() + sigma * rng.normal();
            b.v = q.y() + sigma * rng.normal();
            const double right_u = q.x() - cam.bf() / y.z();
            if (!mono_point && y.z() <= o.stereo_max_depth_m && right_u >= 0.0) b.right_u = right_u + sigma * rng.normal();
            p.observations.push_back(b);
            s.outlier.push_back(0);
        }
        if (p.observations.size() - first_observation < 2) {  // a point needs two views
            p.observations.resize(first_observation);
            s.outlier.resize(first_observation);
            continue;
        }
        s.true_points.push_back(x);
    }
    for (std::size_t i = 0; i < p.observations.size(); ++i) {
        if (!(rng.uniform() < o.outlier_fraction)) continue;
        BundleObservation& b = p.observations[i];
        const Eigen::Vector2d q = cam.project(s.true_poses[b.keyframe] * s.true_points[b.point]);
        double u, v;
        do {
            u = rng.uniform(0.0, cam.width_px - 1.0);
            v = rng.uniform(0.0, cam.height_px - 1.0);
        } while (std::hypot(u - q.x(), v - q.y()) < 30.0);
        if (b.is_stereo()) b.right_u += u - b.u;
        b.u = u;
        b.v = v;
        s.outlier[i] = 1;
    }
    p.keyframe_poses = s.true_poses;
    p.keyframe_fixed.assign(o.keyframes, 0);
    for (std::size_t k = 0; k < o.fixed_keyframes && k < o.keyframes; ++k) p.keyframe_fixed[k] = 1;
    for (std::size_t k = 0; k < o.keyframes; ++k) {
        if (p.keyframe_fixed[k] != 0) continue;
        Twist delta;
        delta.head<3>() = o.pose_perturbation_m * bundle_random_unit(rng);
        delta.tail<3>() = o.pose_perturbation_rad * bundle_random_unit(rng);
        p.keyframe_poses[k] = left_perturbed(delta, p.keyframe_poses[k]);
    }
    p.points_world = s.true_points;
    for (Eigen::Vector3d& x : p.points_world)
        x += o.point_perturbation_m * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    return s;
}

// Largest translation (m) and rotation (rad) error of the adjusted poses against the truth.
struct PoseErrors {
    double translation_m = 0;
    double rotation_rad = 0;
};

inline PoseErrors pose_errors(const std::vector<RigidMotion>& estimate, const std::vector<RigidMotion>& truth) {
    PoseErrors e;
    for (std::size_t k = 0; k < truth.size(); ++k) {
        // Camera centres in the world and the relative rotation.
        const RigidMotion error = estimate[k] * truth[k].inverse();
        const Eigen::Vector3d centre_error = estimate[k].inverse().translation - truth[k].inverse().translation;
        e.translation_m = std::max(e.translation_m, centre_error.norm());
        e.rotation_rad = std::max(e.rotation_rad, error.rotation_angle_rad());
    }
    return e;
}

}  // namespace mlpslam::test
