#pragma once
/// @file opencv/stereo_orb_frontend.hpp
/// The example stereo frontend (part of mlpslam::opencv): ORB features spread over the image the
/// way ORB-SLAM2 spreads them, stereo matching on rectified rows as ORB-SLAM2's
/// Frame::ComputeStereoMatches, and temporal matching between two frames (guided by a motion
/// prediction, or by descriptor with a ratio test and a mutual check). It produces the core's
/// Correspondence values and plugs into the core through FrontendTraits (StereoFramePair).
///
/// Written from the published behaviour of ORB-SLAM2 (Mur-Artal and Tardos, 2017); no code of it
/// is copied.

#include <mlpslam/camera.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/types.hpp>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam::opencv {

/// Settings of StereoOrbFrontend; the defaults are ORB-SLAM2's KITTI settings.
struct OrbFrontendConfig {
    int features = 2000;            ///< target keypoints per image, over all levels
    int levels = 8;                 ///< pyramid levels
    float scale_factor = 1.2f;      ///< scale between consecutive levels
    int fast_threshold = 20;        ///< FAST threshold tried first in each grid cell (ORB-SLAM2 iniThFAST)
    int min_fast_threshold = 7;     ///< fallback FAST threshold for cells with no corner (minThFAST)
    int stereo_hamming_high = 100;  ///< ORB-SLAM2 TH_HIGH: maximum Hamming distance of a temporal match
    int stereo_hamming_low = 50;    ///< ORB-SLAM2 TH_LOW; stereo matches need distance < (high + low) / 2
    float ratio = 0.8f;             ///< temporal matching without prediction: best < ratio * second best
    bool mutual_check = true;       ///< temporal matching without prediction: best in both directions
    int sad_window = 5;             ///< half-window of the SAD patch (5 gives ORB-SLAM2's 11x11)
    /// Nearest accepted stereo depth; the largest disparity searched is bf / min_depth_m.
    float min_depth_m = 0.1f;
    /// Farthest accepted stereo depth; 0 means bf / 1 px, i.e. a disparity of at least one pixel
    /// (ORB-SLAM2 accepts any positive disparity, which gives meaningless depths of kilometres).
    float max_depth_m = 0.0f;
};

/// One stereo frame: left keypoints with descriptors and, where a stereo match was found, the
/// right-image column and the depth.
struct StereoFrame {
    std::vector<cv::KeyPoint> keypoints;  ///< left image keypoints, level-0 pixels, octave = pyramid level
    cv::Mat descriptors;                  ///< CV_8U, 32 bytes (256-bit ORB) per keypoint, row i for keypoint i
    std::vector<float> right_u;           ///< right-image column; NaN when no stereo match
    std::vector<float> depth_m;           ///< z = bf / (u_left - u_right); 0 when no stereo match

    /// Number of keypoints.
    [[nodiscard]] std::size_t size() const noexcept { return keypoints.size(); }
    /// Number of keypoints with a stereo depth.
    [[nodiscard]] std::size_t stereo_count() const noexcept {
        return static_cast<std::size_t>(std::count_if(depth_m.begin(), depth_m.end(), [](float z) { return z > 0; }));
    }
};

/// Wall-clock time of the last process() (extraction of both images, stereo matching) and the
/// last match() call, milliseconds.
struct FrontendTimings {
    double extraction_ms = 0;
    double stereo_ms = 0;
    double temporal_ms = 0;
};

namespace detail {

/// Level-0 border (pixels at each level) inside which no keypoint is detected; also the ORB
/// descriptor's edge threshold (ORB-SLAM2's EDGE_THRESHOLD).
inline constexpr int kOrbEdge = 19;
/// Radius of the intensity-centroid orientation patch (ORB's 31x31 patch).
inline constexpr int kOrbHalfPatch = 15;
/// Side of the grid cells in which FAST falls back to the low threshold (ORB-SLAM2's W).
inline constexpr int kFastCellPx = 30;
/// Frame-to-frame projection search radius at level 0, scaled by scale^octave (ORB-SLAM2's th = 7 for stereo).
inline constexpr float kProjectionRadiusPx = 7.0f;
/// Bins of the rotation-consistency histogram (ORB-SLAM2's HISTO_LENGTH).
inline constexpr int kRotationBins = 30;

/// Hamming distance of two 32-byte ORB descriptors.
[[nodiscard]] inline int hamming256(const std::uint8_t* a, const std::uint8_t* b) noexcept {
    int d = 0;
    for (int i = 0; i < 32; i += 8) {
        std::uint64_t x, y;
        std::memcpy(&x, a + i, 8);
        std::memcpy(&y, b + i, 8);
        d += std::popcount(x ^ y);
    }
    return d;
}

/// Hamming distances of one 32-byte descriptor to `n` descriptors `step` bytes apart.
inline void hamming256_row_portable(const std::uint8_t* query, const std::uint8_t* base, std::size_t step, int n,
                                    int* out) noexcept {
    for (int j = 0; j < n; ++j) out[j] = hamming256(query, base + static_cast<std::size_t>(j) * step);
}

#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
/// hamming256_row_portable compiled for the POPCNT instruction (about 4x faster); called only
/// when the CPU has it.
__attribute__((target("popcnt"))) inline void hamming256_row_popcnt(const std::uint8_t* query, const std::uint8_t* base,
                                                                    std::size_t step, int n, int* out) noexcept {
    std::uint64_t q[4];
    std::memcpy(q, query, 32);
    for (int j = 0; j < n; ++j) {
        std::uint64_t x[4];
        std::memcpy(x, base + static_cast<std::size_t>(j) * step, 32);
        out[j] = __builtin_popcountll(q[0] ^ x[0]) + __builtin_popcountll(q[1] ^ x[1]) +
                 __builtin_popcountll(q[2] ^ x[2]) + __builtin_popcountll(q[3] ^ x[3]);
    }
}
#endif

/// Hamming distances of one descriptor to a block of descriptors; picks the POPCNT kernel at run
/// time when the CPU has it (a per-call dispatch, no build flag needed).
inline void hamming256_row(const std::uint8_t* query, const std::uint8_t* base, std::size_t step, int n, int* out) noexcept {
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
    static const bool has_popcnt = __builtin_cpu_supports("popcnt");
    if (has_popcnt) {
        hamming256_row_popcnt(query, base, step, n, out);
        return;
    }
#endif
    hamming256_row_portable(query, base, step, n, out);
}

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

/// Median of a vector (reorders it); 0 for an empty one.
[[nodiscard]] inline int median_in_place(std::vector<int>& v) {
    if (v.empty()) return 0;
    auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

}  // namespace detail

/// Stereo ORB frontend: ORB-SLAM2-like extraction, stereo matching and frame-to-frame matching.
/// Not thread-safe (it keeps pyramids and scratch buffers between calls, so a warmed-up frontend
/// reuses their memory).
class StereoOrbFrontend {
public:
    /// @throws InvalidArgument when the camera or the configuration cannot be used.
    explicit StereoOrbFrontend(StereoCamera camera, OrbFrontendConfig config = {})
        : camera_(camera), config_(config) {
        if (!camera_.is_valid()) throw InvalidArgument("StereoOrbFrontend: invalid stereo camera");
        if (config_.features <= 0 || config_.levels <= 0 || !(config_.scale_factor > 1.0f) ||
            config_.fast_threshold <= 0 || config_.min_fast_threshold <= 0 || config_.sad_window < 1 ||
            !(config_.min_depth_m > 0.0f) || !(config_.max_depth_m >= 0.0f) || !(config_.ratio > 0.0f) ||
            (config_.max_depth_m > 0.0f && config_.max_depth_m <= config_.min_depth_m))
            throw InvalidArgument("StereoOrbFrontend: invalid configuration (features, levels > 0, scale_factor > 1, "
                                  "thresholds > 0, sad_window >= 1, 0 < min_depth_m < max_depth_m or max_depth_m = 0)");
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

    /// Extracts ORB features from both rectified images (8-bit grey or BGR, same size) and matches
    /// left to right. Returns the left keypoints with their stereo depth.
    /// @throws InvalidArgument for empty images, different sizes, a side outside
    /// limits::kMinImageSidePx..kMaxImageSidePx, or an unsupported type.
    StereoFrame process(const cv::Mat& left, const cv::Mat& right) {
        using clock = std::chrono::steady_clock;
        if (left.empty() || right.empty()) throw InvalidArgument("StereoOrbFrontend::process: empty image");
        if (left.size() != right.size())
            throw InvalidArgument("StereoOrbFrontend::process: left and right images differ in size");
        if (left.cols < limits::kMinImageSidePx || left.rows < limits::kMinImageSidePx ||
            left.cols > limits::kMaxImageSidePx || left.rows > limits::kMaxImageSidePx)
            throw InvalidArgument("StereoOrbFrontend::process: image is " + std::to_string(left.cols) + "x" +
                                  std::to_string(left.rows) + " px; each side must be " +
                                  std::to_string(limits::kMinImageSidePx) + " to " +
                                  std::to_string(limits::kMaxImageSidePx) + " px (limits::kMinImageSidePx, kMaxImageSidePx)");
        const auto t0 = clock::now();
        StereoFrame frame;
        extract(to_gray(left, gray_left_), left_pyramid_, frame.keypoints, frame.descriptors);
        cv::Mat right_descriptors;
        extract(to_gray(right, gray_right_), right_pyramid_, right_keypoints_, right_descriptors);
        const auto t1 = clock::now();
        stereo_match(frame, right_descriptors);
        const auto t2 = clock::now();
        timings_.extraction_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
        timings_.stereo_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
        return frame;
    }

    /// Matches `previous` to `current` and writes one Correspondence per match into `out` (cleared
    /// first); `keypoint_indices`, when given, receives the (previous, current) keypoint indices.
    /// With `prediction` = T_{cur<-prev}, each previous keypoint with stereo depth is projected
    /// into the current image and matched within a window of 7 * scale^octave pixels, octaves
    /// +-1, Hamming <= stereo_hamming_high, consistent right u, one previous point per current
    /// keypoint and a rotation-consistency histogram (ORB-SLAM2's SearchByProjection for
    /// TrackWithMotionModel); previous keypoints without depth are not matched then. Without a
    /// prediction every previous keypoint is matched by brute-force Hamming distance with the
    /// ratio test and, if configured, the mutual check.
    void match(const StereoFrame& previous, const StereoFrame& current, const RigidMotion* prediction,
               std::vector<Correspondence>& out, std::vector<std::pair<int, int>>* keypoint_indices = nullptr) {
        const auto t0 = std::chrono::steady_clock::now();
        pairs_.clear();
        if (!previous.keypoints.empty() && !current.keypoints.empty()) {
            if (prediction != nullptr)
                match_by_projection(previous, current, *prediction);
            else
                match_by_descriptor(previous, current);
        }
        out.clear();
        out.reserve(pairs_.size());
        for (const auto& [ip, ic] : pairs_) {
            const cv::KeyPoint& kp = previous.keypoints[static_cast<std::size_t>(ip)];
            const cv::KeyPoint& kc = current.keypoints[static_cast<std::size_t>(ic)];
            Correspondence c;
            c.u1 = kp.pt.x;
            c.v1 = kp.pt.y;
            c.depth1_m = previous.depth_m[static_cast<std::size_t>(ip)];
            c.u2 = kc.pt.x;
            c.v2 = kc.pt.y;
            c.octave = kc.octave;
            c.right_u2 = current.right_u[static_cast<std::size_t>(ic)];
            out.push_back(c);
        }
        if (keypoint_indices != nullptr) *keypoint_indices = pairs_;
        timings_.temporal_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }

    /// Timings of the last process() and match() calls.
    [[nodiscard]] const FrontendTimings& last_timings() const noexcept { return timings_; }
    /// The stereo camera.
    [[nodiscard]] const StereoCamera& camera() const noexcept { return camera_; }
    /// The configuration.
    [[nodiscard]] const OrbFrontendConfig& config() const noexcept { return config_; }

private:
    static const cv::Mat& to_gray(const cv::Mat& image, cv::Mat& buffer) {
        if (image.type() == CV_8UC1) return image;
        if (image.type() == CV_8UC3) {
            cv::cvtColor(image, buffer, cv::COLOR_BGR2GRAY);
            return buffer;
        }
        throw InvalidArgument("StereoOrbFrontend: expected an 8-bit grey or BGR image, got OpenCV type " +
                              std::to_string(image.type()));
    }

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

    /// ORB-SLAM2's ComputeStereoMatches on the last extracted pair.
    void stereo_match(StereoFrame& frame, const cv::Mat& right_descriptors) {
        const std::size_t n = frame.keypoints.size();
        frame.right_u.assign(n, std::numeric_limits<float>::quiet_NaN());
        frame.depth_m.assign(n, 0.0f);
        const int rows = left_pyramid_[0].rows;
        // Right keypoints indexed by every image row within +-2 * scale^octave of theirs.
        row_index_.resize(static_cast<std::size_t>(rows));
        for (auto& r : row_index_) r.clear();
        for (std::size_t i = 0; i < right_keypoints_.size(); ++i) {
            const cv::KeyPoint& k = right_keypoints_[i];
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
                const cv::KeyPoint& kr = right_keypoints_[static_cast<std::size_t>(j)];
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
            const cv::Mat& il = left_pyramid_[static_cast<std::size_t>(level)];
            const cv::Mat& ir = right_pyramid_[static_cast<std::size_t>(level)];
            const int sul = static_cast<int>(std::lround(ul / s));
            const int svl = static_cast<int>(std::lround(kl.pt.y / s));
            const int sur0 = static_cast<int>(std::lround(right_keypoints_[static_cast<std::size_t>(best_j)].pt.x / s));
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
        const double threshold = 1.5 * 1.4 * detail::median_in_place(sad_values_);
        for (const auto& [v, i] : sad_of_)
            if (v > threshold) {
                frame.right_u[static_cast<std::size_t>(i)] = std::numeric_limits<float>::quiet_NaN();
                frame.depth_m[static_cast<std::size_t>(i)] = 0.0f;
            }
    }

    /// Brute force over all pairs in one pass: best and second best current keypoint per previous
    /// keypoint (ratio test), best previous keypoint per current keypoint (mutual check).
    void match_by_descriptor(const StereoFrame& previous, const StereoFrame& current) {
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
            pairs_.emplace_back(ip, ic);
        }
    }

    void match_by_projection(const StereoFrame& previous, const StereoFrame& current, const RigidMotion& motion) {
        const int width = camera_.width_px > 0 ? camera_.width_px : left_pyramid_.empty() ? 0 : left_pyramid_[0].cols;
        const int height = camera_.height_px > 0 ? camera_.height_px : left_pyramid_.empty() ? 0 : left_pyramid_[0].rows;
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
                pairs_.emplace_back(best_prev_[ic], static_cast<int>(ic));
        std::sort(pairs_.begin(), pairs_.end());
    }

    StereoCamera camera_;
    OrbFrontendConfig config_;
    std::vector<float> scale_;
    std::vector<int> per_level_;
    std::array<int, detail::kOrbHalfPatch + 1> disc_half_width_{};
    cv::Ptr<cv::ORB> orb_;
    FrontendTimings timings_;
    // Buffers reused between calls.
    cv::Mat gray_left_, gray_right_;
    std::vector<cv::Mat> left_pyramid_, right_pyramid_;
    std::vector<cv::KeyPoint> right_keypoints_, level_kps_, cell_kps_;
    std::vector<int> cell_count_;
    std::vector<std::vector<int>> row_index_, grid_;
    std::vector<std::pair<int, int>> sad_of_;
    std::vector<int> sad_values_, best_prev_, best_dist_, row_dist_;
    std::vector<std::array<int, 3>> row_best_;
    std::vector<std::pair<int, int>> pairs_;
};

/// Two consecutive frames of StereoOrbFrontend with their correspondences and the object boxes of
/// the current frame: the unit the core's pipeline consumes through FrontendTraits.
struct StereoFramePair {
    const StereoFrame* previous = nullptr;     ///< frame t-1 (owned elsewhere)
    const StereoFrame* current = nullptr;      ///< frame t (owned elsewhere)
    std::vector<Correspondence> correspondences;  ///< from StereoOrbFrontend::match
    std::vector<ObjectBox> boxes;              ///< detections in the current left image
    StereoCamera camera;                       ///< the rectified stereo camera
    GrayImageView current_left;                ///< current left image (for e_I); may be empty
};

}  // namespace mlpslam::opencv

namespace mlpslam {

/// StereoFramePair through the core's frontend concept.
template <>
struct FrontendTraits<opencv::StereoFramePair> {
    /// The pair's camera.
    static StereoCamera camera(const opencv::StereoFramePair& f) { return f.camera; }
    /// Copies the correspondences.
    static void correspondences(const opencv::StereoFramePair& f, std::vector<Correspondence>& out) {
        out.assign(f.correspondences.begin(), f.correspondences.end());
    }
    /// Copies the boxes.
    static void boxes(const opencv::StereoFramePair& f, std::vector<ObjectBox>& out) {
        out.assign(f.boxes.begin(), f.boxes.end());
    }
    /// The current left image view.
    static GrayImageView left_image(const opencv::StereoFramePair& f) { return f.current_left; }
};

static_assert(FrontendFrame<opencv::StereoFramePair>);
static_assert(FrontendFrameWithImage<opencv::StereoFramePair>);

}  // namespace mlpslam
