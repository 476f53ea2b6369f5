#pragma once
/// @file detection/box_kalman.hpp
/// SORT's constant-velocity Kalman filter on an image box: state [cx, cy, s, r, vcx, vcy, vs]
/// (centre in pixels, area s in pixels^2, aspect r = width / height, and the velocities of the
/// first three per frame), measurement [cx, cy, s, r].

#include <mlpslam/error.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <string>

namespace mlpslam {

/// Noise of BoxKalmanFilter. Centre terms are in pixels; area and aspect terms are relative
/// (a standard deviation of 0.07 on the area means 7 % of the current area), so one setting
/// serves a 20-pixel cyclist and a 300-pixel car.
/// @note Bewley et al. 2016 (SORT) use fixed unitless covariances tuned on MOT pedestrians at
/// 30 Hz; on KITTI's boxes (10 Hz, areas from 10^2 to 10^5 px^2) a fixed area variance is either
/// far too tight for large boxes or too loose for small ones, hence the relative terms.
/// The measurement defaults match DetectorNoiseConfig's defaults (5 px centre, 5 % on width and
/// height, so about 7 % on area and aspect); the process defaults allow the image motion of
/// KITTI's road users and of the ego car turning (a few px/frame of change in velocity at 10 Hz).
struct BoxKalmanConfig {
    double measurement_sd_centre_px = 5.0;     ///< sd of a measured centre coordinate
    double measurement_sd_area_rel = 0.07;     ///< relative sd of a measured area
    double measurement_sd_aspect_rel = 0.07;   ///< relative sd of a measured aspect
    double process_sd_centre_px = 2.0;         ///< per frame, on the centre
    double process_sd_velocity_px = 5.0;       ///< per frame, on the centre velocity (px/frame)
    double process_sd_area_rel = 0.02;         ///< per frame, relative, on the area
    double process_sd_area_velocity_rel = 0.05;///< per frame, relative, on the area velocity
    double process_sd_aspect_rel = 0.03;       ///< per frame, relative, on the aspect
    double initial_sd_velocity_px = 20.0;      ///< sd of a new track's centre velocity (px/frame)
    double initial_sd_area_velocity_rel = 0.3; ///< sd of a new track's area velocity (relative per frame)

    /// @throws InvalidArgument naming the first field that is not finite and positive.
    void validate() const {
        auto require = [](double v, const char* name) {
            if (!(std::isfinite(v) && v > 0.0))
                throw InvalidArgument(std::string("BoxKalmanConfig: ") + name + " must be finite and > 0");
        };
        require(measurement_sd_centre_px, "measurement_sd_centre_px");
        require(measurement_sd_area_rel, "measurement_sd_area_rel");
        require(measurement_sd_aspect_rel, "measurement_sd_aspect_rel");
        require(process_sd_centre_px, "process_sd_centre_px");
        require(process_sd_velocity_px, "process_sd_velocity_px");
        require(process_sd_area_rel, "process_sd_area_rel");
        require(process_sd_area_velocity_rel, "process_sd_area_velocity_rel");
        require(process_sd_aspect_rel, "process_sd_aspect_rel");
        require(initial_sd_velocity_px, "initial_sd_velocity_px");
        require(initial_sd_area_velocity_rel, "initial_sd_area_velocity_rel");
    }
};

/// Box -> measurement [cx, cy, s, r]; the box must be valid.
[[nodiscard]] inline Eigen::Vector4d box_to_measurement(const BoundingBox& b) noexcept {
    const double w = b.width(), h = b.height();
    return {b.x_min + 0.5 * w, b.y_min + 0.5 * h, w * h, w / h};
}

/// Measurement [cx, cy, s, r] -> box; an area or aspect <= 0 gives an invalid (empty) box.
[[nodiscard]] inline BoundingBox measurement_to_box(const Eigen::Vector4d& z) noexcept {
    if (!(z[2] > 0.0 && z[3] > 0.0)) return {static_cast<float>(z[0]), static_cast<float>(z[1]), static_cast<float>(z[0]),
                                             static_cast<float>(z[1])};
    const double w = std::sqrt(z[2] * z[3]), h = z[2] / w;
    return {static_cast<float>(z[0] - 0.5 * w), static_cast<float>(z[1] - 0.5 * h), static_cast<float>(z[0] + 0.5 * w),
            static_cast<float>(z[1] + 0.5 * h)};
}

/// One track's Kalman filter (SORT's KalmanBoxTracker without the bookkeeping).
/// @note Bewley, Ge, Ott, Ramos, Upcroft, "Simple Online and Realtime Tracking", ICIP 2016,
/// section 3.2: constant-velocity model, aspect constant, area velocity stopped at zero area.
class BoxKalmanFilter {
public:
    using State = Eigen::Matrix<double, 7, 1>;
    using Covariance = Eigen::Matrix<double, 7, 7>;

    /// Starts at `box` (valid) with zero velocity.
    BoxKalmanFilter(const BoundingBox& box, const BoxKalmanConfig& config) : config_(config) {
        const Eigen::Vector4d z = box_to_measurement(box);
        x_.setZero();
        x_.head<4>() = z;
        P_.setZero();
        P_.topLeftCorner<4, 4>() = measurement_noise(z);
        const double v = config.initial_sd_velocity_px, va = config.initial_sd_area_velocity_rel * z[2];
        P_(4, 4) = v * v, P_(5, 5) = v * v, P_(6, 6) = va * va;
    }

    /// Advances one frame: x = F x, P = F P F^T + Q. An area that would become <= 0 keeps its
    /// value (its velocity is zeroed first, as SORT does).
    void predict() noexcept {
        if (x_[2] + x_[6] <= 0.0) x_[6] = 0.0;
        const Covariance q = process_noise();
        x_[0] += x_[4], x_[1] += x_[5], x_[2] += x_[6];
        Covariance f = Covariance::Identity();
        f(0, 4) = f(1, 5) = f(2, 6) = 1.0;
        P_ = f * P_ * f.transpose() + q;
    }

    /// Corrects with a measured box (valid).
    void update(const BoundingBox& box) noexcept {
        const Eigen::Vector4d z = box_to_measurement(box);
        const Eigen::Matrix4d s = P_.topLeftCorner<4, 4>() + measurement_noise(z);
        const Eigen::Matrix<double, 7, 4> k = P_.leftCols<4>() * s.inverse();  // P H^T S^-1, H = [I 0]
        x_ += k * (z - x_.head<4>());
        const Covariance p = P_ - k * P_.topRows<4>();
        P_ = 0.5 * (p + p.transpose());
        x_[2] = std::max(x_[2], 1e-6 * z[2]);
        x_[3] = std::max(x_[3], 1e-6 * z[3]);
    }

    /// The current estimate as a box.
    [[nodiscard]] BoundingBox box() const noexcept { return measurement_to_box(x_.head<4>()); }
    [[nodiscard]] const State& state() const noexcept { return x_; }
    [[nodiscard]] const Covariance& covariance() const noexcept { return P_; }

private:
    // Diagonal R at a measurement z: centre in px^2, area and aspect relative to z.
    [[nodiscard]] Eigen::Matrix4d measurement_noise(const Eigen::Vector4d& z) const noexcept {
        const double c = config_.measurement_sd_centre_px, a = config_.measurement_sd_area_rel * z[2],
                     r = config_.measurement_sd_aspect_rel * z[3];
        return Eigen::Vector4d(c * c, c * c, a * a, r * r).asDiagonal();
    }
    // Diagonal Q at the current state.
    [[nodiscard]] Covariance process_noise() const noexcept {
        const double c = config_.process_sd_centre_px, v = config_.process_sd_velocity_px,
                     a = config_.process_sd_area_rel * x_[2], av = config_.process_sd_area_velocity_rel * x_[2],
                     r = config_.process_sd_aspect_rel * x_[3];
        State d;
        d << c * c, c * c, a * a, r * r, v * v, v * v, av * av;
        return d.asDiagonal();
    }

    BoxKalmanConfig config_;
    State x_;
    Covariance P_;
};

}  // namespace mlpslam
