// The frontend adapters of docs/frontend_adapter.md: ORB-SLAM2's (examples/orbslam2/, compiled
// against stand-ins of its Frame and MapPoint) and the bundled StereoFramePair, both run through
// the same generic core code.

#include <catch2/catch.hpp>

#include <mlpslam/concepts.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/stages/depth_filter.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

// ---- the ORB-SLAM2 adapter of examples/orbslam2/, against stand-ins of ORB-SLAM2's Frame and
// MapPoint (tests/orbslam2_standin/: only the members the adapter reads) -------------------------
#include "orbslam2_adapter.hpp"
#include "two_frames.hpp"

static_assert(mlpslam::FrontendFrameWithView<mlpslam::orbslam2::OrbFramePair>);
static_assert(mlpslam::FrontendFrameWithPreviousImage<mlpslam::orbslam2::OrbFramePair>);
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

TEST_CASE("the ORB-SLAM2 adapter pairs shared map points and matches in-box keypoints without one", "[frontend][adapter]") {
    mlpslam::test::TwoFrames t;
    mlpslam::orbslam2::OrbFramePair pair;
    pair.last = &t.last;
    pair.current = &t.cur;
    pair.camera = mlpslam::orbslam2::camera_of(t.cur);
    pair.boxes.push_back(t.box);
    mlpslam::orbslam2::FramePairer pairer;
    pairer.pair(pair, mlpslam::RigidMotion::identity());

    REQUIRE(pair.correspondences.size() == 9);  // map points 2..9, then the twin
    REQUIRE(pair.current_keypoint.size() == 9);
    std::size_t by_map = 0;
    for (std::size_t k = 0; k < pair.correspondences.size(); ++k) {
        const auto& c = pair.correspondences[k];
        const int i = pair.current_keypoint[k];
        CHECK(c.u2 == t.cur.mvKeysUn[static_cast<std::size_t>(i)].pt.x);
        if (pair.by_map_point[k] == 0) {
            CHECK(i == 10);  // the twin
            CHECK(c.u1 == 150.0f);
            CHECK(c.depth1_m == 11.0f);
            continue;
        }
        ++by_map;
        const int id = static_cast<int>(std::lround((c.u2 - 102.0f) / 10.0f));
        CHECK(t.cur.mvpMapPoints[static_cast<std::size_t>(i)] == &t.map[static_cast<std::size_t>(id)]);
        CHECK(c.u1 == Approx(100.0f + 10 * id));
        CHECK(c.v2 == 51.0f);
        CHECK(c.octave == id % 3);
        CHECK(c.has_depth1() == (id != 9));
        CHECK(c.has_right_u2() == (id != 5));
    }
    CHECK(by_map == 8);
    // the same generic core code as any frontend: through the traits, the depth filter
    std::vector<mlpslam::Correspondence> points;
    const auto labels = depth_filter_labels(pair, points);
    REQUIRE(points.size() == 9);
    for (std::size_t i = 0; i < 8; ++i) {
        const int id = static_cast<int>(std::lround((points[i].u2 - 102.0f) / 10.0f));
        if (id > 7)
            CHECK(labels[i] == mlpslam::PointLabel::Outside);
        else if (id == 3)
            CHECK(labels[i] == mlpslam::PointLabel::Background);
        else
            CHECK(labels[i] == mlpslam::PointLabel::Candidate);
    }
    CHECK(labels[8] == mlpslam::PointLabel::Candidate);
    CHECK(mlpslam::FrontendTraits<mlpslam::orbslam2::OrbFramePair>::camera(pair).bf() == Approx(0.537 * 718.856).epsilon(1e-6));
    CHECK(pair.camera.width_px == 1241);

    SECTION("without boxes only the shared map points pair") {
        pair.boxes.clear();
        pairer.pair(pair, mlpslam::RigidMotion::identity());
        CHECK(pair.correspondences.size() == 8);
    }
    SECTION("a prior that moves the twin out of the search window leaves it unmatched") {
        mlpslam::RigidMotion prior;
        prior.translation = Eigen::Vector3d(1.0, 0, 0);  // 65 px at 11 m
        pairer.pair(pair, prior);
        CHECK(pair.correspondences.size() == 8);
    }
}

TEST_CASE("the ORB-SLAM2 adapter's motion between two poses is T_cur * T_last^-1", "[frontend][adapter]") {
    cv::Mat last = cv::Mat::eye(4, 4, CV_32F), cur = cv::Mat::eye(4, 4, CV_32F);
    last.at<float>(2, 3) = -1.0f;  // world-to-camera: the camera 1 m forward
    cur.at<float>(2, 3) = -2.5f;
    const auto m = mlpslam::orbslam2::motion_between(last, cur);
    REQUIRE(m);
    CHECK(m->translation.z() == Approx(-1.5));
    CHECK(m->rotation.isApprox(Eigen::Matrix3d::Identity()));
    CHECK_FALSE(mlpslam::orbslam2::motion_between(cv::Mat(), cur));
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
