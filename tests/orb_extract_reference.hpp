#pragma once
// The quadtree distribution and the intensity-centroid orientation of the ORB extractor as they
// were before they were made faster (commit f729989, unchanged but for the namespace): the
// reference that tests/test_orb_stages.cpp holds the library's two functions to, bit for bit.
// Used by the tests only; do not optimise it.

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

}  // namespace mlpslam::test::orb_reference
