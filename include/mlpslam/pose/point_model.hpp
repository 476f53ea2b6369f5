#pragma once
/// @file pose/point_model.hpp
/// Which correspondences a pose solve can use, and their information 1/sigma^2 by octave.
/// Shared by the optimiser and the RANSAC initialiser so that both judge a point the same way.

#include <mlpslam/error.hpp>
#include <mlpslam/types.hpp>

#include <array>
#include <cmath>
#include <string>

namespace mlpslam {

/// Highest octave (pyramid level) a pose solve accepts; points above it (or below 0) are unused.
inline constexpr int kMaxPoseOctave = 31;

/// Largest |pixel coordinate| and depth a pose solve accepts: beyond them a point means nothing
/// and its squares could overflow the normal equations.
inline constexpr float kMaxPosePixel = 1e7f;
inline constexpr float kMaxPoseDepthM = 1e6f;

/// True when a correspondence can enter a pose solve: finite pixels u1, v1, u2, v2 (|.| <= 1e7),
/// a positive finite depth1 up to 1e6 m (for the previous 3-D point) and an octave in
/// [0, kMaxPoseOctave]. A non-finite right_u2 only makes the point mono.
[[nodiscard]] inline bool is_usable_for_pose(const Correspondence& c) noexcept {
    const auto pixel = [](float x) { return std::abs(x) <= kMaxPosePixel; };  // false for NaN
    return c.has_depth1() && c.depth1_m <= kMaxPoseDepthM && pixel(c.u1) && pixel(c.v1) && pixel(c.u2) &&
           pixel(c.v2) && c.octave >= 0 && c.octave <= kMaxPoseOctave;
}

/// True when the current point has a usable right-image observation (finite right_u2, |.| <= 1e7): the point
/// then gets the 3-row stereo residual, otherwise the 2-row mono one.
[[nodiscard]] inline bool is_stereo_for_pose(const Correspondence& c) noexcept {
    return std::abs(c.right_u2) <= kMaxPosePixel;
}

/// Per-octave information 1/sigma^2 with sigma^2 = scale_factor^(2 * octave).
/// @note ORB-SLAM2's mvInvLevelSigma2 (Frame.cc), scale factor 1.2 by default.
class OctaveInformation {
public:
    /// @throws InvalidArgument unless scale_factor is finite and >= 1.
    explicit OctaveInformation(double scale_factor = 1.2) {
        if (!(scale_factor >= 1.0) || !std::isfinite(scale_factor))
            throw InvalidArgument("pose: octave scale factor must be finite and >= 1, got " +
                                  std::to_string(scale_factor));
        double sigma2 = 1.0;
        for (auto& v : inverse_sigma2_) {
            v = 1.0 / sigma2;
            sigma2 *= scale_factor * scale_factor;
        }
    }
    /// 1/sigma^2 of an octave in [0, kMaxPoseOctave].
    [[nodiscard]] double operator()(int octave) const noexcept {
        return inverse_sigma2_[static_cast<std::size_t>(octave)];
    }

private:
    std::array<double, kMaxPoseOctave + 1> inverse_sigma2_{};
};

/// Chi-square thresholds that mark a point an outlier: 95 % quantiles of 3 (stereo) and 2 (mono)
/// degrees of freedom. @note ORB-SLAM2 Optimizer::PoseOptimization (chi2Stereo, chi2Mono).
inline constexpr double kChi2Stereo95 = 7.815;
inline constexpr double kChi2Mono95 = 5.991;

}  // namespace mlpslam
