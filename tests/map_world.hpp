#pragma once
// A synthetic static street for the local-map tests: points with one descriptor each, seen by a
// stereo camera driving forward with a slow turn, as MapFrames with exact keypoints.

#include <mlpslam/map.hpp>
#include <mlpslam/random.hpp>

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace mlpslam::test {

inline const StereoCamera kCamera{700.0, 700.0, 600.0, 180.0, 0.54};
constexpr int kWidth = 1200;
constexpr int kHeight = 370;

inline OrbDescriptor random_descriptor(Rng& rng) {
    OrbDescriptor d{};
    for (auto& b : d) b = static_cast<std::uint8_t>(rng.uniform_index(256));
    return d;
}

/// A static world of points with one descriptor each, seen by a camera driving forward.
struct SyntheticWorld {
    std::vector<Eigen::Vector3d> points;
    std::vector<OrbDescriptor> descriptors;

    explicit SyntheticWorld(std::size_t n, std::uint64_t seed = 1, double min_depth_m = 4.0) {
        Rng rng(seed);
        for (std::size_t i = 0; i < n; ++i) {
            points.emplace_back(rng.uniform(-12.0, 12.0), rng.uniform(-3.0, 1.5), rng.uniform(min_depth_m, 60.0));
            descriptors.push_back(random_descriptor(rng));
        }
    }

    /// T_{camera<-world} of frame t: 0.8 m forward per frame, a slow turn.
    static RigidMotion pose(std::size_t t) {
        const double yaw = 0.004 * static_cast<double>(t);
        RigidMotion world_from_camera;
        world_from_camera.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
        world_from_camera.translation = Eigen::Vector3d(0.05 * static_cast<double>(t), 0.0, 0.8 * static_cast<double>(t));
        return world_from_camera.inverse();
    }

    /// The frame seen from `pose`: one stereo keypoint per visible point; `source` receives the
    /// point index of each keypoint.
    MapFrame frame(std::size_t index, const RigidMotion& camera_from_world, std::vector<std::size_t>& source) const {
        MapFrame f;
        f.index = index;
        f.width = kWidth;
        f.height = kHeight;
        source.clear();
        for (std::size_t i = 0; i < points.size(); ++i) {
            const Eigen::Vector3d x = camera_from_world * points[i];
            if (x.z() < 1.0) continue;
            const Eigen::Vector2d uv = kCamera.project(x);
            if (uv.x() < 0 || uv.y() < 0 || uv.x() >= kWidth || uv.y() >= kHeight) continue;
            MapKeypoint k;
            k.u = static_cast<float>(uv.x());
            k.v = static_cast<float>(uv.y());
            k.depth_m = static_cast<float>(x.z());
            k.right_u = static_cast<float>(uv.x() - kCamera.bf() / x.z());
            k.descriptor = descriptors[i];
            f.keypoints.push_back(k);
            source.push_back(i);
        }
        f.reset_matches();
        return f;
    }
};

/// Frame-to-frame pairs by source point.
inline std::vector<std::pair<int, int>> pairs_of(const std::vector<std::size_t>& previous, const std::vector<std::size_t>& current) {
    std::vector<std::pair<int, int>> out;
    for (std::size_t i = 0; i < previous.size(); ++i)
        for (std::size_t j = 0; j < current.size(); ++j)
            if (previous[i] == current[j]) out.emplace_back(static_cast<int>(i), static_cast<int>(j));
    return out;
}

/// `f` with every disparity beyond `close_m` read `bias_px` short (right column and depth
/// moved together), as single-pair disparities of far points read on the shared drive.
inline MapFrame with_far_disparity_bias(MapFrame f, double close_m, double bias_px) {
    for (MapKeypoint& k : f.keypoints) {
        if (!k.has_depth() || k.depth_m <= close_m) continue;
        const double disparity = kCamera.bf() / k.depth_m - bias_px;
        k.right_u = static_cast<float>(k.u - disparity);
        k.depth_m = static_cast<float>(kCamera.bf() / disparity);
    }
    return f;
}

}  // namespace mlpslam::test
