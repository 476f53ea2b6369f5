#pragma once
/// @file map/far_stereo_check.hpp
/// FarStereoCheck: decides, per run and from the map itself, whether the far stereo disparities
/// can be trusted as stereo observations. After each local BA it triangulates the window's far
/// points from their left-image rays alone (the keyframe poses BA adjusted, no stereo column), and
/// compares the disparity that depth predicts in each keyframe with the stereo matcher's. The median
/// difference over hundreds of points is the far disparities' bias in this window; when the median
/// of the last few windows is within a tolerance the far keypoints become stereo observations again
/// (LocalMap::set_far_stereo_trusted), when it leaves a wider one they go back to mono. The tracker
/// runs it after every local BA it writes back; a map without local BA (NoBundleAdjustment) keeps
/// far keypoints mono. Eigen only.
/// @note docs/local_map.md "Far points"; the measurement it automates:
/// examples/far_disparity_check.cpp (there with the ground-truth motion).

#include <mlpslam/error.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/types.hpp>
#include <mlpslam/statistics.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

namespace mlpslam {

/// Settings of FarStereoCheck.
struct FarStereoCheckConfig {
    static constexpr std::size_t kMaxWindows = 32;
    /// Run the check. Off: LocalMapConfig::far_observations_mono alone decides (far points stay
    /// mono for the whole run). The check only matters while far_observations_mono is on.
    bool enabled = true;
    /// A point is measured when at least this many keyframes see it ...
    std::size_t min_views = 3;
    /// ... the rays of its oldest and newest view meet at this angle or more (a 40 m point needs
    /// 4.2 m of baseline for 6 degrees). Points of little parallax blur the measured bias: at 3
    /// degrees the shared drive (start frame 2) reads 0.29 px and the simulated junction (seed 1)
    /// 0.15, at 6 degrees 0.40 and 0.09 ...
    double min_parallax_deg = 6.0;
    /// ... and its left-image reprojection error after triangulation is at most this (RMS over its
    /// views, pixels at level 0): points on movers and mismatches leave the measurement.
    double max_rms_px = 1.5;
    /// A BA window counts when at least this many of its far points qualify.
    std::size_t min_points = 50;
    /// The evidence: the median bias of the last `windows` counted windows since the decision last
    /// changed (one window alone is noisy: on the shared drive single windows read 0.15-0.46 px).
    std::size_t windows = 6;
    /// Mono -> stereo when that median is at most trust_px; stereo -> mono when it is above
    /// distrust_px. Once trusted the far stereo observations pull the poses towards themselves and
    /// the measured bias shrinks, so the way back needs less. Where they were set
    /// (docs/local_map.md): on the shared drive, whose far stereo makes the whole run 0.7 % long
    /// (ATE 0.20 m against 0.08 mono), the median of six windows never came under 0.19 px (mode
    /// mlp; 0.33 in none); on the simulator's streets, where far stereo lowers the median ATE, it
    /// mostly reads 0.05-0.15 px.
    double trust_px = 0.15;
    double distrust_px = 0.2;
    /// Gauss-Newton iterations of each point's triangulation.
    int iterations = 5;

    void validate() const {
        if (min_views < 2 || !(min_parallax_deg > 0.0 && min_parallax_deg < 90.0) || !(max_rms_px > 0.0) ||
            min_points < 1 || windows < 1 || windows > kMaxWindows || !(trust_px >= 0.0) || !(distrust_px >= trust_px) ||
            iterations < 1)
            throw InvalidArgument("FarStereoCheckConfig: min_views >= 2, min_parallax_deg in (0, 90), max_rms_px > 0, "
                                  "min_points >= 1, windows in [1, 32], 0 <= trust_px <= distrust_px, iterations >= 1");
    }
};

/// What one FarStereoCheck::measure saw.
struct FarStereoMeasurement {
    std::size_t points = 0;  ///< far points that qualified
    /// Median over them of (stereo disparity - disparity of the ray-triangulated depth), pixels,
    /// each point's value the mean over its far stereo views; NaN when none qualified.
    double bias_px = std::numeric_limits<double>::quiet_NaN();
    /// The same as a median relative depth error of the stereo depths (stereo / triangulated - 1).
    double relative_depth_error = std::numeric_limits<double>::quiet_NaN();
    /// The window counted as evidence (at least min_points points).
    bool counted = false;
    /// The evidence after it: the median bias of the last `windows` counted windows since the
    /// decision last changed; NaN until there are that many.
    double evidence_px = std::numeric_limits<double>::quiet_NaN();
};

/// The per-run decision on far stereo observations. Deterministic; its buffers grow to the
/// largest window and are reused.
class FarStereoCheck {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit FarStereoCheck(FarStereoCheckConfig config = {}) : config_(config) { config_.validate(); }

    [[nodiscard]] const FarStereoCheckConfig& config() const noexcept { return config_; }
    /// The current decision: far keypoints are trusted as stereo observations.
    [[nodiscard]] bool trusted() const noexcept { return trusted_; }
    /// The last measurement that had points (points = 0 before the first).
    [[nodiscard]] const FarStereoMeasurement& last() const noexcept { return last_; }
    /// Times the decision changed.
    [[nodiscard]] std::size_t switches() const noexcept { return switches_; }

    /// Measures the far points among `points` (the ids of a BA window just written back) and
    /// updates the decision. Returns this measurement (points = 0 when none qualified).
    FarStereoMeasurement measure(const LocalMap& map, std::span<const MapId> points) {
        FarStereoMeasurement m;
        if (!config_.enabled) return m;
        const StereoCamera& cam = map.camera();
        const double close = map.close_depth_m();
        const double min_cos = std::cos(config_.min_parallax_deg * std::numbers::pi / 180.0);
        disparity_error_.clear();
        relative_error_.clear();
        for (const MapId id : points) {
            const MapPoint& p = map.point(id);
            if (p.bad || p.observations.size() < config_.min_views) continue;
            bool far = false;
            for (const MapObservation& o : p.observations) {
                const MapKeypoint& k = map.keyframe(o.keyframe).keypoints[o.keypoint];
                far = far || (k.has_depth() && k.depth_m > close);
            }
            if (!far) continue;
            Eigen::Vector3d x = p.position_world;
            if (!triangulate(map, p, x)) continue;
            if (!wide_enough(map, p, x, min_cos)) continue;
            double sum_px = 0.0, sum_rel = 0.0;
            std::size_t n = 0;
            for (const MapObservation& o : p.observations) {
                const KeyFrame& kf = map.keyframe(o.keyframe);
                const MapKeypoint& k = kf.keypoints[o.keypoint];
                if (!k.has_depth() || k.depth_m <= close) continue;
                const double z = (kf.camera_from_world * x).z();
                const double predicted = cam.bf() / z;
                const double measured = static_cast<double>(k.u) - static_cast<double>(k.right_u);
                sum_px += measured - predicted;
                sum_rel += predicted / measured - 1.0;  // stereo depth / triangulated depth - 1
                ++n;
            }
            if (n == 0) continue;
            disparity_error_.push_back(sum_px / static_cast<double>(n));
            relative_error_.push_back(sum_rel / static_cast<double>(n));
        }
        m.points = disparity_error_.size();
        if (m.points == 0) return m;
        m.bias_px = median_in_place(std::span<double>(disparity_error_));
        m.relative_depth_error = median_in_place(std::span<double>(relative_error_));
        if (m.points >= config_.min_points) {
            m.counted = true;
            recent_[next_] = m.bias_px;
            next_ = (next_ + 1) % config_.windows;
            filled_ = std::min(filled_ + 1, config_.windows);
        }
        if (m.counted && filled_ == config_.windows) {
            evidence_.assign(recent_.begin(), recent_.begin() + static_cast<std::ptrdiff_t>(filled_));
            m.evidence_px = median_in_place(std::span<double>(evidence_));
            const double e = std::abs(m.evidence_px);
            if (trusted_ ? e > config_.distrust_px : e <= config_.trust_px) {
                trusted_ = !trusted_;
                ++switches_;
                filled_ = next_ = 0;  // the new state gathers its own evidence
            }
        }
        last_ = m;
        return m;
    }

private:
    // Gauss-Newton on the left-image reprojection errors of every view (information
    // 1 / scale^(2 octave)), from `x`. False when a view puts it behind the camera, the normal
    // equations are singular, or the RMS error stays above max_rms_px.
    bool triangulate(const LocalMap& map, const MapPoint& p, Eigen::Vector3d& x) const {
        const StereoCamera& cam = map.camera();
        const ScalePyramid& pyramid = map.config().pyramid;
        double sq = 0.0;
        for (int it = 0; it <= config_.iterations; ++it) {
            Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
            Eigen::Vector3d g = Eigen::Vector3d::Zero();
            sq = 0.0;
            for (const MapObservation& o : p.observations) {
                const KeyFrame& kf = map.keyframe(o.keyframe);
                const MapKeypoint& k = kf.keypoints[o.keypoint];
                const Eigen::Vector3d c = kf.camera_from_world * x;
                if (!(c.z() > 1e-3)) return false;
                const double iz = 1.0 / c.z();
                const Eigen::Vector2d r(cam.fx * c.x() * iz + cam.cx - k.u, cam.fy * c.y() * iz + cam.cy - k.v);
                sq += r.squaredNorm();
                if (it == config_.iterations) continue;
                Eigen::Matrix<double, 2, 3> j;
                j << cam.fx * iz, 0.0, -cam.fx * c.x() * iz * iz, 0.0, cam.fy * iz, -cam.fy * c.y() * iz * iz;
                const Eigen::Matrix<double, 2, 3> jw = j * kf.camera_from_world.rotation;
                const double w = 1.0 / (pyramid.scale(k.octave) * pyramid.scale(k.octave));
                h.noalias() += w * jw.transpose() * jw;
                g.noalias() += w * jw.transpose() * r;
            }
            if (it == config_.iterations) break;
            const Eigen::LDLT<Eigen::Matrix3d> ldlt(h);
            if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
            const Eigen::Vector3d step = ldlt.solve(-g);
            if (!step.allFinite()) return false;
            x += step;
        }
        return std::sqrt(sq / static_cast<double>(p.observations.size())) <= config_.max_rms_px;
    }

    // The rays from the oldest and the newest view meet at min_parallax_deg or more.
    static bool wide_enough(const LocalMap& map, const MapPoint& p, const Eigen::Vector3d& x, double min_cos) {
        MapId oldest = p.observations.front().keyframe, newest = oldest;
        for (const MapObservation& o : p.observations) {
            oldest = std::min(oldest, o.keyframe);
            newest = std::max(newest, o.keyframe);
        }
        const Eigen::Vector3d a = x - map.keyframe(oldest).center_world();
        const Eigen::Vector3d b = x - map.keyframe(newest).center_world();
        return a.dot(b) <= min_cos * a.norm() * b.norm();
    }

    FarStereoCheckConfig config_;
    bool trusted_ = false;
    std::array<double, FarStereoCheckConfig::kMaxWindows> recent_{};  ///< ring of counted windows' biases
    std::size_t next_ = 0, filled_ = 0;
    std::size_t switches_ = 0;
    FarStereoMeasurement last_;
    std::vector<double> disparity_error_, relative_error_, evidence_;
};

}  // namespace mlpslam
