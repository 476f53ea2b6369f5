#pragma once
/// @file camera.hpp
/// Rectified stereo pinhole camera: left intrinsics K, baseline b and bf = b * fx.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/limits.hpp>

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace mlpslam {

/// A rectified stereo pair: both images share K; the right camera sits `baseline_m` to the right.
struct StereoCamera {
    double fx = 0.0;  ///< focal length, pixels
    double fy = 0.0;  ///< focal length, pixels
    double cx = 0.0;  ///< principal point column, pixels
    double cy = 0.0;  ///< principal point row, pixels
    double baseline_m = 0.0;  ///< stereo baseline, metres (> 0)
    int width_px = 0;   ///< image width, 0 when unknown
    int height_px = 0;  ///< image height, 0 when unknown

    /// bf = baseline * fx, the numerator of z = bf / disparity (metre-pixels).
    [[nodiscard]] double bf() const noexcept { return baseline_m * fx; }

    /// The 3x3 intrinsic matrix K.
    [[nodiscard]] Eigen::Matrix3d k() const {
        Eigen::Matrix3d m;
        m << fx, 0, cx, 0, fy, cy, 0, 0, 1;
        return m;
    }

    /// Projects a camera-frame point to pixels; the caller checks z > 0.
    [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& x) const noexcept {
        return {fx * x.x() / x.z() + cx, fy * x.y() / x.z() + cy};
    }
    /// Back-projects pixel (u, v) at depth z: X = z K^-1 [u, v, 1]^T.
    [[nodiscard]] Eigen::Vector3d back_project(double u, double v, double depth_m) const noexcept {
        return {(u - cx) / fx * depth_m, (v - cy) / fy * depth_m, depth_m};
    }
    /// Depth from a left-right disparity in pixels (z = bf / d); 0 for d <= 0.
    [[nodiscard]] double depth_from_disparity(double disparity_px) const noexcept {
        return disparity_px > 0.0 ? bf() / disparity_px : 0.0;
    }

    /// True when the parameters describe a usable camera (finite, positive focal lengths and baseline).
    [[nodiscard]] bool is_valid() const noexcept {
        return std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy) &&
               std::isfinite(baseline_m) && fx > 0 && fy > 0 && baseline_m > 0;
    }

    /// Builds the camera from the rectified left and right 3x4 projection matrices (KITTI's P0/P1
    /// in odometry calib.txt, P_rect_00/P_rect_01 in raw calib_cam_to_cam.txt). The baseline is
    /// -P1(0,3) / P1(0,0) relative to the left camera's own offset P0(0,3).
    /// @throws InvalidArgument when the matrices are not a rectified stereo pair, or fx, fy, cx,
    /// cy or the baseline lie outside the plausible ranges of limits.hpp (the message gives the value).
    [[nodiscard]] static StereoCamera from_projection_matrices(const Eigen::Matrix<double, 3, 4>& p_left,
                                                               const Eigen::Matrix<double, 3, 4>& p_right,
                                                               int width_px = 0, int height_px = 0) {
        if (!p_left.allFinite() || !p_right.allFinite())
            throw InvalidArgument("stereo projection matrices hold a non-finite value");
        StereoCamera c;
        c.fx = p_left(0, 0);
        c.fy = p_left(1, 1);
        c.cx = p_left(0, 2);
        c.cy = p_left(1, 2);
        using detail::number_text;
        if (!(c.fx > 0) || !(c.fy > 0))
            throw InvalidArgument("stereo projection matrix has a non-positive focal length fx=" + number_text(c.fx) +
                                  " fy=" + number_text(c.fy));
        if (!(c.fx >= limits::kMinFocalPx && c.fx <= limits::kMaxFocalPx && c.fy >= limits::kMinFocalPx &&
              c.fy <= limits::kMaxFocalPx))
            throw InvalidArgument("implausible focal length fx=" + number_text(c.fx) + " fy=" + number_text(c.fy) +
                                  " px (limits: " + number_text(limits::kMinFocalPx) + " to " +
                                  number_text(limits::kMaxFocalPx) + " px)");
        if (!(std::abs(c.cx) <= limits::kMaxFocalPx && std::abs(c.cy) <= limits::kMaxFocalPx))
            throw InvalidArgument("implausible principal point cx=" + number_text(c.cx) + " cy=" + number_text(c.cy) +
                                  " px (limit: |c| <= " + number_text(limits::kMaxFocalPx) + " px)");
        if (std::abs(p_right(0, 0) - c.fx) > 1e-6 * c.fx || std::abs(p_right(0, 2) - c.cx) > 1e-3)
            throw InvalidArgument("left and right projection matrices differ in intrinsics: not a rectified pair");
        c.baseline_m = (p_left(0, 3) - p_right(0, 3)) / c.fx;
        if (!(c.baseline_m > 0))
            throw InvalidArgument("stereo baseline from the projection matrices is not positive: " +
                                  number_text(c.baseline_m) + " m");
        if (!(c.baseline_m >= limits::kMinBaselineM && c.baseline_m <= limits::kMaxBaselineM))
            throw InvalidArgument("implausible stereo baseline " + number_text(c.baseline_m) + " m (limits: " +
                                  number_text(limits::kMinBaselineM) + " to " + number_text(limits::kMaxBaselineM) +
                                  " m)");
        c.width_px = width_px;
        c.height_px = height_px;
        return c;
    }
};

}  // namespace mlpslam
