// Local bundle adjustment on Ceres: the SE(3) manifold and the cost Jacobians against finite
// differences, recovery of a perturbed street window, anchors, outliers, mono points, every
// refusal, determinism and the three Schur solvers.
#include "bundle_scene.hpp"

// Ceres' headers bring glog, whose CHECK macro would replace Catch's: include them first and
// let Catch define CHECK (docs/local_ba.md).
#include <mlpslam/ceres/local_ba.hpp>
#include <mlpslam/pose/se3.hpp>
#include <mlpslam/statistics.hpp>
#undef CHECK

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace mlpslam;
using mlpslam::test::BundleScene;
using mlpslam::test::BundleSceneOptions;
using mlpslam::test::make_bundle_scene;
using mlpslam::test::pose_errors;

static_assert(LocalBundleAdjuster<CeresLocalBundleAdjuster>);

namespace {

RigidMotion random_pose(Rng& rng) {
    Twist xi;
    for (int i = 0; i < 6; ++i) xi(i) = rng.uniform(-1.0, 1.0);
    return se3_exp(xi);
}

bool same_bytes(const std::vector<RigidMotion>& a, const std::vector<RigidMotion>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (std::memcmp(a[k].rotation.data(), b[k].rotation.data(), 9 * sizeof(double)) != 0 ||
            std::memcmp(a[k].translation.data(), b[k].translation.data(), 3 * sizeof(double)) != 0)
            return false;
    return true;
}

bool same_bytes(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t p = 0; p < a.size(); ++p)
        if (std::memcmp(a[p].data(), b[p].data(), 3 * sizeof(double)) != 0) return false;
    return true;
}

// Median error of the points within 15 m of the last keyframe (farther ones are known to metres
// only: stereo depth error grows as z^2), of all of them or of the `only` ones.
double median_near_point_error_m(const BundleScene& scene, const std::vector<Eigen::Vector3d>& estimate,
                                 const std::vector<std::uint8_t>* only = nullptr) {
    std::vector<double> e;
    for (std::size_t p = 0; p < scene.true_points.size(); ++p)
        if ((scene.true_poses.back() * scene.true_points[p]).z() < 15.0 && (only == nullptr || (*only)[p] != 0))
            e.push_back((estimate[p] - scene.true_points[p]).norm());
    REQUIRE(e.size() >= 20);
    return upper_median_in_place(std::span<double>(e));
}

}  // namespace

TEST_CASE("LeftSe3Manifold: Plus, Minus and their Jacobians are consistent", "[local_ba]") {
    Rng rng(11);
    const LeftSe3Manifold manifold;
    for (int trial = 0; trial < 20; ++trial) {
        double x[12], y[12];
        pose_to_block(random_pose(rng), x);
        pose_to_block(random_pose(rng), y);
        // Plus(x, Minus(y, x)) = y.
        double d[6], back[12];
        REQUIRE(manifold.Minus(y, x, d));
        REQUIRE(manifold.Plus(x, d, back));
        for (int i = 0; i < 12; ++i) CHECK(back[i] == Approx(y[i]).margin(1e-9));
        // PlusJacobian against central differences of Plus.
        Eigen::Matrix<double, 12, 6, Eigen::RowMajor> plus_j;
        REQUIRE(manifold.PlusJacobian(x, plus_j.data()));
        const double h = 1e-6;
        for (int c = 0; c < 6; ++c) {
            double dp[6] = {0, 0, 0, 0, 0, 0}, dm[6] = {0, 0, 0, 0, 0, 0}, xp[12], xm[12];
            dp[c] = h;
            dm[c] = -h;
            manifold.Plus(x, dp, xp);
            manifold.Plus(x, dm, xm);
            for (int r = 0; r < 12; ++r) CHECK(plus_j(r, c) == Approx((xp[r] - xm[r]) / (2 * h)).margin(1e-7));
        }
        // MinusJacobian against central differences of Minus(., x) along ambient directions on
        // the manifold (Minus is only defined there), and as a left inverse of PlusJacobian.
        Eigen::Matrix<double, 6, 12, Eigen::RowMajor> minus_j;
        REQUIRE(manifold.MinusJacobian(x, minus_j.data()));
        const Eigen::Matrix<double, 6, 6> product = minus_j * plus_j;
        CHECK((product - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff() < 1e-12);
        for (int c = 0; c < 6; ++c) {
            double dp[6] = {0, 0, 0, 0, 0, 0}, xp[12], mp[6];
            dp[c] = h;
            manifold.Plus(x, dp, xp);
            manifold.Minus(xp, x, mp);
            Eigen::Map<const Eigen::Matrix<double, 12, 1>> ambient_step(xp);
            Eigen::Map<const Eigen::Matrix<double, 12, 1>> base(x);
            const Eigen::Matrix<double, 6, 1> predicted = minus_j * (ambient_step - base) / h;
            for (int r = 0; r < 6; ++r) CHECK(predicted(r) == Approx(mp[r] / h).margin(1e-6));
        }
    }
}

TEST_CASE("ReprojectionCost: Jacobians through the manifold match pose/residuals.hpp and finite differences",
          "[local_ba]") {
    Rng rng(12);
    const StereoCamera camera{718.856, 718.856, 607.1928, 185.2157, 0.5372, 1241, 376};
    const LeftSe3Manifold manifold;
    for (int trial = 0; trial < 20; ++trial) {
        Twist xi;
        for (int i = 0; i < 3; ++i) xi(i) = rng.uniform(-2.0, 2.0);
        for (int i = 3; i < 6; ++i) xi(i) = rng.uniform(-0.2, 0.2);
        const RigidMotion pose = se3_exp(xi);
        const Eigen::Vector3d y(rng.uniform(-5, 5), rng.uniform(-2, 2), rng.uniform(4, 40));
        const Eigen::Vector3d x = pose.inverse() * y;
        const double sqrt_information = 1.0 / std::pow(1.2, trial % 4);
        StereoReprojectionCost stereo;
        MonoReprojectionCost mono;
        const double u = 600.0 + rng.uniform(-3, 3), v = 180.0 + rng.uniform(-3, 3), ur = 570.0;
        stereo.set(camera, u, v, ur, sqrt_information);
        mono.set(camera, u, v, 0.0, sqrt_information);
        double block[12], point[3] = {x.x(), x.y(), x.z()};
        pose_to_block(pose, block);
        const double* parameters[2] = {block, point};
        Eigen::Matrix<double, 12, 6, Eigen::RowMajor> plus_j;
        manifold.PlusJacobian(block, plus_j.data());

        Eigen::Vector3d r = Eigen::Vector3d::Zero();
        Eigen::Matrix<double, 3, 12, Eigen::RowMajor> jp;
        Eigen::Matrix<double, 3, 3, Eigen::RowMajor> jx;
        double* jacobians[2] = {jp.data(), jx.data()};
        REQUIRE(stereo.Evaluate(parameters, r.data(), jacobians));
        Eigen::Vector3d expected_r;
        StereoJacobian expected_j;
        REQUIRE(stereo_residual(camera, pose, x, u, v, ur, expected_r, &expected_j));
        CHECK((r - sqrt_information * expected_r).norm() < 1e-12);
        const Eigen::Matrix<double, 3, 6> tangent = jp * plus_j;
        CHECK((tangent - sqrt_information * expected_j).cwiseAbs().maxCoeff() < 1e-9 * expected_j.cwiseAbs().maxCoeff());
        // The point Jacobian against central differences.
        const double h = 1e-6;
        for (int c = 0; c < 3; ++c) {
            double pp[3] = {point[0], point[1], point[2]}, pm[3] = {point[0], point[1], point[2]};
            pp[c] += h;
            pm[c] -= h;
            const double* par_p[2] = {block, pp};
            const double* par_m[2] = {block, pm};
            Eigen::Vector3d rp = Eigen::Vector3d::Zero(), rm = Eigen::Vector3d::Zero();
            REQUIRE(stereo.Evaluate(par_p, rp.data(), nullptr));
            REQUIRE(stereo.Evaluate(par_m, rm.data(), nullptr));
            const Eigen::Vector3d numeric = (rp - rm) / (2 * h);
            for (int k = 0; k < 3; ++k) CHECK(jx(k, c) == Approx(numeric(k)).margin(1e-5));
        }

        Eigen::Vector2d rm2 = Eigen::Vector2d::Zero();
        Eigen::Matrix<double, 2, 12, Eigen::RowMajor> jpm;
        Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jxm;
        double* jacobians_mono[2] = {jpm.data(), jxm.data()};
        REQUIRE(mono.Evaluate(parameters, rm2.data(), jacobians_mono));
        CHECK((rm2 - sqrt_information * expected_r.head<2>()).norm() < 1e-12);
        const Eigen::Matrix<double, 2, 6> tangent_mono = jpm * plus_j;
        CHECK((tangent_mono - sqrt_information * expected_j.topRows<2>()).cwiseAbs().maxCoeff() <
              1e-9 * expected_j.cwiseAbs().maxCoeff());
        CHECK((jxm - jx.topRows<2>()).cwiseAbs().maxCoeff() < 1e-12);
        // The two 2-row halves carry the same rows and Jacobians, plus a zero row, and the whole chi2.
        StereoHalfCost<0> uv;
        StereoHalfCost<1> right;
        uv.set(camera, u, v, ur, sqrt_information);
        right.set(camera, u, v, ur, sqrt_information);
        Eigen::Vector2d r0 = Eigen::Vector2d::Zero(), r1 = Eigen::Vector2d::Zero();
        Eigen::Matrix<double, 2, 12, Eigen::RowMajor> jp0, jp1;
        Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jx0, jx1;
        double* j0[2] = {jp0.data(), jx0.data()};
        double* j1[2] = {jp1.data(), jx1.data()};
        REQUIRE(uv.Evaluate(parameters, r0.data(), j0));
        REQUIRE(right.Evaluate(parameters, r1.data(), j1));
        CHECK(r0 == r.head<2>());
        CHECK(r1(0) == r(2));
        CHECK(r1(1) == 0.0);
        const double scale = jp.cwiseAbs().maxCoeff() + jx.cwiseAbs().maxCoeff();
        CHECK((jp0 - jp.topRows<2>()).cwiseAbs().maxCoeff() <= 1e-14 * scale);
        CHECK((jx0 - jx.topRows<2>()).cwiseAbs().maxCoeff() <= 1e-14 * scale);
        CHECK((jp1.row(0) - jp.row(2)).cwiseAbs().maxCoeff() <= 1e-14 * scale);
        CHECK((jx1.row(0) - jx.row(2)).cwiseAbs().maxCoeff() <= 1e-14 * scale);
        CHECK(jp1.row(1).isZero(0.0));
        CHECK(jx1.row(1).isZero(0.0));
        CHECK(*uv.chi2_slot() == Approx(r.squaredNorm()));
        CHECK(*right.chi2_slot() == Approx(r.squaredNorm()));
        // Only the point block wanted (a constant pose): no write to the pose Jacobian.
        double* only_point[2] = {nullptr, jx.data()};
        CHECK(stereo.Evaluate(parameters, r.data(), only_point));
    }
    // A point behind the camera is not evaluable: Ceres rejects such a step.
    StereoReprojectionCost stereo;
    stereo.set(camera, 600, 180, 570, 1.0);
    double block[12], point[3] = {0.0, 0.0, -5.0};
    pose_to_block(RigidMotion::identity(), block);
    const double* parameters[2] = {block, point};
    double r[3];
    CHECK_FALSE(stereo.Evaluate(parameters, r, nullptr));
}

TEST_CASE("CeresLocalBundleAdjuster recovers a perturbed street window", "[local_ba]") {
    Rng rng(2026);
    BundleSceneOptions options;  // 8 keyframes, 2 fixed, 500 points, 1 px noise, 10 cm / 0.01 rad off
    options.point_perturbation_m = 0.3;
    BundleScene scene = make_bundle_scene(rng, options);
    const std::vector<RigidMotion> before = scene.problem.keyframe_poses;
    const auto errors_before = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
    const double point_error_before = median_near_point_error_m(scene, scene.problem.points_world);
    REQUIRE(errors_before.translation_m > 0.05);

    CeresLocalBundleAdjuster adjuster;
    const BundleResult result = adjuster.adjust(scene.problem);
    REQUIRE(result.ok);
    CHECK(result.failure.empty());
    CHECK(result.iterations > 0);
    CHECK(result.final_cost < 0.5 * result.initial_cost);
    CHECK(result.solve_ms > 0);
    REQUIRE(result.observation_inlier.size() == scene.problem.observations.size());
    const auto errors = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
    INFO("pose error before " << errors_before.translation_m << " m " << errors_before.rotation_rad << " rad, after "
                              << errors.translation_m << " m " << errors.rotation_rad << " rad");
    CHECK(errors.translation_m < 0.02);
    CHECK(errors.rotation_rad < 1e-3);
    const double point_error = median_near_point_error_m(scene, scene.problem.points_world);
    INFO("median near point error " << point_error_before << " m -> " << point_error << " m");
    CHECK(point_error < 0.3 * point_error_before);
    // With Gaussian noise about 5 % of the observations exceed the 95 % chi2 quantile.
    const auto inliers = static_cast<double>(
        std::count(result.observation_inlier.begin(), result.observation_inlier.end(), std::uint8_t{1}));
    CHECK(inliers / static_cast<double>(result.observation_inlier.size()) > 0.9);
    const CeresLocalBaReport& report = adjuster.last_report();
    CHECK(report.passes[0].ran);
    CHECK(report.passes[1].ran);
    CHECK(report.passes[0].observations == scene.problem.observations.size());
    CHECK(report.passes[1].observations + report.outliers_after_first_pass == report.passes[0].observations);
    // The anchors did not move, to the bit; every free keyframe did.
    for (std::size_t k = 0; k < before.size(); ++k) {
        const bool same = same_bytes(std::vector<RigidMotion>{before[k]}, std::vector<RigidMotion>{scene.problem.keyframe_poses[k]});
        CHECK(same == (scene.problem.keyframe_fixed[k] != 0));
    }
}

TEST_CASE("CeresLocalBundleAdjuster flags gross outliers and is not pulled by them", "[local_ba]") {
    Rng rng(7);
    BundleSceneOptions options;
    options.outlier_fraction = 0.1;
    BundleScene scene = make_bundle_scene(rng, options);
    CeresLocalBundleAdjuster adjuster;
    const BundleResult result = adjuster.adjust(scene.problem);
    REQUIRE(result.ok);
    std::size_t outliers = 0, flagged = 0, false_alarms = 0;
    for (std::size_t i = 0; i < scene.outlier.size(); ++i) {
        outliers += scene.outlier[i];
        flagged += scene.outlier[i] != 0 && result.observation_inlier[i] == 0;
        false_alarms += scene.outlier[i] == 0 && result.observation_inlier[i] == 0;
    }
    REQUIRE(outliers > 100);
    INFO(flagged << " of " << outliers << " outliers flagged, " << false_alarms << " false alarms of "
                 << scene.outlier.size() - outliers);
    CHECK(flagged == outliers);
    CHECK(static_cast<double>(false_alarms) < 0.1 * static_cast<double>(scene.outlier.size() - outliers));
    const auto errors = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
    INFO(errors.translation_m << " m " << errors.rotation_rad << " rad");
    CHECK(errors.translation_m < 0.02);
    CHECK(errors.rotation_rad < 1e-3);
    CHECK(adjuster.last_report().outliers_after_first_pass >= outliers * 9 / 10);
}

TEST_CASE("CeresLocalBundleAdjuster works with mono points", "[local_ba]") {
    SECTION("a mix: a third of the points seen mono only") {
        Rng rng(31);
        BundleSceneOptions options;
        options.mono_point_fraction = 0.33;
        options.point_perturbation_m = 0.3;
        BundleScene scene = make_bundle_scene(rng, options);
        std::vector<std::uint8_t> mono_point(scene.true_points.size(), 1);
        for (const BundleObservation& o : scene.problem.observations)
            if (o.is_stereo()) mono_point[o.point] = 0;
        const std::size_t mono_points = static_cast<std::size_t>(std::count(mono_point.begin(), mono_point.end(), 1));
        REQUIRE(mono_points > 100);
        const double before = median_near_point_error_m(scene, scene.problem.points_world, &mono_point);
        CeresLocalBundleAdjuster adjuster;
        REQUIRE(adjuster.adjust(scene.problem).ok);
        const double after = median_near_point_error_m(scene, scene.problem.points_world, &mono_point);
        INFO("near mono points' median error " << before << " m -> " << after << " m");
        CHECK(after < 0.5 * before);
        // A third of the points carry no depth: looser than the all-stereo window's 2 cm.
        const auto errors = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
        INFO("pose error " << errors.translation_m << " m " << errors.rotation_rad << " rad");
        CHECK(errors.translation_m < 0.04);
        CHECK(errors.rotation_rad < 1.5e-3);
    }
    SECTION("every observation mono: the anchors carry the scale") {
        Rng rng(32);
        BundleSceneOptions options;
        options.mono_point_fraction = 1.0;
        options.noise_px = 0.5;
        options.pose_perturbation_m = 0.05;
        BundleScene scene = make_bundle_scene(rng, options);
        for (const BundleObservation& o : scene.problem.observations) REQUIRE_FALSE(o.is_stereo());
        const auto errors_before = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
        CeresLocalBundleAdjuster adjuster;
        const BundleResult result = adjuster.adjust(scene.problem);
        REQUIRE(result.ok);
        CHECK(result.final_cost < result.initial_cost);
        const auto errors = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
        INFO("mono-only pose error " << errors_before.translation_m << " m -> " << errors.translation_m << " m, "
                                     << errors.rotation_rad << " rad");
        CHECK(errors.translation_m < 0.6 * errors_before.translation_m);
        CHECK(errors.rotation_rad < 2e-3);
    }
}

TEST_CASE("CeresLocalBundleAdjuster refuses malformed problems naming the entry", "[local_ba]") {
    Rng rng(5);
    BundleSceneOptions options;
    options.points = 60;
    options.keyframes = 4;
    options.fixed_keyframes = 1;
    const BundleScene scene = make_bundle_scene(rng, options);
    CeresLocalBundleAdjuster adjuster;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto refused = [&](auto&& spoil, const std::string& expected) {
        BundleProblem p = scene.problem;
        spoil(p);
        const BundleProblem copy = p;
        INFO("expected: " << expected);
        CHECK_THROWS_WITH(adjuster.adjust(p), Catch::Contains(expected));
        CHECK(same_bytes(p.keyframe_poses, copy.keyframe_poses));
        CHECK(same_bytes(p.points_world, copy.points_world));
    };
    refused([](BundleProblem& p) { p.observations[3].keyframe = 4; }, "observation 3 names keyframe 4");
    refused([](BundleProblem& p) { p.observations[7].point = 60; }, "observation 7 names point 60");
    refused([&](BundleProblem& p) { p.observations[2].u = nan; }, "observation 2 has a non-finite pixel");
    refused([&](BundleProblem& p) { p.observations[5].v = inf; }, "observation 5 has a non-finite pixel");
    refused([&](BundleProblem& p) { p.observations[4].right_u = inf; }, "observation 4 has an infinite right_u");
    refused([](BundleProblem& p) { p.observations[6].octave = -1; }, "observation 6 has octave -1");
    refused([&](BundleProblem& p) { p.keyframe_poses[2].translation.y() = nan; }, "keyframe 2 has a non-finite pose");
    refused([&](BundleProblem& p) { p.keyframe_poses[1].rotation(0, 1) = inf; }, "keyframe 1 has a non-finite pose");
    refused([](BundleProblem& p) { p.keyframe_poses[3].rotation *= 1.1; }, "keyframe 3 has a rotation");
    refused([&](BundleProblem& p) { p.points_world[9].z() = nan; }, "point 9 is not finite");
    refused([&](BundleProblem& p) { p.camera.fx = nan; }, "the camera is not valid");
    refused([&](BundleProblem& p) { p.camera.cy = inf; }, "the camera is not valid");
    refused([](BundleProblem& p) { p.camera.baseline_m = 0; }, "the camera is not valid");
    refused([](BundleProblem& p) { p.scale_factor = 0.5; }, "scale_factor");
    refused([](BundleProblem& p) { p.keyframe_fixed.pop_back(); }, "keyframe_fixed has 3 entries for 4 keyframes");

    auto declined = [&](auto&& spoil, const std::string& expected) {
        BundleProblem p = scene.problem;
        spoil(p);
        const BundleProblem copy = p;
        const BundleResult result = adjuster.adjust(p);
        CHECK_FALSE(result.ok);
        CHECK_THAT(result.failure, Catch::Contains(expected));
        CHECK(result.observation_inlier.size() == p.observations.size());
        CHECK(same_bytes(p.keyframe_poses, copy.keyframe_poses));
        CHECK(same_bytes(p.points_world, copy.points_world));
    };
    declined([](BundleProblem& p) { p.observations.clear(); }, "no observations");
    declined([](BundleProblem& p) { p.clear(); }, "no observations");
    declined([](BundleProblem& p) { std::fill(p.keyframe_fixed.begin(), p.keyframe_fixed.end(), 1); },
             "no free keyframe");
    declined([](BundleProblem& p) {  // every point behind every camera
        for (Eigen::Vector3d& x : p.points_world) x.z() = -100.0;
    }, "in front of its camera");

    // A threshold no observation meets: the first pass runs, then nothing is left; the problem is
    // restored from before the first pass.
    CeresLocalBaConfig strict;
    strict.chi2_stereo = 1e-12;
    strict.chi2_mono = 1e-12;
    CeresLocalBundleAdjuster strict_adjuster(strict);
    BundleProblem p = scene.problem;
    const BundleResult result = strict_adjuster.adjust(p);
    CHECK_FALSE(result.ok);
    CHECK_THAT(result.failure, Catch::Contains("every observation is an outlier"));
    CHECK(strict_adjuster.last_report().passes[0].ran);
    CHECK(same_bytes(p.keyframe_poses, scene.problem.keyframe_poses));
    CHECK(same_bytes(p.points_world, scene.problem.points_world));
}

TEST_CASE("CeresLocalBaConfig::validate names the bad setting", "[local_ba]") {
    auto bad = [](auto&& spoil, const std::string& expected) {
        CeresLocalBaConfig c;
        spoil(c);
        CHECK_THROWS_WITH(CeresLocalBundleAdjuster(c), Catch::Contains(expected));
    };
    bad([](CeresLocalBaConfig& c) { c.first_pass_iterations = 0; }, "first_pass_iterations");
    bad([](CeresLocalBaConfig& c) { c.second_pass_iterations = -1; }, "second_pass_iterations");
    bad([](CeresLocalBaConfig& c) { c.chi2_mono = 0; }, "chi2");
    bad([](CeresLocalBaConfig& c) { c.huber_delta_stereo = std::numeric_limits<double>::infinity(); }, "Huber");
    bad([](CeresLocalBaConfig& c) { c.min_depth_m = -1; }, "min_depth_m");
    bad([](CeresLocalBaConfig& c) { c.linear_solver = ceres::DENSE_QR; }, "linear_solver");
    bad([](CeresLocalBaConfig& c) { c.num_threads = 0; }, "num_threads");
    bad([](CeresLocalBaConfig& c) { c.initial_trust_region_radius = 0; }, "initial_trust_region_radius");
    CHECK_NOTHROW(CeresLocalBaConfig{}.validate());
}

TEST_CASE("CeresLocalBundleAdjuster is deterministic", "[local_ba]") {
    Rng rng(99);
    BundleSceneOptions options;
    options.outlier_fraction = 0.05;
    const BundleScene scene = make_bundle_scene(rng, options);
    BundleProblem a = scene.problem, b = scene.problem, c = scene.problem;
    CeresLocalBundleAdjuster first, second;
    const BundleResult ra = first.adjust(a);
    const BundleResult rb = second.adjust(b);
    const BundleProblem original = scene.problem;  // the same adjuster again below, after another problem
    Rng other(3);
    BundleProblem unrelated = make_bundle_scene(other, BundleSceneOptions{}).problem;
    REQUIRE(first.adjust(unrelated).ok);
    const BundleResult rc = first.adjust(c);
    REQUIRE(ra.ok);
    for (const BundleProblem* p : {&b, &c}) {
        CHECK(same_bytes(a.keyframe_poses, p->keyframe_poses));
        CHECK(same_bytes(a.points_world, p->points_world));
    }
    for (const BundleResult* r : {&rb, &rc}) {
        CHECK(r->observation_inlier == ra.observation_inlier);
        CHECK(std::memcmp(&r->final_cost, &ra.final_cost, sizeof(double)) == 0);
        CHECK(r->iterations == ra.iterations);
    }
    CHECK_FALSE(same_bytes(a.keyframe_poses, original.keyframe_poses));  // it did adjust
}

TEST_CASE("CeresLocalBundleAdjuster: the three Schur solvers agree", "[local_ba]") {
    Rng rng(44);
    BundleSceneOptions options;
    options.keyframes = 10;
    options.fixed_keyframes = 3;
    options.points = 800;
    const BundleScene scene = make_bundle_scene(rng, options);
    std::vector<BundleProblem> solved;
    for (const ceres::LinearSolverType type : {ceres::SPARSE_SCHUR, ceres::DENSE_SCHUR, ceres::ITERATIVE_SCHUR}) {
        CeresLocalBaConfig config;
        config.linear_solver = type;
        CeresLocalBundleAdjuster adjuster(config);
        BundleProblem p = scene.problem;
        const BundleResult result = adjuster.adjust(p);
        INFO("solver " << ceres::LinearSolverTypeToString(type));
        REQUIRE(result.ok);
        const auto errors = pose_errors(p.keyframe_poses, scene.true_poses);
        CHECK(errors.translation_m < 0.02);
        CHECK(errors.rotation_rad < 1e-3);
        solved.push_back(std::move(p));
    }
    // Dense and sparse factorise the same reduced system: the same estimate to rounding.
    const auto sparse_vs_dense = pose_errors(solved[1].keyframe_poses, solved[0].keyframe_poses);
    CHECK(sparse_vs_dense.translation_m < 1e-6);
    CHECK(sparse_vs_dense.rotation_rad < 1e-7);
    const auto sparse_vs_iterative = pose_errors(solved[2].keyframe_poses, solved[0].keyframe_poses);
    CHECK(sparse_vs_iterative.translation_m < 5e-3);
}

TEST_CASE("Split stereo residuals with JointHuberLoss equal one 3-row block with ceres::HuberLoss", "[local_ba]") {
    // The loss itself: the halves' rho[0] add up to Huber(s), both scaled by Huber'(s).
    const double delta = std::sqrt(kChi2Stereo95);
    const ceres::HuberLoss huber(delta);
    for (const double s : {0.0, 1.0, 7.0, 7.815, 8.0, 50.0, 1e6}) {
        const double slot = s;
        JointHuberLoss a, b;
        a.set(&slot, delta);
        b.set(&slot, delta);
        double ra[3], rb[3], rh[3];
        a.Evaluate(0.3 * s, ra);
        b.Evaluate(0.7 * s, rb);
        huber.Evaluate(s, rh);
        INFO("s = " << s);
        CHECK(ra[0] + rb[0] == Approx(rh[0]).margin(1e-12));
        CHECK(ra[1] == Approx(rh[1]));
        CHECK(rb[1] == Approx(rh[1]));
        CHECK(rh[2] <= 0.0);  // so Ceres' Corrector uses no curvature term for either
    }
    // The whole adjustment, Huber active (outliers) in the first pass.
    Rng rng(8);
    BundleSceneOptions options;
    options.outlier_fraction = 0.1;
    options.mono_point_fraction = 0.2;
    const BundleScene scene = make_bundle_scene(rng, options);
    BundleProblem split = scene.problem, joint = scene.problem;
    CeresLocalBaConfig config;
    REQUIRE(config.split_stereo_residuals);
    const BundleResult rs = CeresLocalBundleAdjuster(config).adjust(split);
    config.split_stereo_residuals = false;
    const BundleResult rj = CeresLocalBundleAdjuster(config).adjust(joint);
    REQUIRE(rs.ok);
    REQUIRE(rj.ok);
    CHECK(rs.observation_inlier == rj.observation_inlier);
    CHECK(rs.iterations == rj.iterations);
    CHECK(rs.final_cost == Approx(rj.final_cost).epsilon(1e-9));
    const auto difference = pose_errors(split.keyframe_poses, joint.keyframe_poses);
    CHECK(difference.translation_m < 1e-8);
    CHECK(difference.rotation_rad < 1e-9);
    double worst_point_m = 0;
    for (std::size_t p = 0; p < split.points_world.size(); ++p)
        worst_point_m = std::max(worst_point_m, (split.points_world[p] - joint.points_world[p]).norm());
    CHECK(worst_point_m < 1e-6);
}

TEST_CASE("CeresLocalBundleAdjuster on bench_local_ba's window: 10 keyframes, 1,500 points, 5 % outliers",
          "[local_ba]") {
    // The window of benchmarks/bench_local_ba.cpp. With Ceres' default first trust-region radius
    // (1e4) the first pass loses most of its steps to points thrown behind a camera and this ends
    // 3.2 cm off; docs/local_ba.md.
    Rng rng(2026);
    BundleSceneOptions o;
    o.keyframes = 10;
    o.fixed_keyframes = 3;
    o.points = 1500;
    o.observe_probability = 0.42;
    o.outlier_fraction = 0.05;
    BundleScene scene = make_bundle_scene(rng, o);
    REQUIRE(scene.problem.observations.size() == 6279);
    CeresLocalBundleAdjuster adjuster;
    const BundleResult result = adjuster.adjust(scene.problem);
    REQUIRE(result.ok);
    const auto errors = pose_errors(scene.problem.keyframe_poses, scene.true_poses);
    INFO(errors.translation_m << " m " << errors.rotation_rad << " rad, " << adjuster.last_report().final_outliers
                              << " outliers, " << adjuster.last_report().passes[1].observations << " in pass 2");
    CHECK(errors.translation_m < 0.02);
    CHECK(errors.rotation_rad < 1e-3);
    std::size_t missed = 0;
    for (std::size_t i = 0; i < scene.outlier.size(); ++i) missed += scene.outlier[i] != 0 && result.observation_inlier[i] != 0;
    CHECK(missed == 0);
    CHECK(adjuster.last_report().final_outliers < 600);
}
