#pragma once
/// @file map/point_geometry.hpp
/// What a map point carries for the projection search, recomputed from its observations: the
/// representative descriptor, the mean viewing direction, the scale-invariance distances, and
/// the pyramid level predicted at a distance; and the frustum test that uses them (the
/// projection search and point fusion). Eigen only.
/// @note ORB-SLAM2 MapPoint::ComputeDistinctiveDescriptors, UpdateNormalAndDepth, PredictScale,
/// Frame::isInFrustum.

#include <mlpslam/camera.hpp>
#include <mlpslam/hamming.hpp>
#include <mlpslam/map/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace mlpslam {

/// Scale pyramid of the keypoints the map holds (the frontend's).
struct ScalePyramid {
    double scale_factor = 1.2;
    int levels = 8;

    /// scale_factor^level.
    [[nodiscard]] double scale(int level) const noexcept { return std::pow(scale_factor, level); }
    /// The level a point with scale-invariance range [.., max_distance_m] is expected at when
    /// seen from `distance_m` (ORB-SLAM2's PredictScale), clamped to 0..levels-1.
    [[nodiscard]] int predict_level(double max_distance_m, double distance_m) const noexcept {
        if (!(distance_m > 0.0) || !(max_distance_m > 0.0)) return 0;
        const int level = static_cast<int>(std::ceil(std::log(max_distance_m / distance_m) / std::log(scale_factor)));
        return std::clamp(level, 0, levels - 1);
    }
};

/// Reusable scratch for representative_descriptor.
struct DescriptorScratch {
    std::vector<const OrbDescriptor*> descriptors;
    std::vector<int> distances;  // n x n
    std::vector<int> row;
};

/// The descriptor among `candidates` whose median Hamming distance to the others is least
/// (ties: the first); `candidates` must not be empty.
/// @note ORB-SLAM2 MapPoint::ComputeDistinctiveDescriptors.
[[nodiscard]] inline const OrbDescriptor& representative_descriptor(std::span<const OrbDescriptor* const> candidates,
                                                                    DescriptorScratch& scratch) {
    const std::size_t n = candidates.size();
    if (n <= 2) return *candidates[0];
    scratch.distances.assign(n * n, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const int d = detail::hamming256(candidates[i]->data(), candidates[j]->data());
            scratch.distances[i * n + j] = scratch.distances[j * n + i] = d;
        }
    std::size_t best = 0;
    int best_median = 1 << 30;
    scratch.row.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        std::copy_n(scratch.distances.begin() + static_cast<std::ptrdiff_t>(i * n), n, scratch.row.begin());
        std::sort(scratch.row.begin(), scratch.row.end());
        const int median = scratch.row[(n - 1) / 2];
        if (median < best_median) best_median = median, best = i;
    }
    return *candidates[best];
}

/// Recomputes `point`'s descriptor, mean viewing direction and distance range from its
/// observations in `keyframes` (indexed by id). The reference for the distances is the first
/// observation's keyframe. No-op for a point without observations.
inline void update_point_geometry(MapPoint& point, std::span<const KeyFrame> keyframes, const ScalePyramid& pyramid,
                                  DescriptorScratch& scratch) {
    if (point.observations.empty()) return;
    scratch.descriptors.clear();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (const MapObservation& o : point.observations) {
        const KeyFrame& kf = keyframes[o.keyframe];
        scratch.descriptors.push_back(&kf.keypoints[o.keypoint].descriptor);
        const Eigen::Vector3d ray = point.position_world - kf.center_world();
        const double norm = ray.norm();
        if (norm > 0.0) normal += ray / norm;
    }
    point.descriptor = representative_descriptor(scratch.descriptors, scratch);
    if (normal.norm() > 0.0) point.normal = normal.normalized();
    const MapObservation& ref = point.observations.front();
    const KeyFrame& kf = keyframes[ref.keyframe];
    const double distance = (point.position_world - kf.center_world()).norm();
    const int level = kf.keypoints[ref.keypoint].octave;
    point.max_distance_m = distance * pyramid.scale(level);
    point.min_distance_m = point.max_distance_m / pyramid.scale(pyramid.levels - 1);
}

/// A map point as a camera sees it (point_in_view).
struct PointInView {
    double u = 0.0, v = 0.0;  ///< left-image pixel
    double right_u = 0.0;     ///< right-image column it would have
    double distance_m = 0.0;  ///< from the camera centre
    double view_cos = 0.0;    ///< cosine of the angle to the point's mean viewing direction
    int level = 0;            ///< pyramid level predicted at that distance
};

/// The frustum test (ORB-SLAM2's isInFrustum): true, with `out` filled, when `point` lies in
/// front of the camera T_{camera<-world} `pose` (centre `center`), projects into the width x
/// height image, its distance lies within [(1 - distance_margin) min, (1 + distance_margin) max]
/// of its scale-invariance range, and the viewing angle's cosine to its mean direction is at
/// least `min_view_cos`.
[[nodiscard]] inline bool point_in_view(const MapPoint& point, const RigidMotion& pose, const Eigen::Vector3d& center,
                                        const StereoCamera& cam, const ScalePyramid& pyramid, int width, int height,
                                        double min_view_cos, double distance_margin, PointInView& out) noexcept {
    const Eigen::Vector3d xc = pose * point.position_world;
    if (!(xc.z() > 0.0)) return false;
    const double u = cam.fx * xc.x() / xc.z() + cam.cx;
    const double v = cam.fy * xc.y() / xc.z() + cam.cy;
    if (!(u >= 0.0 && v >= 0.0 && u < width && v < height)) return false;
    const Eigen::Vector3d ray = point.position_world - center;
    const double distance = ray.norm();
    if (distance < (1.0 - distance_margin) * point.min_distance_m || distance > (1.0 + distance_margin) * point.max_distance_m)
        return false;
    const double view_cos = ray.dot(point.normal) / distance;
    if (view_cos < min_view_cos) return false;
    out.u = u;
    out.v = v;
    out.right_u = u - cam.bf() / xc.z();
    out.distance_m = distance;
    out.view_cos = view_cos;
    out.level = pyramid.predict_level(point.max_distance_m, distance);
    return true;
}

}  // namespace mlpslam
