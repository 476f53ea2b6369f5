#pragma once
/// @file opencv/orb/temporal_matcher.hpp
/// TemporalMatcher: matches the keypoints of two frames, by projection with a motion
/// prediction (ORB-SLAM2's SearchByProjection for the motion model) or, without one, by
/// descriptor over all pairs with a ratio test and a mutual check. Part of mlpslam::opencv.

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/opencv/orb/frame.hpp>
#include <mlpslam/opencv/orb/hamming.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

namespace mlpslam::opencv {
namespace detail {

/// Frame-to-frame projection search radius at level 0, scaled by scale^octave (ORB-SLAM2's th = 7 for stereo).
inline constexpr float kProjectionRadiusPx = 7.0f;
/// Bins of the rotation-consistency histogram (ORB-SLAM2's HISTO_LENGTH).
inline constexpr int kRotationBins = 30;

}  // namespace detail

/// Frame-to-frame matcher; appends (previous, current) keypoint index pairs. Keeps its scratch
/// between calls; not thread-safe.
class TemporalMatcher {
public:
    /// `scales` are scale_factor^level (OrbExtractor::scales()).
    TemporalMatcher(StereoCamera camera, const OrbFrontendConfig& config, std::vector<float> scales)
        : camera_(camera), config_(config), scale_(std::move(scales)) {}

    /// Brute force over all pairs in one pass: best and second best current keypoint per previous
    /// keypoint (ratio test), best previous keypoint per current keypoint (mutual check).
    void by_descriptor(const StereoFrame& previous, const StereoFrame& current, std::vector<std::pair<int, int>>& pairs) {
        const int np = previous.descriptors.rows, nc = current.descriptors.rows;
        best_prev_.assign(static_cast<std::size_t>(nc), -1);
        best_dist_.assign(static_cast<std::size_t>(nc), std::numeric_limits<int>::max());
        row_best_.assign(static_cast<std::size_t>(np), {-1, std::numeric_limits<int>::max(), std::numeric_limits<int>::max()});
        row_dist_.resize(static_cast<std::size_t>(nc));
        const std::uint8_t* base = nc > 0 ? current.descriptors.ptr<std::uint8_t>(0) : nullptr;
        const std::size_t step = current.descriptors.step[0];
        for (int ip = 0; ip < np; ++ip) {
            detail::hamming256_row(previous.descriptors.ptr<std::uint8_t>(ip), base, step, nc, row_dist_.data());
            int best = std::numeric_limits<int>::max(), second = best, best_ic = -1;
            for (int ic = 0; ic < nc; ++ic) {
                const int d = row_dist_[static_cast<std::size_t>(ic)];
                if (d < best) {
                    second = best;
                    best = d;
                    best_ic = ic;
                } else if (d < second) {
                    second = d;
                }
                if (d < best_dist_[static_cast<std::size_t>(ic)]) {
                    best_dist_[static_cast<std::size_t>(ic)] = d;
                    best_prev_[static_cast<std::size_t>(ic)] = ip;
                }
            }
            row_best_[static_cast<std::size_t>(ip)] = {best_ic, best, second};
        }
        for (int ip = 0; ip < np; ++ip) {
            const auto [ic, best, second] = row_best_[static_cast<std::size_t>(ip)];
            if (ic < 0 || best > config_.stereo_hamming_high) continue;
            if (second != std::numeric_limits<int>::max() &&
                !(static_cast<float>(best) < config_.ratio * static_cast<float>(second)))
                continue;
            if (config_.mutual_check && best_prev_[static_cast<std::size_t>(ic)] != ip) continue;
            pairs.emplace_back(ip, ic);
        }
    }

    /// Projects each previous keypoint with depth by `motion` (T_{cur<-prev}) and takes the best
    /// descriptor within 7 * scale^octave pixels, octaves +-1, consistent right u, one previous
    /// point per current keypoint, then keeps the three strongest bins of the rotation histogram
    /// (ORB-SLAM2's SearchByProjection for TrackWithMotionModel). `image_width`/`height` bound the
    /// projections (0: taken from the current keypoints).
    void by_projection(const StereoFrame& previous, const StereoFrame& current, const RigidMotion& motion,
                       int image_width, int image_height, std::vector<std::pair<int, int>>& pairs) {
        const int width = camera_.width_px > 0 ? camera_.width_px : image_width;
        const int height = camera_.height_px > 0 ? camera_.height_px : image_height;
        // Grid of the current keypoints, cells of kGridPx pixels.
        constexpr int kGridPx = 20;
        float max_u = static_cast<float>(width), max_v = static_cast<float>(height);
        for (const auto& k : current.keypoints) {
            max_u = std::max(max_u, k.pt.x + 1.0f);
            max_v = std::max(max_v, k.pt.y + 1.0f);
        }
        const int gx = static_cast<int>(max_u) / kGridPx + 1, gy = static_cast<int>(max_v) / kGridPx + 1;
        grid_.resize(static_cast<std::size_t>(gx * gy));
        for (auto& c : grid_) c.clear();
        for (std::size_t i = 0; i < current.keypoints.size(); ++i) {
            const auto& p = current.keypoints[i].pt;
            if (p.x < 0 || p.y < 0) continue;
            grid_[static_cast<std::size_t>(static_cast<int>(p.y) / kGridPx * gx + static_cast<int>(p.x) / kGridPx)].push_back(
                static_cast<int>(i));
        }
        best_prev_.assign(current.keypoints.size(), -1);
        best_dist_.assign(current.keypoints.size(), std::numeric_limits<int>::max());
        const double bf = camera_.bf();
        for (std::size_t ip = 0; ip < previous.keypoints.size(); ++ip) {
            const float z = previous.depth_m[ip];
            if (!(z > 0.0f)) continue;
            const cv::KeyPoint& kp = previous.keypoints[ip];
            const Eigen::Vector3d x = motion * camera_.back_project(kp.pt.x, kp.pt.y, z);
            if (!(x.z() > 0.0)) continue;
            const Eigen::Vector2d uv = camera_.project(x);
            if (!(uv.x() >= 0.0 && uv.y() >= 0.0 && uv.x() < max_u && uv.y() < max_v)) continue;
            const double ur_pred = uv.x() - bf / x.z();
            const float radius = detail::kProjectionRadiusPx * scale_[static_cast<std::size_t>(std::clamp(kp.octave, 0, config_.levels - 1))];
            const int cx0 = std::max(0, static_cast<int>((uv.x() - radius) / kGridPx));
            const int cx1 = std::min(gx - 1, static_cast<int>((uv.x() + radius) / kGridPx));
            const int cy0 = std::max(0, static_cast<int>((uv.y() - radius) / kGridPx));
            const int cy1 = std::min(gy - 1, static_cast<int>((uv.y() + radius) / kGridPx));
            const std::uint8_t* dp = previous.descriptors.ptr<std::uint8_t>(static_cast<int>(ip));
            int best = std::numeric_limits<int>::max(), best_ic = -1;
            for (int cy = cy0; cy <= cy1; ++cy)
                for (int cx = cx0; cx <= cx1; ++cx)
                    for (int ic : grid_[static_cast<std::size_t>(cy * gx + cx)]) {
                        const cv::KeyPoint& kc = current.keypoints[static_cast<std::size_t>(ic)];
                        if (kc.octave < kp.octave - 1 || kc.octave > kp.octave + 1) continue;
                        if (std::abs(kc.pt.x - uv.x()) > radius || std::abs(kc.pt.y - uv.y()) > radius) continue;
                        const float ur = current.right_u[static_cast<std::size_t>(ic)];
                        if (ur == ur && std::abs(ur - ur_pred) > radius) continue;
                        const int d = detail::hamming256(dp, current.descriptors.ptr<std::uint8_t>(ic));
                        if (d < best) {
                            best = d;
                            best_ic = ic;
                        }
                    }
            if (best_ic < 0 || best > config_.stereo_hamming_high) continue;
            // One previous point per current keypoint: the closest descriptor wins.
            if (best < best_dist_[static_cast<std::size_t>(best_ic)]) {
                best_dist_[static_cast<std::size_t>(best_ic)] = best;
                best_prev_[static_cast<std::size_t>(best_ic)] = static_cast<int>(ip);
            }
        }
        // Rotation consistency: keep the matches in the three most populated bins of the angle change.
        std::array<int, detail::kRotationBins> hist{};
        auto bin_of = [&](int ip, int ic) {
            float rot = previous.keypoints[static_cast<std::size_t>(ip)].angle - current.keypoints[static_cast<std::size_t>(ic)].angle;
            if (rot < 0.0f) rot += 360.0f;
            int b = static_cast<int>(std::lround(rot * detail::kRotationBins / 360.0f));
            return b >= detail::kRotationBins ? b - detail::kRotationBins : b;
        };
        for (std::size_t ic = 0; ic < best_prev_.size(); ++ic)
            if (best_prev_[ic] >= 0) ++hist[static_cast<std::size_t>(bin_of(best_prev_[ic], static_cast<int>(ic)))];
        std::array<int, detail::kRotationBins> order{};
        for (int b = 0; b < detail::kRotationBins; ++b) order[static_cast<std::size_t>(b)] = b;
        std::partial_sort(order.begin(), order.begin() + 3, order.end(),
                          [&](int a, int b) { return hist[static_cast<std::size_t>(a)] > hist[static_cast<std::size_t>(b)]; });
        std::array<bool, detail::kRotationBins> keep{};
        const int top = hist[static_cast<std::size_t>(order[0])];
        for (int r = 0; r < 3; ++r) {
            const int c = hist[static_cast<std::size_t>(order[static_cast<std::size_t>(r)])];
            if (r == 0 || (c > 0 && c >= 0.1 * top)) keep[static_cast<std::size_t>(order[static_cast<std::size_t>(r)])] = true;
        }
        for (std::size_t ic = 0; ic < best_prev_.size(); ++ic)
            if (best_prev_[ic] >= 0 && keep[static_cast<std::size_t>(bin_of(best_prev_[ic], static_cast<int>(ic)))])
                pairs.emplace_back(best_prev_[ic], static_cast<int>(ic));
        std::sort(pairs.begin(), pairs.end());
    }

private:
    StereoCamera camera_;
    OrbFrontendConfig config_;
    std::vector<float> scale_;
    std::vector<std::vector<int>> grid_;
    std::vector<int> best_prev_, best_dist_, row_dist_;
    std::vector<std::array<int, 3>> row_best_;
};

}  // namespace mlpslam::opencv
