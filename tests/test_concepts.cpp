// Compile-time conformance of the stages and of user types to the concepts, and a foreign
// frontend plugged in through FrontendTraits without touching its classes.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <vector>

using namespace mlpslam;

static_assert(FrameStage<DepthFilter>);
static_assert(FrameStage<ErrorFeatureGenerator>);
static_assert(FrameStage<const ErrorFeatureGenerator>);
static_assert(!FrameStage<int>);

namespace {

// A classifier a user might write: dynamic when e_Re exceeds a threshold.
struct ReprojectionThreshold {
    float threshold_px2 = 10.0f;
    [[nodiscard]] std::size_t input_dims() const noexcept { return kErrorFeatureCount; }
    void classify(FeatureView x, std::span<std::uint8_t> labels) const noexcept {
        const auto e = x.row(kReprojectionFeature);
        for (std::size_t i = 0; i < e.size(); ++i) labels[i] = e[i] > threshold_px2 ? kDynamicClass : kStaticClass;
    }
    void dynamic_score(FeatureView x, std::span<float> scores) const noexcept {
        const auto e = x.row(kReprojectionFeature);
        for (std::size_t i = 0; i < e.size(); ++i) scores[i] = e[i];
    }
};
static_assert(PointClassifier<ReprojectionThreshold>);
static_assert(ScoringClassifier<ReprojectionThreshold>);

struct NoDims {
    void classify(FeatureView, std::span<std::uint8_t>) {}
};
static_assert(!PointClassifier<NoDims>);

struct IdentitySolver {
    PoseEstimate solve(const StereoCamera&, std::span<const Correspondence> points, std::span<const std::uint8_t> use,
                       const RigidMotion& initial) {
        PoseEstimate e;
        e.motion = initial;
        for (std::size_t i = 0; i < points.size(); ++i) e.inliers += use[i] != 0;
        e.ok = e.inliers >= 3;
        return e;
    }
};
static_assert(PoseSolver<IdentitySolver>);
static_assert(!PoseSolver<ReprojectionThreshold>);

}  // namespace

// ---- a foreign frontend, shaped like ORB-SLAM2's Frame, adapted without changing it ----
namespace orb_like {
struct KeyPoint {
    float x, y;
    int octave;
};
struct Frame {
    std::vector<KeyPoint> keys;
    std::vector<float> right_u;          // -1 when no stereo match (ORB-SLAM2's mvuRight)
    std::vector<int> previous_index;     // matched keypoint in the previous frame, -1 none
    const Frame* previous = nullptr;
    std::vector<float> depth;            // ORB-SLAM2's mvDepth
    float fx, fy, cx, cy, bf;
    struct Detection {
        int cls, id;
        float conf, x, y, w, h;
    };
    std::vector<Detection> detections;
};
}  // namespace orb_like

template <>
struct mlpslam::FrontendTraits<orb_like::Frame> {
    static StereoCamera camera(const orb_like::Frame& f) {
        return {f.fx, f.fy, f.cx, f.cy, f.bf / f.fx, 0, 0};
    }
    static void correspondences(const orb_like::Frame& f, std::vector<Correspondence>& out) {
        out.clear();
        for (std::size_t i = 0; i < f.keys.size(); ++i) {
            const int j = f.previous_index[i];
            if (j < 0 || f.previous == nullptr) continue;
            const auto& p = f.previous->keys[static_cast<std::size_t>(j)];
            Correspondence c{p.x, p.y, f.previous->depth[static_cast<std::size_t>(j)], f.keys[i].x, f.keys[i].y,
                             f.keys[i].octave};
            if (f.right_u[i] >= 0) c.right_u2 = f.right_u[i];
            out.push_back(c);
        }
    }
    static void boxes(const orb_like::Frame& f, std::vector<ObjectBox>& out) {
        out.clear();
        for (const auto& d : f.detections)
            out.push_back({d.cls == 0 ? ObjectClass::Pedestrian : ObjectClass::Car, d.id, d.conf,
                           {d.x, d.y, d.x + d.w, d.y + d.h}});
    }
};
static_assert(FrontendFrame<orb_like::Frame>);
static_assert(!FrontendFrameWithImage<orb_like::Frame>);
static_assert(!FrontendFrame<int>);

TEST_CASE("a foreign frontend frame feeds the depth filter through FrontendTraits") {
    orb_like::Frame prev{{{10, 10, 0}, {20, 10, 0}}, {-1, -1}, {-1, -1}, nullptr, {8.0f, 9.0f}, 500, 500, 320, 240, 250, {}};
    orb_like::Frame cur{{{11, 10, 1}, {21, 10, 0}, {300, 300, 0}}, {5.0f, -1, -1}, {0, 1, -1}, &prev, {8, 9, 0},
                        500, 500, 320, 240, 250, {{2, 7, 0.9f, 0, 0, 50, 50}}};
    std::vector<Correspondence> pts;
    std::vector<ObjectBox> boxes;
    FrontendTraits<orb_like::Frame>::correspondences(cur, pts);
    FrontendTraits<orb_like::Frame>::boxes(cur, boxes);
    const StereoCamera cam = FrontendTraits<orb_like::Frame>::camera(cur);
    REQUIRE(pts.size() == 2);
    CHECK(pts[0].right_u2 == 5.0f);
    CHECK_FALSE(pts[1].has_right_u2());
    CHECK(cam.baseline_m == Approx(0.5));
    FrameData frame;
    frame.camera = cam;
    frame.correspondences = pts;
    frame.boxes = boxes;
    DepthFilter().process(frame);
    CHECK(frame.labels[0] == PointLabel::Candidate);
    CHECK(frame.box_of_point[1] == 0);
}

TEST_CASE("a user classifier runs on a feature batch") {
    FeatureBatch x(3, 4);
    x(kReprojectionFeature, 1) = 50.0f;
    std::vector<std::uint8_t> labels(4);
    ReprojectionThreshold().classify(x, labels);
    CHECK(labels == std::vector<std::uint8_t>{0, 1, 0, 0});
}
