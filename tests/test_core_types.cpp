// Core types, camera and geometry.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <cmath>
#include <limits>

using namespace mlpslam;

namespace {
Eigen::Matrix<double, 3, 4> kitti_p(double fx, double cx, double cy, double tx) {
    Eigen::Matrix<double, 3, 4> p;
    p << fx, 0, cx, tx, 0, fx, cy, 0, 0, 0, 1, 0;
    return p;
}
}  // namespace

TEST_CASE("object classes: KITTI names, COCO names, potentially dynamic") {
    CHECK(parse_object_class("Car") == ObjectClass::Car);
    CHECK(parse_object_class("Person_sitting") == ObjectClass::PersonSitting);
    CHECK(parse_object_class("person sitting") == ObjectClass::PersonSitting);
    CHECK(parse_object_class("TRAM") == ObjectClass::Tram);
    CHECK(parse_object_class("person") == ObjectClass::Pedestrian);
    CHECK(parse_object_class("DontCare") == ObjectClass::Unknown);
    CHECK_FALSE(parse_object_class("zebra").has_value());
    CHECK_FALSE(parse_object_class("").has_value());
    for (auto c : {ObjectClass::Car, ObjectClass::Van, ObjectClass::Truck, ObjectClass::Bus, ObjectClass::Tram,
                   ObjectClass::Pedestrian, ObjectClass::PersonSitting, ObjectClass::Cyclist}) {
        CHECK(is_potentially_dynamic(c));
        CHECK(parse_object_class(to_string(c)) == c);
    }
    CHECK_FALSE(is_potentially_dynamic(ObjectClass::Misc));
    CHECK_FALSE(is_potentially_dynamic(ObjectClass::Unknown));
}

TEST_CASE("bounding boxes: validity, containment, clipping") {
    const BoundingBox b{10, 20, 30, 60};
    CHECK(b.is_valid());
    CHECK(b.area() == Approx(800));
    CHECK(b.contains(10, 20));
    CHECK(b.contains(30, 60));
    CHECK_FALSE(b.contains(9.99f, 30));
    CHECK_FALSE(b.contains(std::numeric_limits<float>::quiet_NaN(), 30));
    CHECK_FALSE((BoundingBox{5, 5, 5, 10}.is_valid()));
    CHECK_FALSE((BoundingBox{0, 0, std::numeric_limits<float>::quiet_NaN(), 10}.is_valid()));
    const auto c = BoundingBox{-50, -10, 2000, 100}.clipped(1242, 375);
    CHECK(c.x_min == 0);
    CHECK(c.y_min == 0);
    CHECK(c.x_max == 1241);
    CHECK(c.is_valid());
    CHECK_FALSE(BoundingBox{2000, 10, 2100, 20}.clipped(1242, 375).is_valid());
}

TEST_CASE("labels: names and which are static") {
    CHECK(to_string(PointLabel::Background) == "background");
    CHECK(is_static(PointLabel::Outside));
    CHECK(is_static(PointLabel::Background));
    CHECK(is_static(PointLabel::Static));
    CHECK_FALSE(is_static(PointLabel::Dynamic));
    CHECK_FALSE(is_static(PointLabel::Candidate));
    Correspondence c;
    CHECK_FALSE(c.has_depth1());
    CHECK_FALSE(c.has_right_u2());
    c.depth1_m = std::numeric_limits<float>::infinity();
    CHECK_FALSE(c.has_depth1());
    c.depth1_m = 12.5f;
    c.right_u2 = 100.0f;
    CHECK(c.has_depth1());
    CHECK(c.has_right_u2());
}

TEST_CASE("stereo camera from KITTI projection matrices") {
    // KITTI raw 2011_09_26 P_rect_00 / P_rect_01.
    const auto p0 = kitti_p(721.5377, 609.5593, 172.854, 0.0);
    const auto p1 = kitti_p(721.5377, 609.5593, 172.854, -387.5744);
    const auto cam = StereoCamera::from_projection_matrices(p0, p1, 1242, 375);
    CHECK(cam.fx == Approx(721.5377));
    CHECK(cam.cy == Approx(172.854));
    CHECK(cam.baseline_m == Approx(387.5744 / 721.5377));
    CHECK(cam.bf() == Approx(387.5744));
    CHECK(cam.is_valid());
    CHECK(cam.depth_from_disparity(38.75744) == Approx(10.0));
    CHECK(cam.depth_from_disparity(0.0) == 0.0);

    const Eigen::Vector3d x = cam.back_project(700.0, 200.0, 15.0);
    CHECK(x.z() == Approx(15.0));
    const Eigen::Vector2d uv = cam.project(x);
    CHECK(uv.x() == Approx(700.0));
    CHECK(uv.y() == Approx(200.0));

    CHECK_THROWS_AS(StereoCamera::from_projection_matrices(p1, p0), InvalidArgument);  // negative baseline
    auto bad = p0;
    bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(StereoCamera::from_projection_matrices(bad, p1), InvalidArgument);
    CHECK_THROWS_AS(StereoCamera::from_projection_matrices(p0, kitti_p(700.0, 609.5593, 172.854, -387.0)),
                    InvalidArgument);
}

TEST_CASE("rigid motions compose and invert") {
    RigidMotion a;
    a.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    a.translation = {1, -2, 0.5};
    const RigidMotion id = a * a.inverse();
    CHECK((id.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    CHECK(id.translation.norm() < 1e-12);
    CHECK(a.rotation_angle_rad() == Approx(0.3));
    CHECK(a.is_valid());
    const Eigen::Vector3d x(3, 4, 5);
    CHECK(((a * a) * x - a * (a * x)).norm() < 1e-12);
    CHECK((RigidMotion::from_matrix3x4(a.matrix3x4()) * x - a * x).norm() < 1e-12);
    RigidMotion broken = a;
    broken.rotation(0, 0) += 0.1;
    CHECK_FALSE(broken.is_valid());
    broken = a;
    broken.translation.x() = std::numeric_limits<double>::infinity();
    CHECK_FALSE(broken.is_valid());
}

TEST_CASE("two-view geometry: skew, essential and fundamental satisfy the epipolar constraint") {
    const Eigen::Vector3d t(0.2, -0.1, 1.0), v(0.5, 0.3, -2.0);
    CHECK((skew(t) * v - t.cross(v)).norm() < 1e-12);
    RigidMotion m;
    m.rotation = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
    m.translation = t;
    StereoCamera cam{718.856, 718.856, 607.19, 185.22, 0.537, 1241, 376};
    const Eigen::Matrix3d f = fundamental_matrix(m, cam.k(), cam.k());
    for (const Eigen::Vector3d& x1 : {Eigen::Vector3d(1, 2, 10), Eigen::Vector3d(-3, 0.5, 25), Eigen::Vector3d(0, -1, 7)}) {
        const Eigen::Vector3d x2 = m * x1;
        const Eigen::Vector2d p = cam.project(x1), q = cam.project(x2);
        CHECK(std::abs(x2.normalized().dot(essential_matrix(m) * x1.normalized())) < 1e-12);
        CHECK(std::abs(Eigen::Vector3d(q.x(), q.y(), 1).dot(f * Eigen::Vector3d(p.x(), p.y(), 1))) < 1e-9);
    }
}

TEST_CASE("rng: fixed sequence, unbiased range, shuffle is a permutation") {
    Rng a(42), b(42), c(43);
    for (int i = 0; i < 100; ++i) {
        const auto x = a.next();
        CHECK(x == b.next());
        (void)c;
    }
    CHECK(Rng(42).next() != Rng(43).next());
    Rng r(7);
    std::size_t counts[3] = {0, 0, 0};
    for (int i = 0; i < 30000; ++i) ++counts[r.uniform_index(3)];
    for (auto n : counts) CHECK(n == Approx(10000).margin(400));
    double sum = 0, sum2 = 0;
    for (int i = 0; i < 20000; ++i) {
        const double z = r.normal();
        sum += z;
        sum2 += z * z;
    }
    CHECK(sum / 20000 == Approx(0).margin(0.03));
    CHECK(sum2 / 20000 == Approx(1).margin(0.05));
    std::vector<int> v{0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    r.shuffle(std::span<int>(v));
    std::vector<int> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    CHECK(sorted == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
}

TEST_CASE("feature batches: aligned padded rows, view, conversion from errors") {
    FeatureBatch b(3, 17);
    CHECK(b.stride() == 32);
    CHECK(reinterpret_cast<std::uintptr_t>(b.data()) % kSimdAlignment == 0);
    CHECK(reinterpret_cast<std::uintptr_t>(b.row(1).data()) % kSimdAlignment == 0);
    std::vector<ErrorFeature> e{{1, 2, 3, 0}, {4, 5, 6, 0}};
    to_feature_batch(e, b);
    CHECK(b.count() == 2);
    const FeatureView v = b;
    CHECK(v(kIntensityFeature, 1) == 4);
    CHECK(v(kEpipolarFeature, 0) == 2);
    CHECK(v(kReprojectionFeature, 1) == 6);
    FeatureBatch empty(3, 0);
    CHECK(empty.count() == 0);
    CHECK(empty.view().row(2).empty());
}
