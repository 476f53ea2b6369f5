// ErrorFeatureGenerator against values worked out by hand or with a second, independent formula.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <cmath>
#include <limits>
#include <vector>

using namespace mlpslam;

namespace {

const StereoCamera kCam{500.0, 500.0, 320.0, 240.0, 0.5, 640, 480};

ErrorFeature one(const ErrorFeatureGenerator& g, const RigidMotion& m, const Correspondence& c,
                 GrayImageView a = {}, GrayImageView b = {}) {
    ErrorFeature out;
    g.compute(kCam, m, a, b, std::span<const Correspondence>(&c, 1), std::span<ErrorFeature>(&out, 1));
    return out;
}

RigidMotion motion(double angle, Eigen::Vector3d axis, Eigen::Vector3d t) {
    RigidMotion m;
    m.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    m.translation = t;
    return m;
}

// Second formula for e_D: the epipolar line through the epipole e = K t and the image of p's
// point at infinity K R K^-1 p, as the cross product of the two homogeneous points.
double epipolar_by_two_points(const RigidMotion& m, double u1, double v1, double u2, double v2) {
    const Eigen::Matrix3d k = kCam.k();
    const Eigen::Vector3d e = k * m.translation;
    const Eigen::Vector3d inf = k * m.rotation * k.inverse() * Eigen::Vector3d(u1, v1, 1);
    const Eigen::Vector3d l = e.cross(inf);
    return std::abs(l.dot(Eigen::Vector3d(u2, v2, 1))) / std::hypot(l.x(), l.y());
}

}  // namespace

TEST_CASE("e_Re and e_D by hand: sideways translation") {
    const ErrorFeatureGenerator g;
    // p at the principal point, 10 m away; the camera moves so the point shifts by +1 m in x:
    // it projects to (320 + 500 * 1 / 10, 240) = (370, 240). q is 3 px right, 4 px down of that.
    const RigidMotion m = motion(0.0, Eigen::Vector3d::UnitZ(), {1.0, 0.0, 0.0});
    const Correspondence c{320.0f, 240.0f, 10.0f, 373.0f, 244.0f, 0};
    const ErrorFeature f = one(g, m, c);
    CHECK(f.reprojection_px2 == Approx(25.0));
    // Pure x translation: epipolar lines are the image rows, so e_D is the row offset, 4 px.
    CHECK(f.epipolar_px == Approx(4.0));
    CHECK(f.flags == kErrorFlagNone);
}

TEST_CASE("e_D equals the two-point epipolar line formula for general motions") {
    const ErrorFeatureGenerator g;
    Rng rng(3);
    for (int trial = 0; trial < 50; ++trial) {
        const RigidMotion m = motion(rng.uniform(-0.2, 0.2), {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)},
                                     {rng.uniform(-1, 1), rng.uniform(-0.3, 0.3), rng.uniform(-1, 1)});
        const Correspondence c{static_cast<float>(rng.uniform(0, 640)), static_cast<float>(rng.uniform(0, 480)),
                               static_cast<float>(rng.uniform(3, 60)),  static_cast<float>(rng.uniform(0, 640)),
                               static_cast<float>(rng.uniform(0, 480)), 0};
        const ErrorFeature f = one(g, m, c);
        CHECK(f.epipolar_px == Approx(epipolar_by_two_points(m, c.u1, c.v1, c.u2, c.v2)).epsilon(1e-4).margin(1e-4));
        // A static point (q = exact reprojection) has both errors ~0.
        const Eigen::Vector3d y = m * kCam.back_project(c.u1, c.v1, c.depth1_m);
        if (y.z() > 0.5) {
            const Eigen::Vector2d q = kCam.project(y);
            Correspondence s = c;
            s.u2 = static_cast<float>(q.x());
            s.v2 = static_cast<float>(q.y());
            const ErrorFeature fs = one(g, m, s);
            CHECK(fs.reprojection_px2 < 1e-4);
            CHECK(fs.epipolar_px < 1e-2);
        }
    }
}

TEST_CASE("pure rotation: e_D is 0 and flagged, e_Re follows the infinite homography at any depth") {
    const ErrorFeatureGenerator g;
    const RigidMotion m = motion(0.04, Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero());
    const Eigen::Matrix3d h = kCam.k() * m.rotation * kCam.k().inverse();
    const Eigen::Vector3d hp = h * Eigen::Vector3d(200, 150, 1);
    const double pu = hp.x() / hp.z(), pv = hp.y() / hp.z();
    for (float depth : {2.0f, 10.0f, 80.0f}) {
        const Correspondence c{200.0f, 150.0f, depth, 210.0f, 140.0f, 0};
        const ErrorFeature f = one(g, m, c);
        CHECK(f.epipolar_px == 0.0f);
        CHECK((f.flags & kEpipolarUndefined) != 0);
        CHECK(std::isfinite(f.reprojection_px2));
        CHECK(f.reprojection_px2 == Approx((pu - 210) * (pu - 210) + (pv - 140) * (pv - 140)).epsilon(1e-5));
    }
}

TEST_CASE("point behind the camera, missing depth, non-finite input, broken motion") {
    const ErrorFeatureGenerator g;
    // Moving the camera 20 m forward puts a point 10 m ahead 10 m behind it.
    const RigidMotion forward = motion(0.0, Eigen::Vector3d::UnitZ(), {0.0, 0.0, -20.0});
    const ErrorFeature behind = one(g, forward, {300.0f, 200.0f, 10.0f, 300.0f, 200.0f, 0});
    CHECK((behind.flags & kBehindCamera) != 0);
    CHECK(behind.reprojection_px2 == g.config().max_reprojection_px2);
    CHECK(std::isfinite(behind.epipolar_px));

    const RigidMotion m = motion(0.01, Eigen::Vector3d::UnitY(), {0.1, 0.0, 1.0});
    for (float bad_depth : {0.0f, -3.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        const ErrorFeature f = one(g, m, {300.0f, 200.0f, bad_depth, 305.0f, 202.0f, 0});
        CHECK((f.flags & kNoDepth) != 0);
        CHECK(f.reprojection_px2 == 0.0f);
        CHECK(std::isfinite(f.epipolar_px));
    }
    const ErrorFeature nan_pixel = one(g, m, {std::numeric_limits<float>::quiet_NaN(), 200.0f, 5.0f, 305.0f, 202.0f, 0});
    CHECK(nan_pixel.flags == kInvalidInput);
    CHECK(nan_pixel.reprojection_px2 == 0.0f);

    RigidMotion broken = m;
    broken.rotation(1, 1) = std::numeric_limits<double>::quiet_NaN();
    CHECK(one(g, broken, {300.0f, 200.0f, 5.0f, 305.0f, 202.0f, 0}).flags == kInvalidInput);
    RigidMotion scaled = m;
    scaled.rotation *= 2.0;
    CHECK(one(g, scaled, {300.0f, 200.0f, 5.0f, 305.0f, 202.0f, 0}).flags == kInvalidInput);
}

TEST_CASE("translation below the threshold is treated as none") {
    const ErrorFeatureGenerator g(ErrorFeatureConfig{1, ReprojectionDirection::PreviousToCurrent, 1e-3, 1e8f});
    const ErrorFeature f = one(g, motion(0.0, Eigen::Vector3d::UnitZ(), {1e-4, 0, 0}), {300, 200, 5, 301, 203, 0});
    CHECK(f.epipolar_px == 0.0f);
    CHECK((f.flags & kEpipolarUndefined) != 0);
    CHECK_THROWS_AS(ErrorFeatureGenerator(ErrorFeatureConfig{-1}), InvalidArgument);
    CHECK_THROWS_AS(ErrorFeatureGenerator(ErrorFeatureConfig{1, ReprojectionDirection::PreviousToCurrent, -1.0}),
                    InvalidArgument);
}

TEST_CASE("current-to-previous direction uses the current stereo depth") {
    ErrorFeatureConfig cfg;
    cfg.direction = ReprojectionDirection::CurrentToPrevious;
    const ErrorFeatureGenerator g(cfg);
    const RigidMotion m = motion(0.0, Eigen::Vector3d::UnitZ(), {1.0, 0.0, 0.0});
    // q = (370, 240) at z2 = 10 m (disparity bf / z = 250 / 10 = 25 px) maps back to (320, 240);
    // p is 6 px left and 8 px up of that: e_Re = 100.
    Correspondence c{314.0f, 232.0f, 0.0f, 370.0f, 240.0f, 0, 345.0f};
    const ErrorFeature f = one(g, m, c);
    CHECK(f.reprojection_px2 == Approx(100.0));
    CHECK((f.flags & kNoDepth) == 0);
    c.right_u2 = std::numeric_limits<float>::quiet_NaN();
    CHECK((one(g, m, c).flags & kNoDepth) != 0);
}

TEST_CASE("e_I: patch mean of squared differences, bilinear, border clamped") {
    // I(x, y) = 10 x + y: bilinear interpolation reproduces it exactly inside the image.
    std::vector<std::uint8_t> pixels(20 * 10);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 20; ++x) pixels[static_cast<std::size_t>(y * 20 + x)] = static_cast<std::uint8_t>(10 * x + y);
    const GrayImageView img{pixels.data(), 20, 10, 20};
    const RigidMotion m = motion(0.0, Eigen::Vector3d::UnitZ(), {1.0, 0.0, 0.0});

    SECTION("single pixel (r = 0, the paper's form)") {
        const ErrorFeatureGenerator g(ErrorFeatureConfig{0});
        const ErrorFeature f = one(g, m, {3.25f, 4.5f, 5.0f, 5.75f, 4.5f, 0}, img, img);
        CHECK(f.intensity == Approx(25.0 * 25.0));  // 10 * (5.75 - 3.25) = 25 grey levels
        CHECK((f.flags & kIntensityAtBorder) == 0);
    }
    SECTION("3x3 patch inside the image") {
        const ErrorFeatureGenerator g;  // r = 1
        const ErrorFeature f = one(g, m, {5.0f, 5.0f, 5.0f, 6.0f, 6.0f, 0}, img, img);
        CHECK(f.intensity == Approx(11.0 * 11.0));  // every sample differs by 10 * 1 + 1
    }
    SECTION("3x3 patch at the left border") {
        const ErrorFeatureGenerator g;
        // p = (0.5, 0.5): column samples -0.5 (clamped to 0), 0.5, 1.5; q = (1.5, 0.5): 0.5, 1.5, 2.5.
        // Differences 10 * (0.5, 1, 1) = 5, 10, 10 in every row (rows clamp alike): mean of squares 75.
        const ErrorFeature f = one(g, m, {0.5f, 0.5f, 5.0f, 1.5f, 0.5f, 0}, img, img);
        CHECK(f.intensity == Approx(75.0));
        CHECK((f.flags & kIntensityAtBorder) != 0);
    }
    SECTION("a point far outside the image is clamped, finite, and flagged") {
        const ErrorFeatureGenerator g;
        const ErrorFeature f = one(g, m, {-100.0f, 500.0f, 5.0f, 1.0f, 1.0f, 0}, img, img);
        CHECK(std::isfinite(f.intensity));
        CHECK((f.flags & kIntensityAtBorder) != 0);
    }
    SECTION("no images: e_I is 0") {
        const ErrorFeatureGenerator g;
        CHECK(one(g, m, {5.0f, 5.0f, 5.0f, 6.0f, 6.0f, 0}).intensity == 0.0f);
    }
}

TEST_CASE("batch compute and the stage form agree") {
    const ErrorFeatureGenerator g;
    const RigidMotion m = motion(0.02, Eigen::Vector3d::UnitY(), {0.1, 0.0, 0.9});
    std::vector<Correspondence> pts;
    for (int i = 0; i < 40; ++i)
        pts.push_back({static_cast<float>(100 + 10 * i), 200.0f, static_cast<float>(5 + i), static_cast<float>(103 + 10 * i),
                       201.0f, 0});
    std::vector<ErrorFeature> batch(pts.size());
    g.compute(kCam, m, {}, {}, pts, batch);
    FrameData frame;
    frame.camera = kCam;
    frame.correspondences = pts;
    frame.coarse_motion = m;
    std::vector<ObjectBox> boxes{{ObjectClass::Car, 1, 1.0f, {250.0f, 150.0f, 400.0f, 250.0f}}};
    frame.boxes = boxes;
    DepthFilter filter;
    filter.process(frame);
    g.process(frame);
    std::size_t candidates = 0, outside = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        INFO("point " << i << " " << to_string(frame.labels[i]));
        if (frame.labels[i] == PointLabel::Candidate || frame.labels[i] == PointLabel::Background) {
            candidates += frame.labels[i] == PointLabel::Candidate;
            CHECK(frame.errors[i].reprojection_px2 == batch[i].reprojection_px2);
            CHECK(frame.errors[i].epipolar_px == batch[i].epipolar_px);
        } else {
            ++outside;  // outside every box: no errors
            CHECK(frame.errors[i].reprojection_px2 == 0.0f);
            CHECK(frame.errors[i].epipolar_px == 0.0f);
        }
    }
    CHECK(candidates > 0);
    CHECK(outside > 0);
}
