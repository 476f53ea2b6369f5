#pragma once
/// @file stages/error_features.hpp
/// ErrorFeatureGenerator: the intensity, epipolar and reprojection errors of each correspondence.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/types.hpp>

#include <cmath>
#include <span>
#include <string>

namespace mlpslam {

/// Which way e_Re reprojects.
enum class ReprojectionDirection : std::uint8_t {
    /// X = z1 K^-1 p moved by T into frame t and compared with q (uses the previous depth z1;
    /// the direction the shipped datasets and models use).
    PreviousToCurrent,
    /// The paper's direction: q back-projected with the current stereo depth z2 = bf / (u2 - right_u2),
    /// moved by T^-1 into frame t-1 and compared with p; kNoDepth when the point has no right u.
    CurrentToPrevious,
};

/// Settings of ErrorFeatureGenerator.
struct ErrorFeatureConfig {
    int patch_radius = 1;  ///< e_I patch half-size r: (2r+1)^2 samples; 0 is the paper's single pixel
    ReprojectionDirection direction = ReprojectionDirection::PreviousToCurrent;
    /// Below this translation norm (metres) the epipolar geometry is undefined: e_D = 0 and kEpipolarUndefined.
    double min_translation_m = 1e-6;
    /// e_Re given to a point that lands behind the camera (kBehindCamera), and the largest e_Re reported.
    float max_reprojection_px2 = 1e8f;
};

/// Computes v = (e_I, e_D, e_Re) for a batch of correspondences given the relative motion
/// T = T_{t<-t-1} (the coarse pose at run time, ground truth when a dataset is built).
///
/// - e_I: mean over the (2r+1)^2 patch offsets o of (I_{t-1}(p + o) - I_t(q + o))^2, bilinear,
///   samples outside the image clamped to the border (kIntensityAtBorder);
/// - e_D = |q^T l| / sqrt(a^2 + b^2), l = F p = (a, b, c), F = K^-T [t]x R K^-1 (DS-SLAM's form);
/// - e_Re = ||pi(R X + t) - q||^2, X = z1 K^-1 p (or the other direction, see ReprojectionDirection).
///
/// Every output is finite; ErrorFeature::flags says which errors are not meaningful.
/// @note The paper's Eq. (3) (e_I), Eq. (4) (e_D) and Eq. (5) (e_Re, which the paper writes from
/// frame t to t-1); docs/inputs.md.
class ErrorFeatureGenerator {
public:
    /// @throws InvalidArgument for a patch radius outside 0..16 or a non-finite or negative threshold.
    explicit ErrorFeatureGenerator(ErrorFeatureConfig config = {}) : config_(config) {
        if (config_.patch_radius < 0 || config_.patch_radius > 16)
            throw InvalidArgument("ErrorFeatureConfig::patch_radius must be in 0..16, got " +
                                  std::to_string(config_.patch_radius));
        if (!(config_.min_translation_m >= 0.0) || !std::isfinite(config_.min_translation_m))
            throw InvalidArgument("ErrorFeatureConfig::min_translation_m must be finite and >= 0");
        if (!(config_.max_reprojection_px2 > 0.0f) || !std::isfinite(config_.max_reprojection_px2))
            throw InvalidArgument("ErrorFeatureConfig::max_reprojection_px2 must be finite and > 0");
    }

    [[nodiscard]] const ErrorFeatureConfig& config() const noexcept { return config_; }

    /// Fills out[i] for every correspondence (out.size() must equal points.size(); extra outputs are
    /// left untouched, missing ones are not computed). Invalid image views give e_I = 0 for all points.
    /// A non-finite or non-orthonormal motion gives every point kInvalidInput and zero errors.
    void compute(const StereoCamera& camera, const RigidMotion& current_from_previous, GrayImageView previous_image,
                 GrayImageView current_image, std::span<const Correspondence> points,
                 std::span<ErrorFeature> out) const noexcept {
        const std::size_t n = points.size() < out.size() ? points.size() : out.size();
        const Geometry g = prepare(camera, current_from_previous);
        const bool images = previous_image.is_valid() && current_image.is_valid();
        for (std::size_t i = 0; i < n; ++i) {
            out[i] = g.valid ? compute_one(g, camera, images, previous_image, current_image, points[i])
                             : ErrorFeature{0.0f, 0.0f, 0.0f, kInvalidInput};
        }
    }

    /// Stage form: computes frame.errors for the in-box points (Candidate and Background: the
    /// box's median errors are taken over all of them, stages/box_context.hpp) with
    /// frame.coarse_motion (other points get zero errors and no flags). Run after
    /// DepthFilter::process.
    void process(FrameData& frame) const {
        frame.prepare();
        const Geometry g = prepare(frame.camera, frame.coarse_motion);
        const bool images = frame.previous_left.is_valid() && frame.current_left.is_valid();
        for (std::size_t i = 0; i < frame.correspondences.size(); ++i) {
            if (frame.labels[i] != PointLabel::Candidate && frame.labels[i] != PointLabel::Background) {
                frame.errors[i] = ErrorFeature{};
                continue;
            }
            frame.errors[i] = g.valid ? compute_one(g, frame.camera, images, frame.previous_left, frame.current_left,
                                                    frame.correspondences[i])
                                      : ErrorFeature{0.0f, 0.0f, 0.0f, kInvalidInput};
        }
    }

private:
    struct Geometry {
        Eigen::Matrix3d rotation;
        Eigen::Vector3d translation;
        Eigen::Matrix3d rotation_inv;
        Eigen::Vector3d translation_inv;
        Eigen::Matrix3d fundamental;
        bool epipolar_defined = false;
        bool valid = false;
    };

    [[nodiscard]] Geometry prepare(const StereoCamera& camera, const RigidMotion& m) const noexcept {
        Geometry g;
        g.valid = camera.is_valid() && m.is_valid(1e-4);
        if (!g.valid) return g;
        g.rotation = m.rotation;
        g.translation = m.translation;
        g.rotation_inv = m.rotation.transpose();
        g.translation_inv = -g.rotation_inv * m.translation;
        g.epipolar_defined = m.translation.norm() >= config_.min_translation_m;
        if (g.epipolar_defined) {
            Eigen::Matrix3d k_inv;
            k_inv << 1.0 / camera.fx, 0, -camera.cx / camera.fx, 0, 1.0 / camera.fy, -camera.cy / camera.fy, 0, 0, 1;
            g.fundamental = k_inv.transpose() * skew(m.translation) * m.rotation * k_inv;
        }
        return g;
    }

    [[nodiscard]] ErrorFeature compute_one(const Geometry& g, const StereoCamera& cam, bool images,
                                           const GrayImageView& prev, const GrayImageView& cur,
                                           const Correspondence& c) const noexcept {
        ErrorFeature f;
        if (!std::isfinite(c.u1) || !std::isfinite(c.v1) || !std::isfinite(c.u2) || !std::isfinite(c.v2)) {
            f.flags = kInvalidInput;
            return f;
        }
        // e_I, Eq. (3)
        if (images) {
            const int r = config_.patch_radius;
            double sum = 0.0;
            bool clamped = false;
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) {
                    const float a = prev.bilinear(c.u1 + static_cast<float>(dx), c.v1 + static_cast<float>(dy), clamped);
                    const float b = cur.bilinear(c.u2 + static_cast<float>(dx), c.v2 + static_cast<float>(dy), clamped);
                    const double d = static_cast<double>(a) - static_cast<double>(b);
                    sum += d * d;
                }
            f.intensity = static_cast<float>(sum / static_cast<double>((2 * r + 1) * (2 * r + 1)));
            if (clamped) f.flags |= kIntensityAtBorder;
        }
        // e_D, Eq. (4)
        if (g.epipolar_defined) {
            const Eigen::Vector3d p(c.u1, c.v1, 1.0);
            const Eigen::Vector3d q(c.u2, c.v2, 1.0);
            const Eigen::Vector3d l = g.fundamental * p;
            const double norm = std::sqrt(l.x() * l.x() + l.y() * l.y());
            if (norm > 0.0 && std::isfinite(norm)) {
                f.epipolar_px = static_cast<float>(std::abs(q.dot(l)) / norm);
            } else {
                f.flags |= kEpipolarUndefined;
            }
        } else {
            f.flags |= kEpipolarUndefined;
        }
        // e_Re, Eq. (5)
        double u_from, v_from, z_from, u_to, v_to;
        const Eigen::Matrix3d* r_mat = &g.rotation;
        const Eigen::Vector3d* t_vec = &g.translation;
        if (config_.direction == ReprojectionDirection::PreviousToCurrent) {
            u_from = c.u1, v_from = c.v1, z_from = c.depth1_m, u_to = c.u2, v_to = c.v2;
            if (!c.has_depth1()) z_from = 0.0;
        } else {
            const double disparity = static_cast<double>(c.u2) - static_cast<double>(c.right_u2);
            u_from = c.u2, v_from = c.v2, u_to = c.u1, v_to = c.v1;
            z_from = (c.has_right_u2() && disparity > 0.0) ? cam.bf() / disparity : 0.0;
            r_mat = &g.rotation_inv;
            t_vec = &g.translation_inv;
        }
        if (!(z_from > 0.0) || !std::isfinite(z_from)) {
            f.flags |= kNoDepth;
            return f;
        }
        const Eigen::Vector3d x = cam.back_project(u_from, v_from, z_from);
        const Eigen::Vector3d y = (*r_mat) * x + (*t_vec);
        if (!(y.z() > 1e-9)) {
            f.flags |= kBehindCamera;
            f.reprojection_px2 = config_.max_reprojection_px2;
            return f;
        }
        const Eigen::Vector2d proj = cam.project(y);
        const double du = proj.x() - u_to;
        const double dv = proj.y() - v_to;
        const double e = du * du + dv * dv;
        f.reprojection_px2 = e < static_cast<double>(config_.max_reprojection_px2) ? static_cast<float>(e)
                                                                                   : config_.max_reprojection_px2;
        return f;
    }

    ErrorFeatureConfig config_;
};

}  // namespace mlpslam
