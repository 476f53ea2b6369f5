// Pose solver: SE(3) maps, residual Jacobians, P3P, and one property suite over synthetic scenes
// with exact poses for PoseOptimizer, P3pRansac and RobustPoseSolver.
#include "alloc_counter.hpp"
#include "pose_scene.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

using namespace mlpslam;
using mlpslam::test::make_pose_scene;
using mlpslam::test::PoseScene;
using mlpslam::test::PoseSceneOptions;
using mlpslam::test::rotation_error_rad;
using mlpslam::test::translation_error_m;

static_assert(PoseSolver<PoseOptimizer>);
static_assert(PoseSolver<RobustPoseSolver>);

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d random_unit(Rng& rng) {
    return Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
}

// A prior `t_m` metres and `r_rad` radians away from `truth`, in random directions.
RigidMotion perturbed(Rng& rng, const RigidMotion& truth, double t_m, double r_rad) {
    Twist d;
    d.head<3>() = random_unit(rng) * t_m;
    d.tail<3>() = random_unit(rng) * r_rad;
    RigidMotion m = left_perturbed(d, truth);
    m.translation = truth.translation + random_unit(rng) * t_m;  // exactly t_m away
    return m;
}

std::size_t count_flagged_outliers(const PoseScene& s, std::span<const std::uint8_t> inliers, std::size_t& total) {
    std::size_t flagged = 0;
    total = 0;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        if (s.outlier[i] == 0) continue;
        ++total;
        flagged += inliers[i] == 0;
    }
    return flagged;
}

bool same_bits(const RigidMotion& a, const RigidMotion& b) {
    return std::memcmp(a.rotation.data(), b.rotation.data(), sizeof(double) * 9) == 0 &&
           std::memcmp(a.translation.data(), b.translation.data(), sizeof(double) * 3) == 0;
}

}  // namespace

TEST_CASE("so3 and se3 exp/log round trips: random, near 0, near pi", "[pose]") {
    Rng rng(11);
    for (int k = 0; k < 500; ++k) {
        const Eigen::Vector3d phi = random_unit(rng) * rng.uniform(0.0, std::numbers::pi - 1e-3);
        CHECK((so3_log(so3_exp(phi)) - phi).norm() < 1e-12);
        const Eigen::Matrix3d r = so3_exp(phi);
        CHECK((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-14);
        Twist xi;
        xi.head<3>() = random_unit(rng) * rng.uniform(0.0, 10.0);
        xi.tail<3>() = phi;
        CHECK((se3_log(se3_exp(xi)) - xi).norm() < 1e-10);
        // J_l J_l^-1 = I, and the left Jacobian's defining property exp(phi + d) ~ exp(J d) exp(phi).
        CHECK((so3_left_jacobian(phi) * so3_left_jacobian_inverse(phi) - Eigen::Matrix3d::Identity()).norm() < 1e-10);
        const Eigen::Vector3d d = random_unit(rng) * 1e-6;
        CHECK((so3_exp(phi + d) - so3_exp(so3_left_jacobian(phi) * d) * r).norm() < 1e-11);
    }
    for (const double angle : {0.0, 1e-12, 1e-9, 1e-6, 0.999e-5, 1.001e-5, 1e-4}) {
        const Eigen::Vector3d phi = random_unit(rng) * angle;
        CHECK((so3_log(so3_exp(phi)) - phi).norm() <= 1e-15 + 1e-10 * angle);
        CHECK((so3_exp(phi) - (Eigen::Matrix3d::Identity() + skew(phi))).norm() <= angle * angle);
        Twist xi;
        xi << 1.0, -2.0, 0.5, phi;
        CHECK((se3_log(se3_exp(xi)) - xi).norm() < 1e-11);
    }
    for (const double gap : {1e-3, 1e-5, 1e-7, 1e-9, 0.0}) {
        const Eigen::Vector3d axis = random_unit(rng);
        const Eigen::Matrix3d r = so3_exp(axis * (std::numbers::pi - gap));
        const Eigen::Vector3d phi = so3_log(r);
        CHECK(std::abs(phi.norm() - (std::numbers::pi - gap)) < 1e-9);
        CHECK((so3_exp(phi) - r).norm() < 1e-9);  // at pi the axis may flip sign: same rotation
        CHECK(so3_left_jacobian_inverse(phi).allFinite());
        const RigidMotion t{r, Eigen::Vector3d(1.0, 2.0, 3.0)};
        const RigidMotion back = se3_exp(se3_log(t));
        CHECK((back.rotation - t.rotation).norm() < 1e-9);
        CHECK((back.translation - t.translation).norm() < 1e-7);
    }
}

TEST_CASE("stereo and mono residual Jacobians match central finite differences", "[pose]") {
    Rng rng(5);
    const PoseScene scene = make_pose_scene(rng, {.points = 50});
    const StereoCamera& cam = scene.camera;
    const double h = 1e-6;
    for (const Correspondence& c : scene.points) {
        const RigidMotion t = mlpslam::test::random_motion(rng, 1.0, 0.1);
        Eigen::Vector3d r3 = Eigen::Vector3d::Zero();
        StereoJacobian js = StereoJacobian::Zero();
        Eigen::Vector2d r2 = Eigen::Vector2d::Zero();
        MonoJacobian jm = MonoJacobian::Zero();
        const double ur = c.u2 - 5.0;
        const Eigen::Vector3d x = previous_point(cam, c);
        if (!stereo_residual(cam, t, x, c.u2, c.v2, ur, r3, &js)) continue;
        REQUIRE(mono_residual(cam, t, x, c.u2, c.v2, r2, &jm));
        CHECK((r3.head<2>() - r2).norm() < 1e-12);
        for (int k = 0; k < 6; ++k) {
            Twist d = Twist::Zero();
            d(k) = h;
            Eigen::Vector3d plus3 = Eigen::Vector3d::Zero(), minus3 = Eigen::Vector3d::Zero();
            Eigen::Vector2d plus2 = Eigen::Vector2d::Zero(), minus2 = Eigen::Vector2d::Zero();
            REQUIRE(stereo_residual(cam, left_perturbed(d, t), x, c.u2, c.v2, ur, plus3));
            REQUIRE(stereo_residual(cam, left_perturbed(-d, t), x, c.u2, c.v2, ur, minus3));
            REQUIRE(mono_residual(cam, left_perturbed(d, t), x, c.u2, c.v2, plus2));
            REQUIRE(mono_residual(cam, left_perturbed(-d, t), x, c.u2, c.v2, minus2));
            const Eigen::Vector3d fd3 = (plus3 - minus3) / (2 * h);
            const Eigen::Vector2d fd2 = (plus2 - minus2) / (2 * h);
            CHECK((fd3 - js.col(k)).norm() <= 1e-5 * (1.0 + js.col(k).norm()));
            CHECK((fd2 - jm.col(k)).norm() <= 1e-5 * (1.0 + jm.col(k).norm()));
        }
    }
    // A point moved behind the camera has no residual.
    Eigen::Vector3d r3;
    CHECK_FALSE(stereo_residual(cam, RigidMotion::identity(), Eigen::Vector3d(0, 0, -1), 0, 0, 0, r3));
}

TEST_CASE("the optimiser's structure-of-arrays normal equations equal sum J^T Omega J from the residuals", "[pose]") {
    Rng rng(9);
    const PoseScene scene = make_pose_scene(rng, {.points = 37, .noise_px = 2.0});
    const StereoCamera& cam = scene.camera;
    const OctaveInformation info(1.2);
    detail::PosePoints p;
    p.resize(scene.points.size());
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    double cost = 0.0;
    const RigidMotion t = mlpslam::test::random_motion(rng, 0.5, 0.05) * scene.truth;
    for (std::size_t i = 0; i < scene.points.size(); ++i) {
        const Correspondence& c = scene.points[i];
        const Eigen::Vector3d x = previous_point(cam, c);
        const bool stereo = is_stereo_for_pose(c);
        p.x[i] = x.x(), p.y[i] = x.y(), p.z[i] = x.z();
        p.u[i] = c.u2, p.v[i] = c.v2, p.u_right[i] = stereo ? c.right_u2 : 0.0;
        p.stereo[i] = stereo, p.information[i] = info(c.octave), p.active[i] = i % 5 != 0;
        p.huber_delta[i] = 1.0;
        if (p.active[i] == 0.0) continue;
        if (stereo) {
            Eigen::Vector3d r;
            StereoJacobian j;
            REQUIRE(stereo_residual(cam, t, c, r, &j));
            h += p.information[i] * j.transpose() * j;
            g += p.information[i] * j.transpose() * r;
            cost += p.information[i] * r.squaredNorm();
        } else {
            Eigen::Vector2d r;
            MonoJacobian j;
            REQUIRE(mono_residual(cam, t, c, r, &j));
            h += p.information[i] * j.transpose() * j;
            g += p.information[i] * j.transpose() * r;
            cost += p.information[i] * r.squaredNorm();
        }
    }
    const auto ne = detail::accumulate_pose_normal_equations<false>(p, cam, t, 1e-3);
    CHECK((ne.h - h).norm() <= 1e-10 * h.norm());
    CHECK((ne.g - g).norm() <= 1e-10 * (1.0 + g.norm()));
    CHECK(ne.cost == Approx(cost).epsilon(1e-12));
}

TEST_CASE("Lambda Twist P3P recovers the exact motion among its solutions", "[pose]") {
    Rng rng(3);
    std::array<RigidMotion, 4> solutions;
    for (int trial = 0; trial < 2000; ++trial) {
        const RigidMotion t = mlpslam::test::random_motion(rng, 5.0, 60.0 * kDeg);
        std::array<Eigen::Vector3d, 3> xs, ys;
        for (int i = 0; i < 3; ++i) {
            Eigen::Vector3d y;
            do {
                xs[i] = Eigen::Vector3d(rng.uniform(-20, 20), rng.uniform(-5, 5), rng.uniform(1, 80));
                y = t * xs[i];
            } while (y.z() < 0.5);
            ys[i] = y * rng.uniform(0.1, 3.0);  // any positive multiple of the ray
        }
        const int n = solve_p3p_lambda_twist(xs, ys, solutions);
        REQUIRE(n >= 1);
        REQUIRE(n <= 4);
        double best = std::numeric_limits<double>::infinity();
        for (int s = 0; s < n; ++s) {
            CHECK(solutions[s].is_valid(1e-9));
            best = std::min(best, translation_error_m(solutions[s], t) + rotation_error_rad(solutions[s], t));
        }
        CHECK(best < 1e-7);
    }
    // Collinear points and parallel rays have no solution.
    const std::array<Eigen::Vector3d, 3> line{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 6), Eigen::Vector3d(2, 0, 7)};
    const std::array<Eigen::Vector3d, 3> rays{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 0, 1), Eigen::Vector3d(0, 0.1, 1)};
    CHECK(solve_p3p_lambda_twist(line, rays, solutions) == 0);
    const std::array<Eigen::Vector3d, 3> same{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0.1, 1)};
    const std::array<Eigen::Vector3d, 3> tri{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 6), Eigen::Vector3d(0, 1, 7)};
    CHECK(solve_p3p_lambda_twist(tri, same, solutions) == 0);
}

TEST_CASE("pose property suite: noise-free scenes give the exact pose", "[pose]") {
    Rng rng(2024);
    PoseOptimizer optimizer;
    RobustPoseSolver robust;
    for (int scene_index = 0; scene_index < 20; ++scene_index) {
        const PoseScene s = make_pose_scene(rng, {.points = 300});
        const std::vector<std::uint8_t> use(s.points.size(), 1);
        const RigidMotion prior = perturbed(rng, s.truth, 0.5, 3.0 * kDeg);
        const PoseEstimate e = optimizer.solve(s.camera, s.points, use, prior);
        INFO("scene " << scene_index << ": " << e.failure_text());
        REQUIRE(e.ok);
        CHECK(e.start == PoseStart::Prior);
        CHECK(translation_error_m(e.motion, s.truth) < 1e-6);
        CHECK(rotation_error_rad(e.motion, s.truth) < 1e-6);
        CHECK(e.inliers == s.points.size());
        CHECK(e.mean_chi2 < 1e-6);
        const PoseEstimate r = robust.solve(s.camera, s.points, use, RigidMotion::identity());
        REQUIRE(r.ok);
        CHECK(translation_error_m(r.motion, s.truth) < 1e-6);
        CHECK(rotation_error_rad(r.motion, s.truth) < 1e-6);
    }
}

TEST_CASE("pose property suite: 1 px noise and 30 % gross outliers", "[pose]") {
    Rng rng(77);
    PoseOptimizer optimizer;
    RobustPoseSolver robust;
    RobustPoseSolverConfig always_config;
    always_config.min_prior_inlier_fraction = 1.0;  // the prior path never suffices: RANSAC every time
    RobustPoseSolver always_ransac(always_config);
    std::size_t ransac_started = 0;
    for (int scene_index = 0; scene_index < 20; ++scene_index) {
        const PoseScene s = make_pose_scene(rng, {.points = 500, .noise_px = 1.0, .outlier_fraction = 0.3});
        const std::vector<std::uint8_t> use(s.points.size(), 1);
        INFO("scene " << scene_index);
        auto check = [&](const PoseEstimate& e, std::span<const std::uint8_t> inliers, const char* what) {
            INFO(what << ": " << e.failure_text() << ", t err " << translation_error_m(e.motion, s.truth) << " m, r err "
                      << rotation_error_rad(e.motion, s.truth) / kDeg << " deg");
            REQUIRE(e.ok);
            CHECK(translation_error_m(e.motion, s.truth) < 0.01);
            CHECK(rotation_error_rad(e.motion, s.truth) < 0.1 * kDeg);
            std::size_t total = 0;
            const std::size_t flagged = count_flagged_outliers(s, inliers, total);
            CHECK(static_cast<double>(flagged) >= 0.95 * static_cast<double>(total));
            std::size_t good_inliers = 0;
            for (std::size_t i = 0; i < s.points.size(); ++i) good_inliers += s.outlier[i] == 0 && inliers[i] != 0;
            CHECK(static_cast<double>(good_inliers) >= 0.8 * static_cast<double>(s.points.size() - total));
            CHECK(e.inliers == static_cast<std::size_t>(std::count(inliers.begin(), inliers.end(), 1)));
        };
        const PoseEstimate e = optimizer.solve(s.camera, s.points, use, perturbed(rng, s.truth, 0.5, 3.0 * kDeg));
        check(e, optimizer.inliers(), "optimizer from a prior 0.5 m / 3 deg off");
        const PoseEstimate r = robust.solve(s.camera, s.points, use, RigidMotion::identity());
        check(r, robust.inliers(), "robust solver from identity");
        const PoseEstimate a = always_ransac.solve(s.camera, s.points, use, RigidMotion::identity());
        check(a, always_ransac.inliers(), "robust solver, RANSAC forced");
        CHECK(always_ransac.last_report().ransac_ran);
        CHECK(always_ransac.last_report().ransac.ok);
        ransac_started += a.start == PoseStart::Ransac;
    }
    CHECK(ransac_started > 0);
}

TEST_CASE("a prior far off (60 degrees) falls back to RANSAC and still finds the pose", "[pose]") {
    Rng rng(99);
    RobustPoseSolver robust;
    for (int scene_index = 0; scene_index < 5; ++scene_index) {
        const PoseScene s = make_pose_scene(rng, {.points = 400, .noise_px = 1.0, .outlier_fraction = 0.3});
        const std::vector<std::uint8_t> use(s.points.size(), 1);
        const RigidMotion prior{so3_exp(Eigen::Vector3d(0, 60.0 * kDeg, 0)) * s.truth.rotation, s.truth.translation};
        const PoseEstimate e = robust.solve(s.camera, s.points, use, prior);
        INFO("scene " << scene_index << ": " << e.failure_text() << " prior " << robust.last_report().prior.failure_text());
        REQUIRE(e.ok);
        CHECK(e.start == PoseStart::Ransac);
        CHECK(robust.last_report().ransac_ran);
        CHECK(translation_error_m(e.motion, s.truth) < 0.01);
        CHECK(rotation_error_rad(e.motion, s.truth) < 0.1 * kDeg);
    }
}

TEST_CASE("degenerate input is a reported failure with its reason, never a pose", "[pose]") {
    Rng rng(1);
    const PoseScene s = make_pose_scene(rng, {.points = 60});
    const RigidMotion initial = mlpslam::test::random_motion(rng, 0.2, 0.01);
    PoseOptimizer optimizer;
    RobustPoseSolver robust;
    auto expect_failure = [&](std::span<const Correspondence> pts, std::span<const std::uint8_t> use,
                              PoseFailure reason, const StereoCamera& cam, const RigidMotion& init) {
        for (int which = 0; which < 2; ++which) {
            const PoseEstimate e = which == 0 ? optimizer.solve(cam, pts, use, init) : robust.solve(cam, pts, use, init);
            const auto flags = which == 0 ? optimizer.inliers() : robust.inliers();
            INFO((which == 0 ? "optimizer" : "robust") << ": got " << e.failure_text() << ", want " << to_string(reason));
            CHECK_FALSE(e.ok);
            CHECK(e.inliers == 0);
            if (init.rotation.allFinite()) {
                CHECK(same_bits(e.motion, init));
            }
            CHECK(std::count(flags.begin(), flags.end(), 1) == 0);
            if (which == 0 || (reason != PoseFailure::SingularSystem && reason != PoseFailure::Implausible))
                CHECK(e.failure == reason);
            else
                CHECK(e.failure != PoseFailure::None);  // RANSAC may fail for its own reason there
        }
    };
    std::vector<std::uint8_t> use(s.points.size(), 1);
    SECTION("two points") {
        expect_failure(std::span(s.points).first(2), std::span(use).first(2), PoseFailure::TooFewPoints, s.camera,
                       initial);
    }
    SECTION("all points identical") {
        const std::vector<Correspondence> same(20, s.points[0]);
        const std::vector<std::uint8_t> u(20, 1);
        expect_failure(same, u, PoseFailure::SingularSystem, s.camera, initial);
    }
    SECTION("collinear points") {
        std::vector<Correspondence> line;
        for (int k = 0; k < 30; ++k) {
            const Eigen::Vector3d x(0.1 * k, 0.05 * k, 5.0 + 0.5 * k);
            const Eigen::Vector2d p1 = s.camera.project(x), p2 = s.camera.project(s.truth * x);
            Correspondence c;
            c.u1 = static_cast<float>(p1.x()), c.v1 = static_cast<float>(p1.y()), c.depth1_m = static_cast<float>(x.z());
            c.u2 = static_cast<float>(p2.x()), c.v2 = static_cast<float>(p2.y());
            line.push_back(c);
        }
        const std::vector<std::uint8_t> u(line.size(), 1);
        expect_failure(line, u, PoseFailure::SingularSystem, s.camera, initial);
    }
    SECTION("NaN pixels everywhere") {
        std::vector<Correspondence> bad = s.points;
        for (std::size_t i = 0; i < bad.size(); ++i) (i % 2 ? bad[i].u2 : bad[i].v1) = std::numeric_limits<float>::quiet_NaN();
        expect_failure(bad, use, PoseFailure::TooFewPoints, s.camera, initial);
    }
    SECTION("zero or negative depth everywhere") {
        std::vector<Correspondence> bad = s.points;
        for (std::size_t i = 0; i < bad.size(); ++i) bad[i].depth1_m = i % 2 ? 0.0f : -3.0f;
        expect_failure(bad, use, PoseFailure::TooFewPoints, s.camera, initial);
    }
    SECTION("use all zero") {
        const std::vector<std::uint8_t> none(s.points.size(), 0);
        expect_failure(s.points, none, PoseFailure::TooFewPoints, s.camera, initial);
    }
    SECTION("mismatched span sizes") {
        expect_failure(s.points, std::span(use).first(10), PoseFailure::InvalidInput, s.camera, initial);
    }
    SECTION("invalid camera or initial motion") {
        StereoCamera bad_camera = s.camera;
        bad_camera.baseline_m = 0.0;
        expect_failure(s.points, use, PoseFailure::InvalidInput, bad_camera, initial);
        RigidMotion nan_initial = initial;
        nan_initial.translation.x() = std::numeric_limits<double>::quiet_NaN();
        const PoseEstimate e = optimizer.solve(s.camera, s.points, use, nan_initial);
        CHECK_FALSE(e.ok);
        CHECK(e.failure == PoseFailure::InvalidInput);
    }
    SECTION("a motion beyond the plausibility bounds") {
        PoseOptimizerConfig config;
        config.max_translation_m = 0.01;
        PoseOptimizer strict(config);
        Rng r2(4);
        PoseScene far = make_pose_scene(r2, {.points = 100});
        far.truth.translation = far.truth.translation.normalized() * 2.0;
        const std::vector<std::uint8_t> u(far.points.size(), 1);
        const PoseEstimate e = strict.solve(far.camera, far.points, u, RigidMotion::identity());
        CHECK_FALSE(e.ok);
        CHECK(e.failure == PoseFailure::Implausible);
        CHECK(same_bits(e.motion, RigidMotion::identity()));
    }
}

TEST_CASE("points left out of the first round come back when they fit, every point's chi2 is reported", "[pose]") {
    Rng rng(8);
    const PoseScene s = make_pose_scene(rng, {.points = 200, .noise_px = 0.5});
    std::vector<std::uint8_t> use(s.points.size(), 1), start(s.points.size(), 1);
    for (std::size_t i = 0; i < start.size(); i += 3) start[i] = 0;
    use[7] = 0;
    PoseOptimizer optimizer;
    const PoseEstimate e = optimizer.solve(s.camera, s.points, use, s.truth, start);
    REQUIRE(e.ok);
    CHECK(e.inliers > 0.9 * 199);
    CHECK(optimizer.inliers()[3] == (optimizer.chi2()[3] <= (is_stereo_for_pose(s.points[3]) ? 7.815 : 5.991)));
    CHECK(optimizer.inliers()[7] == 0);
    CHECK(std::isnan(optimizer.chi2()[7]));
    std::size_t back = 0;
    for (std::size_t i = 0; i < start.size(); i += 3) back += optimizer.inliers()[i];
    CHECK(back > 0.8 * (start.size() / 3));
}

TEST_CASE("a warmed-up solve allocates nothing", "[pose]") {
    Rng rng(21);
    const PoseScene s = make_pose_scene(rng, {.points = 400, .noise_px = 1.0, .outlier_fraction = 0.3});
    const std::vector<std::uint8_t> use(s.points.size(), 1);
    PoseOptimizer optimizer;
    RobustPoseSolverConfig config;
    config.min_prior_inlier_fraction = 1.0;  // exercise the RANSAC path too
    RobustPoseSolver robust(config);
    P3pRansac ransac;
    (void)optimizer.solve(s.camera, s.points, use, RigidMotion::identity());
    (void)robust.solve(s.camera, s.points, use, RigidMotion::identity());
    (void)ransac.run(s.camera, s.points, use);
    const std::span<const Correspondence> fewer = std::span(s.points).first(300);
    const std::span<const std::uint8_t> fewer_use = std::span(use).first(300);
    mlpslam::test::CountAllocations count;
    const PoseEstimate a = optimizer.solve(s.camera, s.points, use, RigidMotion::identity());
    const PoseEstimate b = robust.solve(s.camera, s.points, use, RigidMotion::identity());
    const PoseEstimate c = robust.solve(s.camera, fewer, fewer_use, RigidMotion::identity());
    const P3pRansacResult d = ransac.run(s.camera, s.points, use);
    CHECK(count.count() == 0);
    CHECK(a.ok);
    CHECK(b.ok);
    CHECK(c.ok);
    CHECK(d.ok);
    CHECK(robust.last_report().ransac_ran);
}

TEST_CASE("seeded RANSAC is deterministic: same seed, identical pose bits", "[pose]") {
    Rng rng(31);
    const PoseScene s = make_pose_scene(rng, {.points = 300, .noise_px = 1.0, .outlier_fraction = 0.3});
    const std::vector<std::uint8_t> use(s.points.size(), 1);
    RobustPoseSolverConfig config;
    config.min_prior_inlier_fraction = 1.0;
    config.ransac.seed = 12345;
    RobustPoseSolver first(config), second(config);
    for (int k = 0; k < 3; ++k) {
        const PoseEstimate a = first.solve(s.camera, s.points, use, RigidMotion::identity());
        const PoseEstimate b = second.solve(s.camera, s.points, use, RigidMotion::identity());
        REQUIRE(a.ok);
        CHECK(same_bits(a.motion, b.motion));
        CHECK(same_bits(first.last_report().ransac.motion, second.last_report().ransac.motion));
        CHECK(first.last_report().ransac.iterations == second.last_report().ransac.iterations);
    }
    P3pRansacConfig rc;
    rc.seed = 7;
    P3pRansac r1(rc), r2(rc);
    const P3pRansacResult x = r1.run(s.camera, s.points, use), y = r2.run(s.camera, s.points, use);
    REQUIRE(x.ok);
    CHECK(same_bits(x.motion, y.motion));
    CHECK(x.inliers == y.inliers);
    CHECK(x.iterations < rc.max_iterations);  // adaptive: 70 % inliers need far fewer than the cap
}

TEST_CASE("pose configurations are validated", "[pose]") {
    PoseOptimizerConfig bad;
    bad.rounds = 0;
    CHECK_THROWS_AS(PoseOptimizer(bad), InvalidArgument);
    PoseOptimizerConfig bad_scale;
    bad_scale.scale_factor = 0.5;
    CHECK_THROWS_AS(PoseOptimizer(bad_scale), InvalidArgument);
    P3pRansacConfig bad_ransac;
    bad_ransac.confidence = 1.0;
    CHECK_THROWS_AS(P3pRansac(bad_ransac), InvalidArgument);
    CHECK(to_string(PoseFailure::TooFewPoints) == "too few points");
    PoseEstimate unspecified;
    CHECK(unspecified.failure_text() == "unspecified");
}

TEST_CASE("interpolate_pose and resample_poses: geodesic between samples, refusals", "[pose]") {
    RigidMotion a, b;
    a.translation = {1, 2, 3};
    b.rotation = so3_exp(Eigen::Vector3d(0, 0.4, 0));
    b.translation = {3, 2, 1};
    const RigidMotion half = interpolate_pose(a, b, 0.5);
    CHECK((half.translation - Eigen::Vector3d(2, 2, 2)).norm() < 1e-12);
    CHECK((so3_log(half.rotation) - Eigen::Vector3d(0, 0.2, 0)).norm() < 1e-12);
    CHECK((interpolate_pose(a, b, 0.0).matrix4() - a.matrix4()).norm() < 1e-12);
    CHECK((interpolate_pose(a, b, 1.0).matrix4() - b.matrix4()).norm() < 1e-12);
    // A constant-velocity trajectory sampled unevenly, resampled at other times: exact.
    auto at = [](double t) {
        RigidMotion m;
        m.rotation = so3_exp(Eigen::Vector3d(0.01 * t, 0.1 * t, 0));
        m.translation = Eigen::Vector3d(0.5 * t, 0, 12.0 * t);
        return m;
    };
    const std::vector<double> times{0.0, 0.11, 0.21, 0.31, 0.42};
    std::vector<RigidMotion> poses;
    for (double t : times) poses.push_back(at(t));
    const std::vector<double> query{-0.004, 0.103, 0.206, 0.309, 0.412, 0.43};
    const auto out = resample_poses(times, poses, query);
    REQUIRE(out.size() == query.size());
    for (std::size_t i = 0; i < query.size(); ++i) {
        INFO("query " << query[i]);
        CHECK((out[i].translation - at(query[i]).translation).norm() < 1e-9);
        CHECK(so3_log(out[i].rotation.transpose() * at(query[i]).rotation).norm() < 1e-6);
    }
    const std::vector<double> far{0.6};
    CHECK_THROWS_WITH(resample_poses(times, poses, far), Catch::Contains("query 0") && Catch::Contains("outside"));
    const std::vector<double> bad_times{0.0, 0.11, 0.11, 0.31, 0.42};
    CHECK_THROWS_WITH(resample_poses(bad_times, poses, query), Catch::Contains("time 2"));
    CHECK_THROWS_AS(resample_poses(std::span(times).first(4), poses, query), InvalidArgument);
    const std::vector<double> nan_query{std::numeric_limits<double>::quiet_NaN()};
    CHECK_THROWS_AS(resample_poses(times, poses, nan_query), InvalidArgument);
}

TEST_CASE("translation_sigma_m is the spread of the translation under 1 px noise, and large when only far points are seen",
          "[pose]") {
    // One geometry, many noise draws on the current observations (what the residual models), at
    // octave 0 (information 1 / px^2): the reported sigma of the weakest translation direction
    // must match the empirical spread of the left-perturbation twist's translation part.
    auto measure = [](double min_depth_m, double max_depth_m, double& reported, double& empirical) {
        Rng rng(77);
        const PoseScene clean =
            make_pose_scene(rng, {.points = 300, .min_depth_m = min_depth_m, .max_depth_m = max_depth_m, .max_octave = 0});
        const std::vector<std::uint8_t> use(clean.points.size(), 1);
        PoseOptimizerConfig unbounded;
        unbounded.max_translation_sigma_m = std::numeric_limits<double>::infinity();
        PoseOptimizer optimizer(unbounded);
        std::vector<Eigen::Vector3d> rho;
        std::vector<double> sigmas;
        for (int trial = 0; trial < 300; ++trial) {
            std::vector<Correspondence> noisy = clean.points;
            for (Correspondence& c : noisy) {
                c.u2 += static_cast<float>(rng.normal());
                c.v2 += static_cast<float>(rng.normal());
                if (c.has_right_u2()) c.right_u2 += static_cast<float>(rng.normal());
            }
            const PoseEstimate e = optimizer.solve(clean.camera, noisy, use, clean.truth);
            REQUIRE(e.ok);
            REQUIRE(std::isfinite(e.translation_sigma_m));
            sigmas.push_back(e.translation_sigma_m);
            rho.push_back(se3_log(e.motion * clean.truth.inverse()).head<3>());
        }
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& r : rho) mean += r;
        mean /= static_cast<double>(rho.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const auto& r : rho) cov += (r - mean) * (r - mean).transpose();
        cov /= static_cast<double>(rho.size() - 1);
        empirical = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues()(2));
        reported = median_in_place(std::span<double>(sigmas));
    };
    double near_reported = 0, near_empirical = 0, far_reported = 0, far_empirical = 0;
    measure(2.0, 30.0, near_reported, near_empirical);
    measure(150.0, 300.0, far_reported, far_empirical);
    INFO("near: reported " << near_reported << " m, empirical " << near_empirical << " m; far: reported " << far_reported
                           << " m, empirical " << far_empirical << " m");
    CHECK(near_reported / near_empirical > 0.75);
    CHECK(near_reported / near_empirical < 1.33);
    CHECK(far_reported / far_empirical > 0.75);
    CHECK(far_reported / far_empirical < 1.33);
    CHECK(near_reported < 0.01);               // a street of near points pins the translation to millimetres
    CHECK(far_reported > 20.0 * near_reported);  // points 150-300 m away barely constrain it
}

TEST_CASE("a scene that cannot constrain the translation is a reported failure, not a pose", "[pose]") {
    Rng rng(78);
    const PoseScene far = make_pose_scene(rng, {.points = 300, .min_depth_m = 150.0, .max_depth_m = 300.0, .noise_px = 0.5});
    const PoseScene near = make_pose_scene(rng, {.points = 300, .min_depth_m = 2.0, .max_depth_m = 30.0, .noise_px = 0.5});
    const std::vector<std::uint8_t> use(300, 1);
    PoseOptimizer optimizer;  // the default bound
    const PoseEstimate bad = optimizer.solve(far.camera, far.points, use, far.truth);
    INFO("far: " << bad.failure_text() << ", sigma " << bad.translation_sigma_m);
    CHECK_FALSE(bad.ok);
    CHECK(bad.failure == PoseFailure::TranslationUnobservable);
    CHECK(bad.failure_text() == "translation not observable");
    CHECK(bad.translation_sigma_m > optimizer.config().max_translation_sigma_m);  // the number is reported
    CHECK(same_bits(bad.motion, far.truth));                                      // the initial motion, unchanged
    const PoseEstimate good = optimizer.solve(near.camera, near.points, use, near.truth);
    REQUIRE(good.ok);
    CHECK(good.translation_sigma_m < optimizer.config().max_translation_sigma_m);
    // the robust solver (RANSAC after the prior) cannot invent the missing constraint either
    RobustPoseSolver robust;
    const PoseEstimate r = robust.solve(far.camera, far.points, use, RigidMotion::identity());
    CHECK_FALSE(r.ok);
    PoseOptimizerConfig bad_config;
    bad_config.max_translation_sigma_m = 0.0;
    CHECK_THROWS_AS(PoseOptimizer(bad_config), InvalidArgument);
}

TEST_CASE("a consensus on a mover that contradicts the measured motion model is refused for the model's own points",
          "[pose]") {
    Rng rng(2024);
    const StereoCamera cam{718.856, 718.856, 607.1928, 185.2157, 0.5372, 1241, 376};
    const RigidMotion ego{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, -1.0)};  // 10 m/s forward
    // a bus 9-13 m ahead crossing at 4 m/s: 0.4 m a frame, and more of its points than the world's
    const std::vector<Correspondence> points = mlpslam::test::two_motion_street(rng, cam, ego, 150, 250, {0.4, 0.0, 0.0});
    const std::vector<std::uint8_t> use(points.size(), 1);
    RobustPoseSolver solver;
    const PoseEstimate without = solver.solve(cam, points, use, ego);
    INFO("without the model: " << without.failure_text() << ", " << translation_error_m(without.motion, ego) << " m off");
    REQUIRE(without.ok);
    CHECK(translation_error_m(without.motion, ego) > 0.3);  // the bus taken for the world
    CHECK_FALSE(without.refused_contradicting_consensus);

    const PoseEstimate with = solver.solve(cam, points, use, ego, &ego);
    INFO("with the model: " << with.failure_text() << ", " << translation_error_m(with.motion, ego) << " m off");
    REQUIRE(with.ok);
    CHECK(with.refused_contradicting_consensus);
    CHECK(solver.last_report().contradicted_motion_model);
    CHECK(translation_error_m(with.motion, ego) < 0.02);
    std::size_t mover_inliers = 0;
    for (std::size_t i = 150; i < points.size(); ++i) mover_inliers += solver.inliers()[i];
    CHECK(mover_inliers == 0);

    // nothing but the bus in view: no pose, the reason said
    const std::vector<Correspondence> bus(points.begin() + 150, points.end());
    const std::vector<std::uint8_t> use_bus(bus.size(), 1);
    const PoseEstimate only_bus = solver.solve(cam, bus, use_bus, ego, &ego);
    CHECK_FALSE(only_bus.ok);
    CHECK(only_bus.failure == PoseFailure::ContradictsMotionModel);
    CHECK(only_bus.failure_text() == "contradicts the motion model");
    CHECK(only_bus.refused_contradicting_consensus);
}

TEST_CASE("a change of velocity a car can make is not refused: the same bits as without the model", "[pose]") {
    Rng rng(7);
    const StereoCamera cam{718.856, 718.856, 607.1928, 185.2157, 0.5372, 1241, 376};
    const RigidMotion ego{so3_exp(Eigen::Vector3d(0.0, 0.5 * kDeg, 0.0)), Eigen::Vector3d(0.02, 0.0, -0.9)};
    // braking at 1 g from 10 m/s: the model (last frame's velocity) 0.1 m ahead of the truth
    const RigidMotion model{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, -1.0)};
    const std::vector<Correspondence> points = mlpslam::test::two_motion_street(rng, cam, ego, 300, 0, {0.0, 0.0, 0.0});
    const std::vector<std::uint8_t> use(points.size(), 1);
    RobustPoseSolver solver;
    const PoseEstimate without = solver.solve(cam, points, use, model);
    const PoseEstimate with = solver.solve(cam, points, use, model, &model);
    REQUIRE(with.ok);
    CHECK_FALSE(with.refused_contradicting_consensus);
    CHECK_FALSE(solver.last_report().contradicted_motion_model);
    CHECK(same_bits(with.motion, without.motion));
    CHECK(translation_error_m(with.motion, ego) < 0.01);

    RobustPoseSolverConfig bad;
    bad.max_motion_model_deviation_m = 0.0;
    CHECK_THROWS_AS(RobustPoseSolver(bad), InvalidArgument);
    bad.max_motion_model_deviation_m = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(RobustPoseSolver(bad), InvalidArgument);
}
