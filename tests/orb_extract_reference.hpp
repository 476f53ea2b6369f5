#pragma once
// The ORB extractor as it was before its stages were made faster (commit f729989, unchanged but
// for the namespace): the reference that tests/test_orb_stages.cpp holds the library's
// OrbExtractor to, bit for bit. Used by the tests only; do not optimise it.
//
// OrbExtractor: ORB features spread over the image the way ORB-SLAM2's ORBextractor spreads
// them (FAST at a high threshold with low-threshold re-detection in empty cells, a quadtree
// keeping the strongest corner per node, intensity-centroid orientation), on an image pyramid.
// Written from ORB-SLAM2's published behaviour; no code of it is copied.

#include <mlpslam/opencv/orb/frame.hpp>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <queue>
#include <utility>
#include <vector>

namespace mlpslam::test::orb_reference {
namespace detail {

/// Level-0 border (pixels at each level) inside which no keypoint is detected; also the ORB
/// descriptor's edge threshold (ORB-SLAM2's EDGE_THRESHOLD).
inline constexpr int kOrbEdge = 19;
/// Radius of the intensity-centroid orientation patch (ORB's 31x31 patch).
inline constexpr int kOrbHalfPatch = 15;
/// Side of the grid cells in which FAST falls back to the low threshold (ORB-SLAM2's W).
inline constexpr int kFastCellPx = 30;

/// Number of features per pyramid level: a geometric series with ratio 1 / scale_factor summing to
/// `total` (ORB-SLAM2's distribution; area-proportional would be 1 / scale^2).
[[nodiscard]] inline std::vector<int> features_per_level(int total, int levels, float scale_factor) {
    std::vector<int> n(static_cast<std::size_t>(levels), 0);
    const double factor = 1.0 / scale_factor;
    double per_level = total * (1.0 - factor) / (1.0 - std::pow(factor, levels));
    int sum = 0;
    for (int l = 0; l + 1 < levels; ++l) {
        n[static_cast<std::size_t>(l)] = static_cast<int>(std::lround(per_level));
        sum += n[static_cast<std::size_t>(l)];
        per_level *= factor;
    }
    n.back() = std::max(total - sum, 0);
    return n;
}

/// Keeps at most `target` of `kps`, spread over the rectangle [x0, x1) x [y0, y1): the rectangle
/// is split quadtree-wise, breadth first (shallowest node first, the one with most points first
/// within a depth), until there are `target` non-empty nodes or no node holds two points; each
/// node then keeps its strongest keypoint (ORB-SLAM2's DistributeOctTree behaviour).
inline void distribute_quadtree(std::vector<cv::KeyPoint>& kps, int target, float x0, float y0, float x1, float y1) {
    if (target <= 0) {
        kps.clear();
        return;
    }
    if (static_cast<int>(kps.size()) <= target) return;
    struct Node {
        float x0, y0, x1, y1;
        int depth;
        std::vector<int> idx;
    };
    // Nodes live in `nodes`; the queue holds indices, its top the smallest depth, then most points.
    std::vector<Node> nodes;
    auto later = [&nodes](std::size_t a, std::size_t b) {
        const Node& na = nodes[a];
        const Node& nb = nodes[b];
        return na.depth != nb.depth ? na.depth > nb.depth : na.idx.size() < nb.idx.size();
    };
    std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(later)> open(later);
    std::size_t finished = 0;  // nodes that are never split (one point, or below a pixel)
    std::vector<std::size_t> done;
    auto add = [&](Node&& n) {
        if (n.idx.empty()) return;
        nodes.push_back(std::move(n));
        const Node& back = nodes.back();
        if (back.idx.size() == 1 || (back.x1 - back.x0) < 1.0f || (back.y1 - back.y0) < 1.0f) {
            done.push_back(nodes.size() - 1);
            ++finished;
        } else {
            open.push(nodes.size() - 1);
        }
    };
    // Initial nodes: about square, as many across as the aspect ratio.
    const int across = std::max(1, static_cast<int>(std::lround((x1 - x0) / std::max(y1 - y0, 1.0f))));
    const float step = (x1 - x0) / static_cast<float>(across);
    {
        std::vector<Node> init(static_cast<std::size_t>(across));
        for (int i = 0; i < across; ++i)
            init[static_cast<std::size_t>(i)] = {x0 + step * static_cast<float>(i), y0,
                                                 x0 + step * static_cast<float>(i + 1), y1, 0, {}};
        for (int k = 0; k < static_cast<int>(kps.size()); ++k) {
            int i = static_cast<int>((kps[static_cast<std::size_t>(k)].pt.x - x0) / step);
            i = std::clamp(i, 0, across - 1);
            init[static_cast<std::size_t>(i)].idx.push_back(k);
        }
        for (auto& n : init) add(std::move(n));
    }
    while (!open.empty() && open.size() + finished < static_cast<std::size_t>(target)) {
        const std::size_t top = open.top();
        open.pop();
        const Node n = std::move(nodes[top]);
        nodes[top].idx.clear();
        const float xm = 0.5f * (n.x0 + n.x1), ym = 0.5f * (n.y0 + n.y1);
        std::array<Node, 4> child{Node{n.x0, n.y0, xm, ym, n.depth + 1, {}}, Node{xm, n.y0, n.x1, ym, n.depth + 1, {}},
                                  Node{n.x0, ym, xm, n.y1, n.depth + 1, {}}, Node{xm, ym, n.x1, n.y1, n.depth + 1, {}}};
        for (int k : n.idx) {
            const cv::Point2f& p = kps[static_cast<std::size_t>(k)].pt;
            child[static_cast<std::size_t>((p.x >= xm ? 1 : 0) + (p.y >= ym ? 2 : 0))].idx.push_back(k);
        }
        for (auto& c : child) add(std::move(c));
    }
    while (!open.empty()) {
        done.push_back(open.top());
        open.pop();
    }
    std::vector<cv::KeyPoint> kept;
    kept.reserve(done.size());
    for (std::size_t d : done) {
        const Node& n = nodes[d];
        int best = n.idx.front();
        for (int k : n.idx)
            if (kps[static_cast<std::size_t>(k)].response > kps[static_cast<std::size_t>(best)].response) best = k;
        kept.push_back(kps[static_cast<std::size_t>(best)]);
    }
    if (static_cast<int>(kept.size()) > target) {
        std::nth_element(kept.begin(), kept.begin() + target, kept.end(),
                         [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
        kept.resize(static_cast<std::size_t>(target));
    }
    kps = std::move(kept);
}

/// Orientation by intensity centroid over a disc of radius kOrbHalfPatch (ORB's IC_Angle), degrees
/// in [0, 360). The caller keeps the disc inside the image.
[[nodiscard]] inline float intensity_centroid_angle_deg(const cv::Mat& image, cv::Point2f pt,
                                                        const std::array<int, kOrbHalfPatch + 1>& disc_half_width) noexcept {
    const int cx = static_cast<int>(std::lround(pt.x)), cy = static_cast<int>(std::lround(pt.y));
    long m01 = 0, m10 = 0;
    for (int dv = -kOrbHalfPatch; dv <= kOrbHalfPatch; ++dv) {
        const std::uint8_t* row = image.ptr<std::uint8_t>(cy + dv);
        const int w = disc_half_width[static_cast<std::size_t>(std::abs(dv))];
        long sum = 0;
        for (int du = -w; du <= w; ++du) {
            const int val = row[cx + du];
            m10 += du * val;
            sum += val;
        }
        m01 += dv * sum;
    }
    float a = cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
    return a >= 360.0f ? a - 360.0f : a;
}

}  // namespace detail

/// Extracts spread ORB keypoints and descriptors from one image (OrbFrontendConfig's features,
/// levels, scale factor and FAST thresholds). Keeps its scratch between calls; not thread-safe.
class OrbExtractor {
public:
    /// The configuration is checked by StereoOrbFrontend.
    explicit OrbExtractor(const opencv::OrbFrontendConfig& config) : config_(config) {
        scale_.resize(static_cast<std::size_t>(config_.levels));
        for (int l = 0; l < config_.levels; ++l)
            scale_[static_cast<std::size_t>(l)] = std::pow(config_.scale_factor, static_cast<float>(l));
        per_level_ = detail::features_per_level(config_.features, config_.levels, config_.scale_factor);
        for (int v = 0; v <= detail::kOrbHalfPatch; ++v)
            disc_half_width_[static_cast<std::size_t>(v)] = static_cast<int>(
                std::floor(std::sqrt(static_cast<double>(detail::kOrbHalfPatch * detail::kOrbHalfPatch - v * v)) + 0.5));
        orb_ = cv::ORB::create(config_.features, config_.scale_factor, 1, detail::kOrbEdge, 0, 2, cv::ORB::FAST_SCORE,
                               2 * detail::kOrbHalfPatch + 1, config_.fast_threshold);
    }

    /// scale_factor^level for every level.
    [[nodiscard]] const std::vector<float>& scales() const noexcept { return scale_; }

    /// Builds the pyramid and extracts the spread keypoints and their descriptors.
    void extract(const cv::Mat& image, std::vector<cv::Mat>& pyramid, std::vector<cv::KeyPoint>& keypoints,
                 cv::Mat& descriptors) {
        const int levels = config_.levels;
        pyramid.resize(static_cast<std::size_t>(levels));
        pyramid[0] = image;
        for (int l = 1; l < levels; ++l) {
            const float s = scale_[static_cast<std::size_t>(l)];
            const cv::Size size(static_cast<int>(std::lround(image.cols / s)), static_cast<int>(std::lround(image.rows / s)));
            cv::resize(pyramid[static_cast<std::size_t>(l - 1)], pyramid[static_cast<std::size_t>(l)], size, 0, 0,
                       cv::INTER_LINEAR);
        }
        keypoints.clear();
        std::vector<cv::Mat> level_descriptors;
        level_descriptors.reserve(static_cast<std::size_t>(levels));
        for (int l = 0; l < levels; ++l) {
            const cv::Mat& img = pyramid[static_cast<std::size_t>(l)];
            const int border = detail::kOrbEdge - 3;  // FAST skips 3 more pixels itself
            if (img.cols <= 2 * detail::kOrbEdge + 1 || img.rows <= 2 * detail::kOrbEdge + 1) continue;
            const cv::Rect roi(border, border, img.cols - 2 * border, img.rows - 2 * border);
            level_kps_.clear();
            // ORB-SLAM2's scheme: FAST at the high threshold over the level, then at the low
            // threshold in each grid cell where the high one found nothing.
            const cv::Mat region = img(roi);
            cv::FAST(region, level_kps_, config_.fast_threshold, true);
            const int cells_x = std::max(1, roi.width / detail::kFastCellPx);
            const int cells_y = std::max(1, roi.height / detail::kFastCellPx);
            auto cell_of = [&](const cv::KeyPoint& k) {
                const int cx = std::min(static_cast<int>(k.pt.x) * cells_x / roi.width, cells_x - 1);
                const int cy = std::min(static_cast<int>(k.pt.y) * cells_y / roi.height, cells_y - 1);
                return static_cast<std::size_t>(cy * cells_x + cx);
            };
            cell_count_.assign(static_cast<std::size_t>(cells_x * cells_y), 0);
            for (const auto& k : level_kps_) ++cell_count_[cell_of(k)];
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
                        if (cell_of(k) == cell) level_kps_.push_back(k);
                    }
                }
            for (auto& k : level_kps_) {
                k.pt.x += static_cast<float>(border);
                k.pt.y += static_cast<float>(border);
            }
            detail::distribute_quadtree(level_kps_, per_level_[static_cast<std::size_t>(l)],
                                        static_cast<float>(detail::kOrbEdge), static_cast<float>(detail::kOrbEdge),
                                        static_cast<float>(img.cols - detail::kOrbEdge),
                                        static_cast<float>(img.rows - detail::kOrbEdge));
            for (auto& k : level_kps_) {
                k.angle = detail::intensity_centroid_angle_deg(img, k.pt, disc_half_width_);
                k.octave = 0;
                k.size = static_cast<float>(2 * detail::kOrbHalfPatch + 1);
            }
            cv::Mat d;
            if (!level_kps_.empty()) orb_->compute(img, level_kps_, d);
            const float s = scale_[static_cast<std::size_t>(l)];
            for (auto& k : level_kps_) {
                k.pt *= s;
                k.octave = l;
                k.size *= s;
                keypoints.push_back(k);
            }
            if (!d.empty()) level_descriptors.push_back(d);
        }
        if (level_descriptors.empty())
            descriptors.create(0, 32, CV_8U);
        else
            cv::vconcat(level_descriptors, descriptors);
    }

private:
    opencv::OrbFrontendConfig config_;
    std::vector<float> scale_;
    std::vector<int> per_level_;
    std::array<int, detail::kOrbHalfPatch + 1> disc_half_width_{};
    cv::Ptr<cv::ORB> orb_;
    std::vector<cv::KeyPoint> level_kps_, cell_kps_;
    std::vector<int> cell_count_;
};

}  // namespace mlpslam::test::orb_reference
