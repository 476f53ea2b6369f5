#pragma once
/// @file sim/motion.hpp
/// How things move in the simulated street: object trajectories (along the road, across it, or
/// standing) evaluated in closed form at any time, and the ego vehicle's speed profile (cruise,
/// stops at given road positions, small pitch and roll) integrated once at 100 Hz.

#include <mlpslam/geometry.hpp>
#include <mlpslam/sim/scene.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace mlpslam::sim {

/// A rigid object's motion: it travels `speed_mps` between `start_s` and `start_s + duration_s`
/// and stands still before and after; or, with a `profile`, it travels the profile's distance
/// (stop-and-go traffic that follows the ego's speed).
struct Trajectory {
    enum class Kind : std::uint8_t {
        AlongRoad,  ///< at lateral offset `lateral_m`, arc length s0 + direction * distance
        Across,     ///< along the road normal at arc length s0, offset `lateral_m` along the road, u0 + direction * distance
    };
    Kind kind = Kind::AlongRoad;
    double s0_m = 0;         ///< arc length (along) or crossing position (across)
    double lateral_m = 0;    ///< lateral offset (along) or offset along the road (across)
    double u0_m = 0;         ///< start position along the normal (across)
    double direction = 1;    ///< +1 or -1
    double speed_mps = 0;
    double start_s = 0;      ///< time the object starts moving
    double duration_s = 1e12;  ///< how long it moves
    /// Distance travelled at the times 0, kProfileStepS, 2 kProfileStepS, ... (non-decreasing;
    /// linear in between, constant after the last); when set it replaces speed, start and duration.
    std::shared_ptr<const std::vector<double>> profile;
    static constexpr double kProfileStepS = 0.1;
    /// Slowest profile speed that counts as moving, m/s (a creeping queue moves, a parked car does not).
    static constexpr double kProfileMovingMps = 0.05;

    /// Distance travelled at time t.
    [[nodiscard]] double distance_m(double t) const noexcept {
        if (profile && !profile->empty()) {
            const auto& p = *profile;
            const double f = std::max(0.0, t) / kProfileStepS;
            const auto i = static_cast<std::size_t>(f);
            if (i + 1 >= p.size()) return p.back();
            return p[i] + (f - static_cast<double>(i)) * (p[i + 1] - p[i]);
        }
        return speed_mps * std::clamp(t - start_s, 0.0, duration_s);
    }
    /// True when the object moves at time t.
    [[nodiscard]] bool moving_at(double t) const noexcept {
        if (profile && !profile->empty()) {
            const double h = 0.5 * kProfileStepS;
            return distance_m(t + h) - distance_m(t - h) > kProfileMovingMps * (t - h < 0 ? t + h : 2 * h);
        }
        return speed_mps > 0 && t >= start_s && t < start_s + duration_s;
    }
    /// T_{world<-object} at time t (object x forward, z up, origin at the bottom-face centre).
    [[nodiscard]] RigidMotion world_from_object(const Centreline& road, double t) const {
        double heading = 0;
        Eigen::Vector3d p;
        if (kind == Kind::AlongRoad) {
            const double s = s0_m + direction * distance_m(t);
            p = road.point(s, lateral_m);
            heading = road.heading(s) + (direction < 0 ? std::numbers::pi : 0.0);
        } else {
            const double u = u0_m + direction * distance_m(t);
            p = road.point(s0_m + lateral_m, u);
            heading = road.heading(s0_m + lateral_m) + direction * 0.5 * std::numbers::pi;
        }
        return {Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix(), p};
    }
};

/// One simulated object: its model, its motion and its track id.
struct SceneObject {
    int track_id = 0;
    ObjectModel model;
    Trajectory trajectory;
};

/// The ego vehicle's state at one frame.
struct EgoState {
    double s_m = 0, speed_mps = 0, accel_mps2 = 0;
};

/// Settings of the ego motion.
struct EgoConfig {
    double cruise_mps = 10.0;
    double lateral_m = -1.6;     ///< lane centre (negative: right of the road's centre line)
    double accel_mps2 = 1.5;     ///< pulling away
    double comfort_decel_mps2 = 1.8;  ///< braking starts when v^2 / 2D reaches this
    double wait_s = 4.0;         ///< standing time at each stop
    std::vector<double> stops_m; ///< arc lengths where the ego stops, increasing
};

/// Integrates the ego speed profile at 100 Hz and returns the state at every frame (10 Hz).
[[nodiscard]] inline std::vector<EgoState> integrate_ego(const EgoConfig& c, std::size_t frames, double s_start_m) {
    std::vector<EgoState> out;
    out.reserve(frames);
    double s = s_start_m, v = c.cruise_mps, wait_until = -1.0, a = 0.0;
    std::size_t next_stop = 0;
    while (next_stop < c.stops_m.size() && c.stops_m[next_stop] < s + 0.5 * v * v / c.comfort_decel_mps2 + 1.0) ++next_stop;
    constexpr int kSub = 10;
    constexpr double dt = 0.1 / kSub;
    for (std::size_t f = 0; f < frames; ++f) {
        out.push_back({s, v, a});
        for (int k = 0; k < kSub; ++k) {
            const double t = (static_cast<double>(f) * kSub + k) * dt;
            if (wait_until >= 0) {
                a = 0, v = 0;
                if (t >= wait_until) wait_until = -1.0, ++next_stop;
                continue;
            }
            a = v < c.cruise_mps ? std::min(c.accel_mps2, (c.cruise_mps - v) / dt) : 0.0;
            if (next_stop < c.stops_m.size()) {
                const double d = c.stops_m[next_stop] - s;
                if (d <= 0.02 || (v < 0.05 && d < 0.3)) {
                    wait_until = t + c.wait_s, v = 0, a = 0;
                    continue;
                }
                if (v * v / (2 * d) >= c.comfort_decel_mps2) a = -v * v / (2 * d);
            }
            v = std::max(0.0, v + a * dt);
            s += v * dt;
        }
    }
    return out;
}

/// T_{world<-left camera} of the ego at `state` and time t: the camera 1.65 m above the road on
/// the lane centre (with a slow sway), heading along the road, pitched by braking and a slow
/// oscillation, rolled slightly. Camera axes: x right, y down, z forward.
[[nodiscard]] inline RigidMotion ego_camera_pose(const Centreline& road, const EgoConfig& c, const EgoState& state,
                                                 double t, double phase) {
    constexpr double kSwayM = 0.12, kSwayPeriodM = 70.0, kTwoPi = 2.0 * std::numbers::pi;
    const double sway = kSwayM * std::sin(kTwoPi * state.s_m / kSwayPeriodM + phase);
    const double sway_slope = kSwayM * kTwoPi / kSwayPeriodM * std::cos(kTwoPi * state.s_m / kSwayPeriodM + phase);
    const Eigen::Vector3d p = road.point(state.s_m, c.lateral_m + sway);
    const double heading = road.heading(state.s_m) + std::atan(sway_slope);
    const double pitch = -0.004 * state.accel_mps2 + 0.006 * std::sin(kTwoPi * t / 3.1 + phase);
    const double roll = 0.005 * std::sin(kTwoPi * t / 4.3 + 2.0 * phase);
    const Eigen::Matrix3d world_from_vehicle = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                                   .toRotationMatrix();
    Eigen::Matrix3d vehicle_from_camera;
    vehicle_from_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    return {world_from_vehicle * vehicle_from_camera, p + world_from_vehicle * Eigen::Vector3d(0, 0, 1.65)};
}

}  // namespace mlpslam::sim
