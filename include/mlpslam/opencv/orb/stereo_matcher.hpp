#pragma once
/// @file opencv/orb/stereo_matcher.hpp
/// StereoRowMatcher: left-right matching on rectified rows as ORB-SLAM2's
/// Frame::ComputeStereoMatches does it (descriptor match within +-2 scale^octave rows and the
/// disparity range, SAD refinement at the keypoint's level, parabola sub-pixel fit, rejection of
/// SADs far above the median). Part of mlpslam::opencv.

#include <mlpslam/camera.hpp>
#include <mlpslam/statistics.hpp>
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
/// Matches the left keypoints of a frame to the right image's keypoints. Keeps its scratch
/// between calls; not thread-safe.
class StereoRowMatcher {
public:
    /// `scales` are scale_factor^level (OrbExtractor::scales()).
    StereoRowMatcher(StereoCamera camera, const OrbFrontendConfig& config, std::vector<float> scales)
        : camera_(camera), config_(config), scale_(std::move(scales)) {}

    /// Fills frame.right_u and frame.depth_m (NaN and 0 without a match) from the left
    /// keypoints and descriptors in `frame` and the pyramids of both images.
    void match(StereoFrame& frame, const std::vector<cv::Mat>& left_pyramid, const std::vector<cv::KeyPoint>& right_keypoints,
               const cv::Mat& right_descriptors, const std::vector<cv::Mat>& right_pyramid) {
        const std::size_t n = frame.keypoints.size();
        frame.right_u.assign(n, std::numeric_limits<float>::quiet_NaN());
        frame.depth_m.assign(n, 0.0f);
        const int rows = left_pyramid[0].rows;
        // Right keypoints indexed by every image row within +-2 * scale^octave of theirs.
        row_index_.resize(static_cast<std::size_t>(rows));
        for (auto& r : row_index_) r.clear();
        for (std::size_t i = 0; i < right_keypoints.size(); ++i) {
            const cv::KeyPoint& k = right_keypoints[i];
            const float r = 2.0f * scale_[static_cast<std::size_t>(k.octave)];
            const int lo = std::max(0, static_cast<int>(std::floor(k.pt.y - r)));
            const int hi = std::min(rows - 1, static_cast<int>(std::ceil(k.pt.y + r)));
            for (int y = lo; y <= hi; ++y) row_index_[static_cast<std::size_t>(y)].push_back(static_cast<int>(i));
        }
        const double bf = camera_.bf();
        const float max_disparity = static_cast<float>(bf / config_.min_depth_m);
        const float min_disparity = config_.max_depth_m > 0.0f ? static_cast<float>(bf / config_.max_depth_m) : 1.0f;
        const int hamming_max = (config_.stereo_hamming_high + config_.stereo_hamming_low) / 2;
        const int w = config_.sad_window;
        constexpr int kSearch = 5;  // SAD search range, +-pixels at the keypoint's level
        sad_of_.clear();
        std::array<int, 2 * kSearch + 1> sad{};
        for (std::size_t i = 0; i < n; ++i) {
            const cv::KeyPoint& kl = frame.keypoints[i];
            const int level = kl.octave;
            const float ul = kl.pt.x;
            const int row = static_cast<int>(std::lround(kl.pt.y));
            if (row < 0 || row >= rows) continue;
            const auto& candidates = row_index_[static_cast<std::size_t>(row)];
            const float min_u = ul - max_disparity, max_u = ul - min_disparity;
            if (max_u < 0.0f) continue;
            const std::uint8_t* dl = frame.descriptors.ptr<std::uint8_t>(static_cast<int>(i));
            int best_dist = std::numeric_limits<int>::max();
            int best_j = -1;
            for (int j : candidates) {
                const cv::KeyPoint& kr = right_keypoints[static_cast<std::size_t>(j)];
                if (kr.octave < level - 1 || kr.octave > level + 1) continue;
                if (kr.pt.x < min_u || kr.pt.x > max_u) continue;
                const int d = detail::hamming256(dl, right_descriptors.ptr<std::uint8_t>(j));
                if (d < best_dist) {
                    best_dist = d;
                    best_j = j;
                }
            }
            if (best_j < 0 || best_dist >= hamming_max) continue;
            // SAD refinement at the left keypoint's level: patches normalised by their centre pixel.
            const float s = scale_[static_cast<std::size_t>(level)];
            const cv::Mat& il = left_pyramid[static_cast<std::size_t>(level)];
            const cv::Mat& ir = right_pyramid[static_cast<std::size_t>(level)];
            const int sul = static_cast<int>(std::lround(ul / s));
            const int svl = static_cast<int>(std::lround(kl.pt.y / s));
            const int sur0 = static_cast<int>(std::lround(right_keypoints[static_cast<std::size_t>(best_j)].pt.x / s));
            if (svl - w < 0 || svl + w >= il.rows || sul - w < 0 || sul + w >= il.cols) continue;
            if (sur0 - kSearch - w < 0 || sur0 + kSearch + w >= ir.cols) continue;
            const int centre_l = il.at<std::uint8_t>(svl, sul);
            int best_sad = std::numeric_limits<int>::max();
            int best_inc = 0;
            for (int inc = -kSearch; inc <= kSearch; ++inc) {
                const int centre_r = ir.at<std::uint8_t>(svl, sur0 + inc);
                int total = 0;
                for (int dy = -w; dy <= w; ++dy) {
                    const std::uint8_t* pl = il.ptr<std::uint8_t>(svl + dy) + sul;
                    const std::uint8_t* pr = ir.ptr<std::uint8_t>(svl + dy) + sur0 + inc;
                    for (int dx = -w; dx <= w; ++dx) total += std::abs((pl[dx] - centre_l) - (pr[dx] - centre_r));
                }
                sad[static_cast<std::size_t>(inc + kSearch)] = total;
                if (total < best_sad) {
                    best_sad = total;
                    best_inc = inc;
                }
            }
            if (best_inc == -kSearch || best_inc == kSearch) continue;
            // Parabola through the SAD at best_inc - 1, best_inc, best_inc + 1.
            const float d1 = static_cast<float>(sad[static_cast<std::size_t>(best_inc + kSearch - 1)]);
            const float d2 = static_cast<float>(sad[static_cast<std::size_t>(best_inc + kSearch)]);
            const float d3 = static_cast<float>(sad[static_cast<std::size_t>(best_inc + kSearch + 1)]);
            const float denom = 2.0f * (d1 + d3 - 2.0f * d2);
            const float delta = denom > 0.0f ? (d1 - d3) / denom : 0.0f;
            if (delta < -1.0f || delta > 1.0f) continue;
            const float ur = s * (static_cast<float>(sur0 + best_inc) + delta);
            const float disparity = ul - ur;
            if (disparity < min_disparity || disparity >= max_disparity) continue;
            frame.right_u[i] = ur;
            frame.depth_m[i] = static_cast<float>(bf / disparity);
            sad_of_.emplace_back(best_sad, static_cast<int>(i));
        }
        // Reject the matches whose SAD is far above the median.
        sad_values_.clear();
        for (const auto& [v, i] : sad_of_) sad_values_.push_back(v);
        const double threshold = 1.5 * 1.4 * upper_median_in_place(std::span<int>(sad_values_));
        for (const auto& [v, i] : sad_of_)
            if (v > threshold) {
                frame.right_u[static_cast<std::size_t>(i)] = std::numeric_limits<float>::quiet_NaN();
                frame.depth_m[static_cast<std::size_t>(i)] = 0.0f;
            }
    }

private:
    StereoCamera camera_;
    OrbFrontendConfig config_;
    std::vector<float> scale_;
    std::vector<std::vector<int>> row_index_;
    std::vector<std::pair<int, int>> sad_of_;
    std::vector<int> sad_values_;
};

}  // namespace mlpslam::opencv
