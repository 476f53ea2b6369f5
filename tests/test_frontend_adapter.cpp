// The frontend adapter of docs/frontend_adapter.md: mock ORB-SLAM2-like Frame / MapPoint types
// plugged into the core through FrontendTraits, and the bundled StereoFramePair, both run
// through the same generic core code.

#include <catch2/catch.hpp>

#include <mlpslam/concepts.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/stages/depth_filter.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <unordered_map>
#include <vector>

// ---- stand-ins for ORB-SLAM2's classes (only the members the adapter reads) ------------------
namespace ORB_SLAM2 {
struct MapPoint {
    long unsigned int mnId = 0;
};
struct Frame {
    std::vector<cv::KeyPoint> mvKeysUn;      // undistorted left keypoints
    std::vector<float> mvuRight;             // right u, -1 when none
    std::vector<float> mvDepth;              // depth, -1 when none
    std::vector<MapPoint*> mvpMapPoints;     // nullptr when the keypoint has no map point
    float fx = 0, fy = 0, cx = 0, cy = 0, mb = 0, mbf = 0;
};
}  // namespace ORB_SLAM2

// ---- the adapter, exactly as in docs/frontend_adapter.md --------------------------------------
namespace myslam {
/// What the tracker hands to mlpslam for one frame: last and current frame plus the detections.
struct TrackedPair {
    const ORB_SLAM2::Frame* last = nullptr;
    const ORB_SLAM2::Frame* current = nullptr;
    std::vector<mlpslam::ObjectBox> boxes;
    int width_px = 0, height_px = 0;
};
}  // namespace myslam

template <>
struct mlpslam::FrontendTraits<myslam::TrackedPair> {
    static StereoCamera camera(const myslam::TrackedPair& p) {
        const ORB_SLAM2::Frame& f = *p.current;
        StereoCamera c;
        c.fx = f.fx;
        c.fy = f.fy;
        c.cx = f.cx;
        c.cy = f.cy;
        c.baseline_m = f.mb;
        c.width_px = p.width_px;
        c.height_px = p.height_px;
        return c;
    }
    // A correspondence is a map point seen in both frames.
    static void correspondences(const myslam::TrackedPair& p, std::vector<Correspondence>& out) {
        out.clear();
        std::unordered_map<const ORB_SLAM2::MapPoint*, std::size_t> in_last;
        for (std::size_t j = 0; j < p.last->mvpMapPoints.size(); ++j)
            if (p.last->mvpMapPoints[j] != nullptr) in_last.emplace(p.last->mvpMapPoints[j], j);
        for (std::size_t i = 0; i < p.current->mvpMapPoints.size(); ++i) {
            const auto it = in_last.find(p.current->mvpMapPoints[i]);
            if (p.current->mvpMapPoints[i] == nullptr || it == in_last.end()) continue;
            const cv::KeyPoint& k1 = p.last->mvKeysUn[it->second];
            const cv::KeyPoint& k2 = p.current->mvKeysUn[i];
            Correspondence c;
            c.u1 = k1.pt.x;
            c.v1 = k1.pt.y;
            c.depth1_m = p.last->mvDepth[it->second];  // -1 (none) reads as "no depth"
            c.u2 = k2.pt.x;
            c.v2 = k2.pt.y;
            c.octave = k2.octave;
            const float ur = p.current->mvuRight[i];
            c.right_u2 = ur >= 0 ? ur : std::numeric_limits<float>::quiet_NaN();
            out.push_back(c);
        }
    }
    static void boxes(const myslam::TrackedPair& p, std::vector<ObjectBox>& out) { out = p.boxes; }
};

static_assert(mlpslam::FrontendFrame<myslam::TrackedPair>);
static_assert(!mlpslam::FrontendFrameWithImage<myslam::TrackedPair>);
static_assert(mlpslam::FrontendFrameWithImage<mlpslam::opencv::StereoFramePair>);
static_assert(!mlpslam::FrontendFrame<ORB_SLAM2::Frame>);  // no specialisation, no frontend

namespace {

/// Generic core-side code: pulls one frame through the traits and runs the depth filter.
template <mlpslam::FrontendFrame F>
std::vector<mlpslam::PointLabel> depth_filter_labels(const F& frame, std::vector<mlpslam::Correspondence>& points) {
    using Traits = mlpslam::FrontendTraits<F>;
    std::vector<mlpslam::ObjectBox> boxes;
    Traits::correspondences(frame, points);
    Traits::boxes(frame, boxes);
    REQUIRE(Traits::camera(frame).is_valid());
    std::vector<mlpslam::PointLabel> labels(points.size());
    std::vector<int> box_of(points.size());
    mlpslam::DepthFilter{}.apply(points, boxes, labels, box_of);
    return labels;
}

}  // namespace

TEST_CASE("an ORB-SLAM2-like Frame/MapPoint pair plugs in through FrontendTraits", "[frontend][adapter]") {
    std::vector<ORB_SLAM2::MapPoint> map(12);
    for (std::size_t i = 0; i < map.size(); ++i) map[i].mnId = i;
    ORB_SLAM2::Frame last, cur;
    for (ORB_SLAM2::Frame* f : {&last, &cur}) {
        f->fx = f->fy = 718.856f;
        f->cx = 607.19f;
        f->cy = 185.22f;
        f->mb = 0.537f;
        f->mbf = f->mb * f->fx;
    }
    // Map points 0..9 seen in the last frame; 2..11 in the current one, in another order.
    // Points 0..7 lie in a box at 10 m, except 3 at 30 m (background of the box).
    for (int i = 0; i < 10; ++i) {
        last.mvKeysUn.emplace_back(cv::Point2f(100.0f + 10 * i, 50.0f), 31.0f);
        last.mvDepth.push_back(i == 3 ? 30.0f : (i == 9 ? -1.0f : 10.0f + 0.05f * i));
        last.mvuRight.push_back(last.mvDepth.back() > 0 ? 100.0f + 10 * i - last.mbf / last.mvDepth.back() : -1.0f);
        last.mvpMapPoints.push_back(&map[static_cast<std::size_t>(i)]);
    }
    for (int i = 11; i >= 2; --i) {
        cv::KeyPoint k(cv::Point2f(102.0f + 10 * i, 51.0f), 31.0f);
        k.octave = i % 3;
        cur.mvKeysUn.push_back(k);
        cur.mvuRight.push_back(i == 5 ? -1.0f : 90.0f + 10 * i);
        cur.mvDepth.push_back(i == 5 ? -1.0f : 10.0f);
        cur.mvpMapPoints.push_back(&map[static_cast<std::size_t>(i)]);
    }
    cur.mvKeysUn.emplace_back(cv::Point2f(5.0f, 5.0f), 31.0f);  // a keypoint without map point
    cur.mvuRight.push_back(-1.0f);
    cur.mvDepth.push_back(-1.0f);
    cur.mvpMapPoints.push_back(nullptr);

    myslam::TrackedPair pair{&last, &cur, {}, 1241, 376};
    mlpslam::ObjectBox box;
    box.object_class = mlpslam::ObjectClass::Car;
    box.box = {110.0f, 40.0f, 175.0f, 60.0f};  // holds the current pixels of map points 2..7
    pair.boxes.push_back(box);

    std::vector<mlpslam::Correspondence> points;
    const auto labels = depth_filter_labels(pair, points);
    REQUIRE(points.size() == 8);  // map points 2..9
    for (const auto& c : points) {
        const int id = static_cast<int>(std::lround((c.u2 - 102.0f) / 10.0f));
        CHECK(c.u1 == Approx(100.0f + 10 * id));
        CHECK(c.v2 == 51.0f);
        CHECK(c.octave == id % 3);
        CHECK(c.has_depth1() == (id != 9));
        CHECK(c.has_right_u2() == (id != 5));
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        const int id = static_cast<int>(std::lround((points[i].u2 - 102.0f) / 10.0f));
        if (id > 7)
            CHECK(labels[i] == mlpslam::PointLabel::Outside);
        else if (id == 3)
            CHECK(labels[i] == mlpslam::PointLabel::Background);
        else
            CHECK(labels[i] == mlpslam::PointLabel::Candidate);
    }
    CHECK(mlpslam::FrontendTraits<myslam::TrackedPair>::camera(pair).bf() == Approx(0.537 * 718.856).epsilon(1e-6));
}

TEST_CASE("StereoFramePair hands the frontend's matches to the same core code", "[frontend][adapter]") {
    mlpslam::opencv::StereoFramePair pair;
    pair.camera.fx = pair.camera.fy = 700;
    pair.camera.cx = 320;
    pair.camera.cy = 200;
    pair.camera.baseline_m = 0.5;
    for (int i = 0; i < 6; ++i) {
        mlpslam::Correspondence c;
        c.u1 = c.u2 = 50.0f + i;
        c.v1 = c.v2 = 60.0f;
        c.depth1_m = i == 0 ? 40.0f : 8.0f + 0.01f * i;
        pair.correspondences.push_back(c);
    }
    mlpslam::ObjectBox box;
    box.box = {40, 50, 70, 70};
    pair.boxes.push_back(box);
    const cv::Mat img(10, 10, CV_8UC1, cv::Scalar(3));
    pair.current_left = mlpslam::opencv::gray_view(img);
    std::vector<mlpslam::Correspondence> points;
    const auto labels = depth_filter_labels(pair, points);
    REQUIRE(points.size() == 6);
    CHECK(labels[0] == mlpslam::PointLabel::Background);
    for (std::size_t i = 1; i < 6; ++i) CHECK(labels[i] == mlpslam::PointLabel::Candidate);
    CHECK(mlpslam::FrontendTraits<mlpslam::opencv::StereoFramePair>::left_image(pair).at(2, 2) == 3);
}
