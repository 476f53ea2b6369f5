// The filters inside ORB-SLAM2 (examples/orbslam2/orbslam2_hooks.cpp), compiled against stand-ins
// of ORB-SLAM2's Frame, KeyFrame and MapPoint (tests/orbslam2_standin/): which keypoints each mode
// takes out of the pose and the map, what a keyframe remembers, and that the hooks do nothing
// without filters. ORB-SLAM2 itself runs in the hidden [host] test.

#include <catch2/catch.hpp>

#include "mlpslam_orbslam2_hooks.h"
#include "orbslam2_filters.hpp"
#include "two_frames.hpp"

#include <mlpslam/error.hpp>
#include <mlpslam/opencv/image.hpp>

#include <opencv2/core.hpp>

#include <filesystem>
#include <vector>

namespace {

using mlpslam::FilterMode;
using mlpslam::orbslam2::Filters;
using mlpslam::orbslam2::FilterSettings;

mlpslam::orbslam2::FrameInput input_for(const mlpslam::test::TwoFrames& t, std::size_t index, std::uint8_t moving) {
    mlpslam::orbslam2::FrameInput in;
    in.index = index;
    in.boxes = {t.box};
    in.moving = {moving};
    return in;
}

std::size_t matched(const ORB_SLAM2::Frame& f) {
    std::size_t n = 0;
    for (auto* mp : f.mvpMapPoints) n += mp != nullptr;
    return n;
}

// Installs the filters for the hooks while in scope (a failed REQUIRE must not leave them installed).
struct Installed {
    explicit Installed(Filters& f) { mlpslam::orbslam2::install_filters(&f); }
    ~Installed() { mlpslam::orbslam2::install_filters(nullptr); }
    Installed(const Installed&) = delete;
    Installed& operator=(const Installed&) = delete;
};

const std::filesystem::path kModel = std::filesystem::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / "mlp_plus_kitti_0001_k1.txt";

}  // namespace

TEST_CASE("without filters installed every ORB-SLAM2 hook does nothing", "[orbslam2]") {
    mlpslam::test::TwoFrames t;
    const std::size_t before = matched(t.cur);
    mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
    mlpslam_orbslam2::refuse_local_map_matches(t.cur);
    CHECK(matched(t.cur) == before);
    CHECK_FALSE(mlpslam_orbslam2::refuses_keypoint(t.cur, 8));
    ORB_SLAM2::KeyFrame kf;
    mlpslam_orbslam2::remember_keyframe(t.cur, &kf);
    CHECK_FALSE(mlpslam_orbslam2::keyframe_refuses(&kf, 8));
}

TEST_CASE("none inside ORB-SLAM2 refuses nothing, boxdrop takes the box out of the pose and the map", "[orbslam2]") {
    mlpslam::test::TwoFrames t;
    SECTION("none") {
        Filters filters(FilterSettings{FilterMode::None, {}, {}, 0, true});
        const Installed installed_filters(filters);
        filters.begin_frame(input_for(t, 1, 1));
        const std::size_t before = matched(t.cur);
        mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
        mlpslam_orbslam2::refuse_local_map_matches(t.cur);
        CHECK(matched(t.cur) == before);
        for (int i = 0; i < t.cur.N; ++i) CHECK_FALSE(mlpslam_orbslam2::refuses_keypoint(t.cur, i));
        REQUIRE(filters.records().size() == 1);
        CHECK(filters.records()[0].correspondences == 8);  // shared map points only: none needs no box matches
        CHECK(filters.records()[0].refused == 0);
    }
    SECTION("boxdrop") {
        Filters filters(FilterSettings{FilterMode::BoxDrop, {}, {}, 0, true});
        const Installed installed_filters(filters);
        filters.begin_frame(input_for(t, 1, 0));
        mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
        // current keypoint k holds map point 11 - k for k < 10 (points 2..7 in the box)
        for (int k = 0; k < 10; ++k) {
            const int id = 11 - k;
            INFO("map point " << id);
            CHECK((t.cur.mvpMapPoints[static_cast<std::size_t>(k)] == nullptr) == (id >= 2 && id <= 7));
        }
        CHECK(mlpslam_orbslam2::refuses_keypoint(t.cur, 10));       // the in-box twin: no map point for it
        CHECK_FALSE(mlpslam_orbslam2::refuses_keypoint(t.cur, 11));  // outside every box
        // the local-map search gives a refused keypoint a map point again: taken out again
        t.cur.mvpMapPoints[4] = &t.map[7];
        t.cur.mvpMapPoints[10] = &t.map[0];
        mlpslam_orbslam2::refuse_local_map_matches(t.cur);
        CHECK(t.cur.mvpMapPoints[4] == nullptr);
        CHECK(t.cur.mvpMapPoints[10] == nullptr);
        // a keyframe made of the frame remembers it for the local mapping thread
        ORB_SLAM2::KeyFrame kf;
        kf.mnId = 3;
        mlpslam_orbslam2::remember_keyframe(t.cur, &kf);
        CHECK(mlpslam_orbslam2::keyframe_refuses(&kf, 10));
        CHECK(mlpslam_orbslam2::keyframe_refuses(&kf, 4));
        CHECK_FALSE(mlpslam_orbslam2::keyframe_refuses(&kf, 11));
        CHECK_FALSE(mlpslam_orbslam2::keyframe_refuses(&kf, 99));  // out of range: no
        ORB_SLAM2::KeyFrame other;
        other.mnId = 4;
        CHECK_FALSE(mlpslam_orbslam2::keyframe_refuses(&other, 10));  // never remembered
        CHECK(filters.keyframes() == 1);
        REQUIRE(filters.records().size() == 1);
        CHECK(filters.records()[0].box_matches == 1);  // the twin
        CHECK(filters.records()[0].refused_matched == 6);
    }
    SECTION("a second call for the same frame (TrackWithMotionModel failed, TrackReferenceKeyFrame) keeps one record") {
        Filters filters(FilterSettings{FilterMode::BoxDrop, {}, {}, 0, true});
        const Installed installed_filters(filters);
        filters.begin_frame(input_for(t, 1, 0));
        mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
        mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
        CHECK(filters.records().size() == 1);
    }
}

TEST_CASE("full inside ORB-SLAM2 puts unjudged in-box keypoints on probation", "[orbslam2]") {
    REQUIRE(std::filesystem::exists(kModel));
    mlpslam::test::TwoFrames t;
    Filters filters(FilterSettings{FilterMode::Full, kModel, {}, 0, true});
    const Installed installed_filters(filters);
    mlpslam::orbslam2::FrameInput in = input_for(t, 1, 0);
    const cv::Mat image(376, 1241, CV_8UC1, cv::Scalar(90));
    in.left = in.previous_left = mlpslam::opencv::gray_view(image);
    filters.begin_frame(std::move(in));
    mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
    REQUIRE(filters.records().size() == 1);
    const auto& r = filters.records()[0];
    CHECK(r.correspondences == 9);
    CHECK(r.candidates > 0);
    // the keypoint outside every box with no correspondence is kept; an unjudged in-box keypoint
    // with no map point may become one (probation), unlike boxdrop's
    CHECK_FALSE(mlpslam_orbslam2::refuses_keypoint(t.cur, 11));
    // a map point the local-map search gives to a keypoint on probation stays when the filters
    // have no recent verdict against it
    ORB_SLAM2::MapPoint fresh;
    fresh.mnId = 500;
    t.cur.mvKeysUn.emplace_back(cv::Point2f(160.0f, 45.0f), 31.0f);  // in the box, unjudged
    t.cur.mvDepth.push_back(9.0f), t.cur.mvuRight.push_back(120.0f), t.cur.mvbOutlier.push_back(false);
    t.cur.mvpMapPoints.push_back(nullptr);
    ++t.cur.N;
    // (a new keypoint: the frame's verdicts are recomputed by the boxes' rule for it)
    filters.begin_frame(input_for(t, 1, 0));
    t.cur.mvpMapPoints[12] = &fresh;
    mlpslam_orbslam2::refuse_local_map_matches(t.cur);
    CHECK(t.cur.mvpMapPoints[12] == &fresh);
    CHECK_FALSE(mlpslam_orbslam2::refuses_keypoint(t.cur, 12));

    SECTION("--no-probation refuses it from the map, as boxdrop does") {
        mlpslam::test::TwoFrames u;
        Filters strict(FilterSettings{FilterMode::Full, kModel, {}, 0, false});
        const Installed installed_strict(strict);
        strict.begin_frame(input_for(u, 1, 0));
        CHECK(mlpslam_orbslam2::refuses_keypoint(u.cur, 10));  // the twin, no pair judged this frame: refused
        ORB_SLAM2::Frame first = u.cur;  // a frame no pair judged (the first): the boxes' rule
        first.mnId = 99;
        CHECK(mlpslam_orbslam2::refuses_keypoint(first, 10));
        CHECK_FALSE(mlpslam_orbslam2::refuses_keypoint(first, 11));
    }
}

TEST_CASE("the filters inside ORB-SLAM2 refuse what they cannot do, naming it", "[orbslam2]") {
    CHECK_THROWS_AS(Filters(FilterSettings{FilterMode::Full, {}, {}, 0, true}), mlpslam::InvalidArgument);
    CHECK_THROWS_AS(Filters(FilterSettings{FilterMode::Full, "/nonexistent/model.txt", {}, 0, true}), mlpslam::DataError);
    CHECK_THROWS_AS(Filters(FilterSettings{FilterMode::Epipolar, {}, {}, 0, true}), mlpslam::InvalidArgument);
}

TEST_CASE("evidence over time inside ORB-SLAM2 follows its map points and is refused without a classifier",
          "[orbslam2][belief]") {
    FilterSettings boxdrop{FilterMode::BoxDrop, {}, {}, 0, true};
    boxdrop.belief.enabled = true;
    CHECK_THROWS_WITH(Filters(boxdrop), Catch::Contains("--belief") && Catch::Contains("boxdrop"));
    FilterSettings bad{FilterMode::Full, kModel, {}, 0, true};
    bad.belief.enabled = true;
    bad.belief.decay = 0.0f;
    CHECK_THROWS_AS(Filters(bad), mlpslam::InvalidArgument);

    REQUIRE(std::filesystem::exists(kModel));
    FilterSettings with{FilterMode::Full, kModel, {}, 0, true};
    with.belief.enabled = true;
    const cv::Mat image(376, 1241, CV_8UC1, cv::Scalar(90));
    // the same frame pair judged twice (TrackWithMotionModel, then TrackReferenceKeyFrame), with and
    // without the belief: the second call replaces the first one's evidence, so one record a frame
    // and the same verdicts as the single-frame filters on a first frame
    std::vector<bool> refused_with, refused_without;
    for (const bool belief : {true, false}) {
        mlpslam::test::TwoFrames t;
        FilterSettings s = with;
        s.belief.enabled = belief;
        Filters filters(s);
        const Installed installed_filters(filters);
        for (int call = 0; call < 2; ++call) {
            mlpslam::orbslam2::FrameInput in = input_for(t, 1, 0);
            in.left = in.previous_left = mlpslam::opencv::gray_view(image);
            filters.begin_frame(std::move(in));
            mlpslam_orbslam2::filter_tracked_frame(t.last, t.cur);
        }
        REQUIRE(filters.records().size() == 1);
        auto& out = belief ? refused_with : refused_without;
        for (int i = 0; i < t.cur.N; ++i) out.push_back(mlpslam_orbslam2::refuses_keypoint(t.cur, i));
    }
    CHECK(refused_with == refused_without);
}
