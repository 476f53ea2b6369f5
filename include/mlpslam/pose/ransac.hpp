#pragma once
/// @file pose/ransac.hpp
/// P3pRansac: a minimal-sample RANSAC initialiser of T_{t<-t-1} for when there is no prior, or the
/// prior leaves too few inliers. Samples are three used points (previous 3-D point from depth1,
/// current pixel as a ray: mono current points count), models come from Lambda Twist P3P
/// (pose/p3p.hpp), and a point is an inlier when its reprojection chi2 with the octave sigma is
/// below the optimiser's threshold (stereo with u_R, mono without).

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/pose/normal_equations.hpp>
#include <mlpslam/pose/p3p.hpp>
#include <mlpslam/pose/point_model.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// Settings of P3pRansac.
struct P3pRansacConfig {
    double confidence = 0.999;           ///< stop once an outlier-free sample was drawn with this probability
    std::size_t max_iterations = 300;    ///< cap on samples (each gives up to 4 models)
    std::size_t min_inliers = 10;        ///< a best model with fewer inliers is no consensus (ORB-SLAM2's PnPsolver: 10)
    double scale_factor = 1.2;           ///< octave sigma^2 = scale_factor^(2 * octave), as the optimiser
    double chi2_stereo = kChi2Stereo95;  ///< inlier threshold for stereo points (u, v, u_R)
    double chi2_mono = kChi2Mono95;      ///< inlier threshold for mono points (u, v)
    double min_moved_depth_m = 1e-3;     ///< a point moved closer than this (or behind) is an outlier
    std::uint64_t seed = 0;              ///< seed of the sampler's Rng

    /// @throws InvalidArgument naming the first bad setting.
    void validate() const {
        auto require = [](bool ok, const char* what) {
            if (!ok) throw InvalidArgument(std::string("P3pRansacConfig: ") + what);
        };
        require(confidence > 0.0 && confidence < 1.0, "confidence must be in (0, 1)");
        require(max_iterations >= 1, "max_iterations must be >= 1");
        require(min_inliers >= 3, "min_inliers must be >= 3");
        require(chi2_stereo > 0 && chi2_mono > 0, "chi2 thresholds must be positive");
        require(min_moved_depth_m >= 0 && std::isfinite(min_moved_depth_m), "min_moved_depth_m must be finite, >= 0");
    }
};

/// Outcome of one P3pRansac::run.
struct P3pRansacResult {
    bool ok = false;                 ///< a model with at least min_inliers inliers was found
    RigidMotion motion;              ///< the best model (identity when !ok)
    std::size_t inliers = 0;         ///< inliers of the best model
    std::size_t used_points = 0;     ///< points sampled from
    std::size_t iterations = 0;      ///< samples drawn
    std::size_t models = 0;          ///< P3P models scored
};

/// Seeded, adaptive P3P RANSAC. The iteration count follows the best inlier ratio w as
/// log(1 - confidence) / log(1 - w^3), capped by max_iterations. Scoring stops early once a model
/// cannot beat the best. Deterministic for a given seed and call sequence; allocation-free once warm.
class P3pRansac {
public:
    /// @throws InvalidArgument for an invalid configuration.
    explicit P3pRansac(P3pRansacConfig config = {})
        : config_(config), information_(config.scale_factor), rng_(config.seed) {
        config_.validate();
    }

    [[nodiscard]] const P3pRansacConfig& config() const noexcept { return config_; }
    /// Restarts the sampler's random stream.
    void reseed(std::uint64_t seed) noexcept { rng_ = Rng(seed); }

    /// Finds the motion with the most inliers among the points with use[i] != 0 (and usable).
    /// Fewer than 3 usable points, mismatched spans or an invalid camera give ok = false.
    P3pRansacResult run(const StereoCamera& camera, std::span<const Correspondence> points,
                        std::span<const std::uint8_t> use) {
        P3pRansacResult result;
        inlier_flags_.assign(points.size(), 0);
        if (use.size() != points.size() || !camera.is_valid()) return result;
        std::size_t n = 0;
        for (std::size_t i = 0; i < points.size(); ++i) n += use[i] != 0 && is_usable_for_pose(points[i]);
        result.used_points = n;
        if (n < 3) return result;
        points_.resize(n);
        bearings_.resize(n);
        source_index_.resize(n);
        best_active_.resize(n);
        std::size_t k = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const Correspondence& c = points[i];
            if (use[i] == 0 || !is_usable_for_pose(c)) continue;
            points_.set(k, camera, c, information_(c.octave), config_.chi2_stereo, config_.chi2_mono);
            bearings_[k] = Eigen::Vector3d((c.u2 - camera.cx) / camera.fx, (c.v2 - camera.cy) / camera.fy, 1.0);
            source_index_[k] = static_cast<std::uint32_t>(i);
            ++k;
        }

        std::size_t best = 0;
        std::size_t needed = config_.max_iterations;
        const double log_miss = std::log(1.0 - config_.confidence);
        std::array<RigidMotion, 4> models;
        for (std::size_t it = 0; it < needed; ++it) {
            ++result.iterations;
            std::array<std::size_t, 3> s{};
            s[0] = static_cast<std::size_t>(rng_.uniform_index(n));
            do s[1] = static_cast<std::size_t>(rng_.uniform_index(n)); while (s[1] == s[0]);
            do s[2] = static_cast<std::size_t>(rng_.uniform_index(n)); while (s[2] == s[0] || s[2] == s[1]);
            const std::array<Eigen::Vector3d, 3> xs{point(s[0]), point(s[1]), point(s[2])};
            const std::array<Eigen::Vector3d, 3> ys{bearings_[s[0]], bearings_[s[1]], bearings_[s[2]]};
            const int model_count = solve_p3p_lambda_twist(xs, ys, models);
            for (int m = 0; m < model_count; ++m) {
                ++result.models;
                const std::size_t inliers = score(camera, models[m], best);
                if (inliers <= best) continue;
                best = inliers;
                result.motion = models[m];
                mark(camera, models[m]);
                const double w = static_cast<double>(best) / static_cast<double>(n);
                const double miss = 1.0 - w * w * w;
                const double adaptive = miss <= 0.0 ? 1.0 : std::ceil(log_miss / std::log(miss));
                needed = std::min<std::size_t>(config_.max_iterations,
                                               adaptive < 1.0 ? 1 : static_cast<std::size_t>(std::min(adaptive, 1e9)));
            }
        }
        result.inliers = best;
        result.ok = best >= config_.min_inliers;
        if (!result.ok) {
            result.motion = RigidMotion::identity();
            return result;
        }
        for (std::size_t j = 0; j < n; ++j)
            if (best_active_[j] != 0) inlier_flags_[source_index_[j]] = 1;
        return result;
    }

    /// Inlier flag of every input point under the best model of the last run (all 0 when !ok).
    [[nodiscard]] std::span<const std::uint8_t> inliers() const noexcept { return inlier_flags_; }

private:
    [[nodiscard]] Eigen::Vector3d point(std::size_t j) const noexcept {
        return {points_.x[j], points_.y[j], points_.z[j]};
    }
    [[nodiscard]] bool is_inlier(const StereoCamera& camera, const RigidMotion& motion, std::size_t j) const noexcept {
        const Eigen::Vector3d y = motion * point(j);
        if (!(y.z() > config_.min_moved_depth_m)) return false;
        const double iz = 1.0 / y.z();
        const double u = camera.fx * y.x() * iz + camera.cx;
        const double eu = u - points_.u[j];
        const double ev = camera.fy * y.y() * iz + camera.cy - points_.v[j];
        const double er = (u - camera.bf() * iz - points_.u_right[j]) * points_.stereo[j];
        return points_.information[j] * (eu * eu + ev * ev + er * er) <= points_.chi2_threshold[j];
    }
    // Inliers of `motion`, or any number <= best once it cannot beat `best`.
    [[nodiscard]] std::size_t score(const StereoCamera& camera, const RigidMotion& motion,
                                    std::size_t best) const noexcept {
        const std::size_t n = points_.count;
        const std::size_t max_outliers = n - best;
        std::size_t inliers = 0, outliers = 0;
        for (std::size_t j = 0; j < n; ++j) {
            if (is_inlier(camera, motion, j)) {
                ++inliers;
            } else if (++outliers >= max_outliers) {
                return 0;
            }
        }
        return inliers;
    }
    void mark(const StereoCamera& camera, const RigidMotion& motion) noexcept {
        for (std::size_t j = 0; j < points_.count; ++j) best_active_[j] = is_inlier(camera, motion, j) ? 1 : 0;
    }

    P3pRansacConfig config_;
    OctaveInformation information_;
    Rng rng_;
    detail::PosePoints points_;
    std::vector<Eigen::Vector3d> bearings_;
    std::vector<std::uint32_t> source_index_;
    std::vector<std::uint8_t> best_active_;
    std::vector<std::uint8_t> inlier_flags_;
};

}  // namespace mlpslam
