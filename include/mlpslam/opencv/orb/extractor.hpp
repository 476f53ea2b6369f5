#pragma once
/// @file opencv/orb/extractor.hpp
/// OrbExtractor: ORB features spread over the image the way ORB-SLAM2's ORBextractor spreads
/// them (FAST at a high threshold with low-threshold re-detection in empty cells, a quadtree
/// keeping the strongest corner per node, intensity-centroid orientation), on an image pyramid.
/// Part of mlpslam::opencv. Written from ORB-SLAM2's published behaviour; no code of it is copied.

#include <mlpslam/opencv/orb/extractor_parts.hpp>
#include <mlpslam/opencv/orb/frame.hpp>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace mlpslam::opencv {

/// Extracts spread ORB keypoints and descriptors from one image (OrbFrontendConfig's features,
/// levels, scale factor and FAST thresholds). Keeps its scratch between calls; not thread-safe.
/// extract() runs five stages, each also public so that a benchmark can time them one by one:
/// build_pyramid, detect, distribute, orient, describe, called in that order on the same pyramid.
class OrbExtractor {
public:
    /// The configuration is checked by StereoOrbFrontend.
    explicit OrbExtractor(const OrbFrontendConfig& config) : config_(config) {
        scale_.resize(static_cast<std::size_t>(config_.levels));
        for (int l = 0; l < config_.levels; ++l)
            scale_[static_cast<std::size_t>(l)] = std::pow(config_.scale_factor, static_cast<float>(l));
        per_level_ = detail::features_per_level(config_.features, config_.levels, config_.scale_factor);
        for (int v = 0; v <= detail::kOrbHalfPatch; ++v)
            disc_half_width_[static_cast<std::size_t>(v)] = static_cast<int>(
                std::floor(std::sqrt(static_cast<double>(detail::kOrbHalfPatch * detail::kOrbHalfPatch - v * v)) + 0.5));
        orb_ = cv::ORB::create(config_.features, config_.scale_factor, 1, detail::kOrbEdge, 0, 2, cv::ORB::FAST_SCORE,
                               2 * detail::kOrbHalfPatch + 1, config_.fast_threshold);
        level_kps_.resize(static_cast<std::size_t>(config_.levels));
        level_descriptors_.resize(static_cast<std::size_t>(config_.levels));
    }

    /// scale_factor^level for every level.
    [[nodiscard]] const std::vector<float>& scales() const noexcept { return scale_; }

    /// Builds the pyramid and extracts the spread keypoints and their descriptors.
    void extract(const cv::Mat& image, std::vector<cv::Mat>& pyramid, std::vector<cv::KeyPoint>& keypoints,
                 cv::Mat& descriptors) {
        build_pyramid(image, pyramid);
        detect(pyramid);
        distribute(pyramid);
        orient(pyramid);
        describe(pyramid, keypoints, descriptors);
    }

    /// Stage 1: the pyramid, level 0 `image` itself (shared, not copied), level l resized from
    /// level l - 1 to the image size / scale_factor^l, bilinear.
    void build_pyramid(const cv::Mat& image, std::vector<cv::Mat>& pyramid) {
        pyramid.resize(static_cast<std::size_t>(config_.levels));
        pyramid[0] = image;
        for (int l = 1; l < config_.levels; ++l) {
            const float s = scale_[static_cast<std::size_t>(l)];
            const cv::Size size(static_cast<int>(std::lround(image.cols / s)), static_cast<int>(std::lround(image.rows / s)));
            cv::resize(pyramid[static_cast<std::size_t>(l - 1)], pyramid[static_cast<std::size_t>(l)], size, 0, 0,
                       cv::INTER_LINEAR);
        }
    }

    /// Stage 2: FAST corners of every level (level pixels, at least kOrbEdge from the sides): at
    /// the high threshold over the level, then at the low threshold in each grid cell of
    /// kFastCellPx where the high one found nothing (ORB-SLAM2's scheme).
    void detect(const std::vector<cv::Mat>& pyramid) {
        for (int l = 0; l < config_.levels; ++l) {
            std::vector<cv::KeyPoint>& kps = level_kps_[static_cast<std::size_t>(l)];
            kps.clear();
            const cv::Mat& img = pyramid[static_cast<std::size_t>(l)];
            const int border = detail::kOrbEdge - 3;  // FAST skips 3 more pixels itself
            if (img.cols <= 2 * detail::kOrbEdge + 1 || img.rows <= 2 * detail::kOrbEdge + 1) continue;
            const cv::Rect roi(border, border, img.cols - 2 * border, img.rows - 2 * border);
            const cv::Mat region = img(roi);
            cv::FAST(region, kps, config_.fast_threshold, true);
            const int cells_x = std::max(1, roi.width / detail::kFastCellPx);
            const int cells_y = std::max(1, roi.height / detail::kFastCellPx);
            auto cell_of = [&](const cv::KeyPoint& k) {
                const int cx = std::min(static_cast<int>(k.pt.x) * cells_x / roi.width, cells_x - 1);
                const int cy = std::min(static_cast<int>(k.pt.y) * cells_y / roi.height, cells_y - 1);
                return static_cast<std::size_t>(cy * cells_x + cx);
            };
            cell_count_.assign(static_cast<std::size_t>(cells_x * cells_y), 0);
            for (const auto& k : kps) ++cell_count_[cell_of(k)];
            for (int cy = 0; cy < cells_y; ++cy)
                for (int cx = 0; cx < cells_x; ++cx) {
                    const std::size_t cell = static_cast<std::size_t>(cy * cells_x + cx);
                    if (cell_count_[cell] > 0) continue;
                    // The cell plus FAST's 3-pixel ring (and one pixel for the integer cell edges).
                    const int x0 = cx * roi.width / cells_x - 4, x1 = (cx + 1) * roi.width / cells_x + 4;
                    const int y0 = cy * roi.height / cells_y - 4, y1 = (cy + 1) * roi.height / cells_y + 4;
                    const cv::Rect sub = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, roi.width, roi.height);
                    cell_kps_.clear();
                    cv::FAST(region(sub), cell_kps_, config_.min_fast_threshold, true);
                    for (auto& k : cell_kps_) {
                        k.pt.x += static_cast<float>(sub.x);
                        k.pt.y += static_cast<float>(sub.y);
                        if (cell_of(k) == cell) kps.push_back(k);
                    }
                }
            for (auto& k : kps) {
                k.pt.x += static_cast<float>(border);
                k.pt.y += static_cast<float>(border);
            }
        }
    }

    /// Stage 3: keeps at most the level's share of the features per level, spread by the quadtree
    /// over the level inside kOrbEdge.
    void distribute(const std::vector<cv::Mat>& pyramid) {
        for (int l = 0; l < config_.levels; ++l) {
            const cv::Mat& img = pyramid[static_cast<std::size_t>(l)];
            detail::distribute_quadtree(level_kps_[static_cast<std::size_t>(l)], per_level_[static_cast<std::size_t>(l)],
                                        static_cast<float>(detail::kOrbEdge), static_cast<float>(detail::kOrbEdge),
                                        static_cast<float>(img.cols - detail::kOrbEdge),
                                        static_cast<float>(img.rows - detail::kOrbEdge), quadtree_);
        }
    }

    /// Stage 4: the intensity-centroid angle of every kept keypoint; octave 0 and the patch size
    /// at its level, as the descriptor stage expects them.
    void orient(const std::vector<cv::Mat>& pyramid) {
        for (int l = 0; l < config_.levels; ++l)
            for (auto& k : level_kps_[static_cast<std::size_t>(l)]) {
                k.angle = detail::intensity_centroid_angle_deg(pyramid[static_cast<std::size_t>(l)], k.pt, disc_half_width_);
                k.octave = 0;
                k.size = static_cast<float>(2 * detail::kOrbHalfPatch + 1);
            }
    }

    /// Stage 5: the ORB descriptors of every level (OpenCV's, on the level image), then the
    /// keypoints in level-0 pixels with octave = level, level after level, into `keypoints` and
    /// the descriptor rows into `descriptors` in the same order.
    void describe(const std::vector<cv::Mat>& pyramid, std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors) {
        keypoints.clear();
        int rows = 0;
        for (int l = 0; l < config_.levels; ++l) {
            std::vector<cv::KeyPoint>& kps = level_kps_[static_cast<std::size_t>(l)];
            cv::Mat& d = level_descriptors_[static_cast<std::size_t>(l)];
            if (kps.empty()) {
                d.release();
                continue;
            }
            orb_->compute(pyramid[static_cast<std::size_t>(l)], kps, d);
            const float s = scale_[static_cast<std::size_t>(l)];
            for (auto& k : kps) {
                k.pt *= s;
                k.octave = l;
                k.size *= s;
                keypoints.push_back(k);
            }
            rows += d.rows;
        }
        descriptors.create(rows, 32, CV_8U);
        for (int l = 0, row = 0; l < config_.levels; ++l) {
            const cv::Mat& d = level_descriptors_[static_cast<std::size_t>(l)];
            if (d.empty()) continue;
            d.copyTo(descriptors.rowRange(row, row + d.rows));
            row += d.rows;
        }
    }

private:
    OrbFrontendConfig config_;
    std::vector<float> scale_;
    std::vector<int> per_level_;
    std::array<int, detail::kOrbHalfPatch + 1> disc_half_width_{};
    cv::Ptr<cv::ORB> orb_;
    std::vector<std::vector<cv::KeyPoint>> level_kps_;  ///< per level, from detect() to describe()
    std::vector<cv::Mat> level_descriptors_;            ///< per level, describe()'s scratch
    detail::QuadtreeScratch quadtree_;  ///< distribute()'s scratch
    std::vector<cv::KeyPoint> cell_kps_;
    std::vector<int> cell_count_;
};

}  // namespace mlpslam::opencv
