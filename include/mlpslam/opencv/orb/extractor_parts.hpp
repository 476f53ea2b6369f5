#pragma once
/// @file opencv/orb/extractor_parts.hpp
/// The pieces OrbExtractor (extractor.hpp) is built from: features per pyramid level, the
/// quadtree distribution, the intensity-centroid orientation. Part of mlpslam::opencv (detail).
/// Written from ORB-SLAM2's published behaviour; no code of it is copied.

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace mlpslam::opencv {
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

/// The quadtree's scratch, kept between calls so that distribute_quadtree allocates nothing once
/// warmed up.
struct QuadtreeScratch {
    /// One node: its rectangle, depth, and its points, idx[begin, end) (ascending keypoint index).
    struct Node {
        float x0, y0, x1, y1;
        int depth, begin, end;
    };
    std::vector<Node> nodes, init;
    std::vector<int> idx, tmp;            ///< keypoint indices, grouped by node; partition buffer
    std::vector<std::size_t> open, done;  ///< heap of nodes to split; nodes kept as they are
    std::vector<cv::KeyPoint> kept;
};

/// Keeps at most `target` of `kps`, spread over the rectangle [x0, x1) x [y0, y1): the rectangle
/// is split quadtree-wise, breadth first (shallowest node first, the one with most points first
/// within a depth), until there are `target` non-empty nodes or no node holds two points; each
/// node then keeps its strongest keypoint (the first of equals), and if more than `target` nodes
/// are left the `target` strongest of those are kept (ORB-SLAM2's DistributeOctTree behaviour).
/// A node's points are a range of one index array, split in place by a stable partition; the
/// open nodes are a binary heap (std::push_heap / pop_heap, what std::priority_queue does).
inline void distribute_quadtree(std::vector<cv::KeyPoint>& kps, int target, float x0, float y0, float x1, float y1,
                                QuadtreeScratch& s) {
    using Node = QuadtreeScratch::Node;
    if (target <= 0) {
        kps.clear();
        return;
    }
    const int n = static_cast<int>(kps.size());
    if (n <= target) return;
    s.nodes.clear();
    s.open.clear();
    s.done.clear();
    s.idx.resize(static_cast<std::size_t>(n));
    s.tmp.resize(static_cast<std::size_t>(n));
    // The top of the heap: the smallest depth, then the most points.
    auto later = [&s](std::size_t a, std::size_t b) {
        const Node& na = s.nodes[a];
        const Node& nb = s.nodes[b];
        return na.depth != nb.depth ? na.depth > nb.depth : (na.end - na.begin) < (nb.end - nb.begin);
    };
    std::size_t finished = 0;  // nodes that are never split (one point, or below a pixel)
    auto add = [&](const Node& node) {
        if (node.end == node.begin) return;
        s.nodes.push_back(node);
        if (node.end - node.begin == 1 || (node.x1 - node.x0) < 1.0f || (node.y1 - node.y0) < 1.0f) {
            s.done.push_back(s.nodes.size() - 1);
            ++finished;
        } else {
            s.open.push_back(s.nodes.size() - 1);
            std::push_heap(s.open.begin(), s.open.end(), later);
        }
    };
    // Initial nodes: about square, as many across as the aspect ratio; tmp holds each point's node.
    const int across = std::max(1, static_cast<int>(std::lround((x1 - x0) / std::max(y1 - y0, 1.0f))));
    const float step = (x1 - x0) / static_cast<float>(across);
    s.init.assign(static_cast<std::size_t>(across), Node{});
    for (int k = 0; k < n; ++k) {
        const int i = std::clamp(static_cast<int>((kps[static_cast<std::size_t>(k)].pt.x - x0) / step), 0, across - 1);
        s.tmp[static_cast<std::size_t>(k)] = i;
        ++s.init[static_cast<std::size_t>(i)].end;  // the count, for now
    }
    for (int i = 0, begin = 0; i < across; ++i) {
        Node& node = s.init[static_cast<std::size_t>(i)];
        const int count = node.end;
        node = {x0 + step * static_cast<float>(i), y0, x0 + step * static_cast<float>(i + 1), y1, 0, begin, begin};
        begin += count;
    }
    for (int k = 0; k < n; ++k)
        s.idx[static_cast<std::size_t>(s.init[static_cast<std::size_t>(s.tmp[static_cast<std::size_t>(k)])].end++)] = k;
    for (const Node& node : s.init) add(node);
    while (!s.open.empty() && s.open.size() + finished < static_cast<std::size_t>(target)) {
        std::pop_heap(s.open.begin(), s.open.end(), later);
        const Node node = s.nodes[s.open.back()];
        s.open.pop_back();
        const float xm = 0.5f * (node.x0 + node.x1), ym = 0.5f * (node.y0 + node.y1);
        auto quadrant = [&](int j) {
            const cv::Point2f& p = kps[static_cast<std::size_t>(s.idx[static_cast<std::size_t>(j)])].pt;
            return static_cast<std::size_t>((p.x >= xm ? 1 : 0) + (p.y >= ym ? 2 : 0));
        };
        // Stable four-way partition of the node's points, through tmp: counts, offsets, scatter.
        std::array<int, 5> start{node.begin, 0, 0, 0, 0};
        for (int j = node.begin; j < node.end; ++j) ++start[quadrant(j) + 1];
        for (std::size_t q = 0; q < 4; ++q) start[q + 1] += start[q];
        std::array<int, 4> fill{start[0], start[1], start[2], start[3]};
        for (int j = node.begin; j < node.end; ++j)
            s.tmp[static_cast<std::size_t>(fill[quadrant(j)]++)] = s.idx[static_cast<std::size_t>(j)];
        std::copy(s.tmp.begin() + node.begin, s.tmp.begin() + node.end, s.idx.begin() + node.begin);
        add({node.x0, node.y0, xm, ym, node.depth + 1, start[0], start[1]});
        add({xm, node.y0, node.x1, ym, node.depth + 1, start[1], start[2]});
        add({node.x0, ym, xm, node.y1, node.depth + 1, start[2], start[3]});
        add({xm, ym, node.x1, node.y1, node.depth + 1, start[3], start[4]});
    }
    // Still open: kept as they are, in the order the heap gives them up.
    while (!s.open.empty()) {
        std::pop_heap(s.open.begin(), s.open.end(), later);
        s.done.push_back(s.open.back());
        s.open.pop_back();
    }
    s.kept.clear();
    for (std::size_t d : s.done) {
        const Node& node = s.nodes[d];
        int best = s.idx[static_cast<std::size_t>(node.begin)];
        for (int j = node.begin; j < node.end; ++j) {
            const int k = s.idx[static_cast<std::size_t>(j)];
            if (kps[static_cast<std::size_t>(k)].response > kps[static_cast<std::size_t>(best)].response) best = k;
        }
        s.kept.push_back(kps[static_cast<std::size_t>(best)]);
    }
    if (static_cast<int>(s.kept.size()) > target) {
        std::nth_element(s.kept.begin(), s.kept.begin() + target, s.kept.end(),
                         [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
        s.kept.resize(static_cast<std::size_t>(target));
    }
    kps.swap(s.kept);
}

/// distribute_quadtree with its own scratch (allocates; the extractor keeps one instead).
inline void distribute_quadtree(std::vector<cv::KeyPoint>& kps, int target, float x0, float y0, float x1, float y1) {
    QuadtreeScratch scratch;
    distribute_quadtree(kps, target, x0, y0, x1, y1, scratch);
}

/// Orientation by intensity centroid over a disc of radius kOrbHalfPatch (ORB's IC_Angle), degrees
/// in [0, 360). The caller keeps the disc inside the image. The rows above and below the centre
/// are taken in pairs: m10 sums u * (above + below), m01 sums v * (below - above); integers, so
/// the moments are exact whatever the order.
[[nodiscard]] inline float intensity_centroid_angle_deg(const cv::Mat& image, cv::Point2f pt,
                                                        const std::array<int, kOrbHalfPatch + 1>& disc_half_width) noexcept {
    const int cx = static_cast<int>(std::lround(pt.x)), cy = static_cast<int>(std::lround(pt.y));
    const std::uint8_t* centre = image.ptr<std::uint8_t>(cy) + cx;
    const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(image.step[0]);
    int m01 = 0, m10 = 0;
    for (int u = -kOrbHalfPatch; u <= kOrbHalfPatch; ++u) m10 += u * centre[u];
    for (int v = 1; v <= kOrbHalfPatch; ++v) {
        const std::uint8_t* below = centre + v * step;
        const std::uint8_t* above = centre - v * step;
        const int w = disc_half_width[static_cast<std::size_t>(v)];
        int diff = 0;
        for (int u = -w; u <= w; ++u) {
            const int b = below[u], a = above[u];
            diff += b - a;
            m10 += u * (a + b);
        }
        m01 += v * diff;
    }
    const float a = cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
    return a >= 360.0f ? a - 360.0f : a;
}

}  // namespace detail

}  // namespace mlpslam::opencv
