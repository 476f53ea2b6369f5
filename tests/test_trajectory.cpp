// Trajectory files and accuracy: known-answer cases for ATE, RPE, Umeyama SE(3)/Sim(3) and the
// KITTI odometry errors, file round trips and errors, and the `mlpslam eval` command.

#include <catch2/catch.hpp>

#include "mlpslam/cli.hpp"

#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/io/trajectory_files.hpp>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

using mlpslam::RigidMotion;
using mlpslam::TrajectoryAlignment;

namespace {

/// A curved, climbing path (non-degenerate in 3-D) with the camera yawing along it.
std::vector<RigidMotion> helix(std::size_t n) {
    std::vector<RigidMotion> poses(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = 0.05 * static_cast<double>(i);
        poses[i].rotation = Eigen::AngleAxisd(t, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(0.1 * std::sin(t), Eigen::Vector3d::UnitX()).toRotationMatrix();
        poses[i].translation = {10.0 * std::sin(t), 0.5 * std::sin(3.0 * t) + 0.02 * static_cast<double>(i),
                                10.0 * (1.0 - std::cos(t))};
    }
    return poses;
}

/// Straight ahead along +z, one metre per frame, identity orientation.
std::vector<RigidMotion> straight(std::size_t n) {
    std::vector<RigidMotion> poses(n);
    for (std::size_t i = 0; i < n; ++i) poses[i].translation = {0.0, 0.0, static_cast<double>(i)};
    return poses;
}

RigidMotion some_rigid_motion() {
    RigidMotion m;
    m.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1.0, 0.5).normalized()).toRotationMatrix();
    m.translation = {4.0, -2.5, 7.0};
    return m;
}

mlpslam::TrajectoryEvaluation eval(const std::vector<RigidMotion>& gt, const std::vector<RigidMotion>& est,
                                   TrajectoryAlignment a, std::size_t step = 1) {
    mlpslam::TrajectoryEvaluationOptions o;
    o.alignment = a;
    o.rpe_step = step;
    return mlpslam::evaluate_trajectory(gt, est, o);
}

std::filesystem::path temp_dir(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / ("mlpslam_test_trajectory_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace

TEST_CASE("a trajectory equal to the ground truth has zero error", "[trajectory]") {
    const auto gt = helix(200);
    for (auto a : {TrajectoryAlignment::None, TrajectoryAlignment::SE3, TrajectoryAlignment::Sim3}) {
        const auto r = eval(gt, gt, a);
        CHECK(r.ate_rmse_m == Approx(0.0).margin(1e-9));
        CHECK(r.rpe.translation_rmse_m == Approx(0.0).margin(1e-9));
        CHECK(r.rpe.rotation_rmse_deg == Approx(0.0).margin(1e-5));
        CHECK(r.rpe.pairs == 199);
        CHECK(r.frames == 200);
        CHECK(r.alignment.scale == Approx(1.0).epsilon(1e-12));
    }
}

TEST_CASE("a rigidly moved copy has zero ATE after alignment", "[trajectory]") {
    const auto gt = helix(200);
    const RigidMotion m = some_rigid_motion();
    std::vector<RigidMotion> est;
    for (const auto& p : gt) est.push_back(m * p);
    const auto none = eval(gt, est, TrajectoryAlignment::None);
    CHECK(none.ate_rmse_m > 1.0);
    CHECK(none.rpe.translation_rmse_m == Approx(0.0).margin(1e-9));  // relative motion is frame-free
    const auto se3 = eval(gt, est, TrajectoryAlignment::SE3);
    CHECK(se3.ate_rmse_m == Approx(0.0).margin(1e-9));
    // The fitted alignment is the inverse of the applied motion.
    CHECK((se3.alignment.motion.rotation - m.rotation.transpose()).norm() < 1e-9);
    CHECK((se3.alignment.motion.translation - m.inverse().translation).norm() < 1e-9);
    const auto sim3 = eval(gt, est, TrajectoryAlignment::Sim3);
    CHECK(sim3.ate_rmse_m == Approx(0.0).margin(1e-9));
    CHECK(sim3.alignment.scale == Approx(1.0).epsilon(1e-9));
}

TEST_CASE("a constant position offset gives ATE = |offset| unaligned and 0 aligned", "[trajectory]") {
    const auto gt = helix(150);
    const Eigen::Vector3d offset(0.3, -0.4, 1.2);  // norm 1.3
    auto est = gt;
    for (auto& p : est) p.translation += offset;
    const auto none = eval(gt, est, TrajectoryAlignment::None);
    CHECK(none.ate_rmse_m == Approx(1.3).epsilon(1e-12));
    const auto se3 = eval(gt, est, TrajectoryAlignment::SE3);
    CHECK(se3.ate_rmse_m == Approx(0.0).margin(1e-9));
    CHECK((se3.alignment.motion.translation + offset).norm() < 1e-9);
    // Offsets +c and -c alternating on a path symmetric under that split: half the frames at
    // p_k + c, the other half at the same p_k - c. The best rigid fit leaves every point |c| away.
    std::vector<RigidMotion> gt2, est2;
    for (const auto& p : helix(60)) {
        for (double sign : {1.0, -1.0}) {
            gt2.push_back(p);
            RigidMotion e = p;
            e.translation += sign * offset;
            est2.push_back(e);
        }
    }
    CHECK(eval(gt2, est2, TrajectoryAlignment::SE3).ate_rmse_m == Approx(1.3).epsilon(1e-9));
}

TEST_CASE("relative pose error of a known drift and over a frame step", "[trajectory]") {
    const auto gt = straight(50);
    auto est = gt;
    const Eigen::Vector3d drift(0.01, 0.0, 0.0);
    for (std::size_t i = 0; i < est.size(); ++i) est[i].translation += static_cast<double>(i) * drift;
    for (std::size_t step : {1u, 5u}) {
        const auto r = eval(gt, est, TrajectoryAlignment::None, step);
        CHECK(r.rpe.translation_rmse_m == Approx(0.01 * static_cast<double>(step)).epsilon(1e-9));
        CHECK(r.rpe.rotation_rmse_deg == Approx(0.0).margin(1e-9));
        CHECK(r.rpe.pairs == 50 - step);
    }
    // A constant extra rotation rate of 0.2 deg per frame about the optical axis.
    auto rolled = gt;
    for (std::size_t i = 0; i < rolled.size(); ++i)
        rolled[i].rotation = Eigen::AngleAxisd(0.2 * std::numbers::pi / 180.0 * static_cast<double>(i),
                                               Eigen::Vector3d::UnitZ()).toRotationMatrix();
    CHECK(eval(gt, rolled, TrajectoryAlignment::None, 3).rpe.rotation_rmse_deg == Approx(0.6).epsilon(1e-9));
}

TEST_CASE("Sim(3) alignment finds the scale of a scaled copy", "[trajectory]") {
    const auto gt = helix(200);
    const RigidMotion m = some_rigid_motion();
    std::vector<RigidMotion> est;
    for (const auto& p : gt) {
        RigidMotion q = m * p;
        q.translation /= 1.05;  // the estimate is 1.05 times too small
        est.push_back(q);
    }
    const auto sim3 = eval(gt, est, TrajectoryAlignment::Sim3);
    CHECK(sim3.alignment.scale == Approx(1.05).epsilon(1e-9));
    CHECK(sim3.ate_rmse_m == Approx(0.0).margin(1e-9));
    CHECK(sim3.rpe.translation_rmse_m == Approx(0.0).margin(1e-9));
    const auto se3 = eval(gt, est, TrajectoryAlignment::SE3);
    CHECK(se3.ate_rmse_m > 0.1);
    CHECK(se3.alignment.scale == 1.0);
}

TEST_CASE("KITTI t_err and r_err on known drifts, nullopt on short paths", "[trajectory]") {
    const std::size_t n = 1000;  // 999 m straight
    const auto gt = straight(n);
    // Expected values: the last frame of a segment is the first whose distance exceeds L, here
    // first + L + 1, so a 5 % scale error gives 0.05 (L + 1) / L per segment.
    auto expected_mean = [&](auto per_segment) {
        double sum = 0;
        std::size_t count = 0;
        for (std::size_t first = 0; first < n; first += 10)
            for (int len = 100; len <= 800; len += 100)
                if (first + static_cast<std::size_t>(len) + 1 < n) {
                    sum += per_segment(static_cast<double>(len));
                    ++count;
                }
        return std::pair{sum / static_cast<double>(count), count};
    };
    auto scaled = gt;
    for (auto& p : scaled) p.translation *= 1.05;
    const auto k = mlpslam::kitti_odometry_error(gt, scaled);
    REQUIRE(k.has_value());
    const auto [t_expected, segments] = expected_mean([](double len) { return 0.05 * (len + 1.0) / len; });
    CHECK(k->segments == segments);
    CHECK(k->translation_pct == Approx(100.0 * t_expected).epsilon(1e-9));
    CHECK(k->rotation_deg_per_100m == Approx(0.0).margin(1e-9));

    const double omega_rad = 1e-4;  // extra roll per frame, about the direction of travel
    auto rolled = gt;
    for (std::size_t i = 0; i < n; ++i)
        rolled[i].rotation = Eigen::AngleAxisd(omega_rad * static_cast<double>(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const auto kr = mlpslam::kitti_odometry_error(gt, rolled);
    REQUIRE(kr.has_value());
    const auto [r_expected, unused] = expected_mean([&](double len) { return omega_rad * (len + 1.0) / len; });
    CHECK(kr->translation_pct == Approx(0.0).margin(1e-9));
    CHECK(kr->rotation_deg_per_100m == Approx(100.0 * 180.0 / std::numbers::pi * r_expected).epsilon(1e-6));

    const auto short_path = straight(60);
    CHECK_FALSE(mlpslam::kitti_odometry_error(short_path, short_path).has_value());
    CHECK_FALSE(eval(short_path, short_path, TrajectoryAlignment::SE3).kitti.has_value());
    // 101 m: exactly one segment, from frame 0.
    const auto just = straight(102);
    const auto kj = mlpslam::kitti_odometry_error(just, just);
    REQUIRE(kj.has_value());
    CHECK(kj->segments == 1);
}

TEST_CASE("trajectory evaluation rejects mismatched lengths", "[trajectory]") {
    const auto gt = helix(20);
    const auto est = helix(19);
    try {
        (void)eval(gt, est, TrajectoryAlignment::SE3);
        FAIL("no exception");
    } catch (const mlpslam::InvalidArgument& e) {
        const std::string what = e.what();
        CHECK(what.find("20") != std::string::npos);
        CHECK(what.find("19") != std::string::npos);
    }
    CHECK_THROWS_AS(mlpslam::relative_pose_error(gt, gt, 0), mlpslam::InvalidArgument);
    CHECK_THROWS_AS(mlpslam::kitti_odometry_error(gt, est), mlpslam::InvalidArgument);
}

TEST_CASE("KITTI and TUM pose files round-trip and malformed lines name the line", "[trajectory]") {
    const auto dir = temp_dir("files");
    const auto poses = helix(30);
    mlpslam::write_kitti_poses(dir / "p.txt", poses);
    const auto back = mlpslam::read_kitti_poses(dir / "p.txt");
    REQUIRE(back.size() == poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
        CHECK((back[i].rotation - poses[i].rotation).norm() < 1e-7);
        CHECK((back[i].translation - poses[i].translation).norm() < 1e-7);
    }
    std::vector<mlpslam::TimedPose> timed;
    for (std::size_t i = 0; i < poses.size(); ++i) timed.push_back({1.3e9 + 0.1 * static_cast<double>(i), poses[i]});
    mlpslam::write_tum_trajectory(dir / "t.txt", timed);
    const auto tback = mlpslam::read_tum_trajectory(dir / "t.txt");
    REQUIRE(tback.size() == timed.size());
    for (std::size_t i = 0; i < timed.size(); ++i) {
        CHECK(tback[i].timestamp_s == Approx(timed[i].timestamp_s).margin(1e-6));
        CHECK((tback[i].pose.rotation - poses[i].rotation).norm() < 1e-7);
        CHECK((tback[i].pose.translation - poses[i].translation).norm() < 1e-7);
    }
    // The association pairs every pose with itself, also when the estimate's clock is 5 ms off.
    auto shifted = timed;
    for (auto& p : shifted) p.timestamp_s += 0.005;
    const auto pairs = mlpslam::associate_by_timestamp(timed, shifted);
    REQUIRE(pairs.size() == timed.size());
    for (const auto& [g, e] : pairs) CHECK(g == e);

    auto expect_error = [](const std::string& text, const std::string& needle, bool tum) {
        std::istringstream in(text);
        try {
            if (tum)
                (void)mlpslam::parse_tum_trajectory(in, "poses.txt");
            else
                (void)mlpslam::parse_kitti_poses(in, "poses.txt");
            FAIL("no exception for " << text);
        } catch (const mlpslam::DataError& e) {
            INFO(e.what());
            CHECK(std::string(e.what()).find(needle) != std::string::npos);
        }
    };
    const std::string good = "1 0 0 0 0 1 0 0 0 0 1 0\n";
    expect_error(good + good + "1 0 0 0 0 1 0 0 0 0 1\n", "poses.txt:3:", false);
    expect_error(good + "\n" + "1 0 0 0 0 1 0 0 x 0 1 0\n", "poses.txt:3:", false);
    expect_error("# t tx ty tz qx qy qz qw\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0\n", "poses.txt:3:", true);
    expect_error("0 0 0 0 0 0 0 0\n", "poses.txt:1:", true);
    // A scaled "rotation" and a timestamp going back are errors, not silent garbage.
    expect_error(good + "2 0 0 0 0 2 0 0 0 0 2 0\n", "poses.txt:2:", false);
    expect_error("0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n0.2 0 0 0 0 0 0 1\n", "poses.txt:3:", true);
    try {
        (void)mlpslam::read_kitti_poses(dir / "missing.txt");
        FAIL("no exception");
    } catch (const mlpslam::DataError& e) {
        CHECK(std::string(e.what()).find("missing.txt") != std::string::npos);
    }
    std::filesystem::remove_all(dir);
}

TEST_CASE("mlpslam eval prints the trajectory errors", "[trajectory][cli]") {
    const auto dir = temp_dir("cli");
    const auto gt = straight(300);
    std::vector<RigidMotion> est;
    for (const auto& p : gt) {
        RigidMotion q = some_rigid_motion() * p;
        q.translation /= 1.05;
        est.push_back(q);
    }
    mlpslam::write_kitti_poses(dir / "gt.txt", gt);
    mlpslam::write_kitti_poses(dir / "est.txt", est);
    const std::string g = (dir / "gt.txt").string(), e = (dir / "est.txt").string();
    {
        std::ostringstream out, err;
        REQUIRE(mlpslam::cli::run({"mlpslam", "eval", "--gt", g, "--est", e, "--align", "sim3", "--rpe-step", "2", "--json"},
                                  out, err) == 0);
        const auto j = nlohmann::json::parse(out.str());
        CHECK(j.at("frames") == 300);
        CHECK(j.at("scale").get<double>() == Approx(1.05).epsilon(1e-6));
        CHECK(j.at("ate_rmse_m").get<double>() == Approx(0.0).margin(1e-5));
        CHECK(j.at("rpe_trans_m").get<double>() == Approx(0.0).margin(1e-5));
        CHECK(j.at("rpe_rot_deg").get<double>() == Approx(0.0).margin(1e-3));
        CHECK(j.at("t_err_pct").get<double>() == Approx(0.0).margin(1e-4));
        CHECK(j.at("r_err_deg_per_100m").is_number());
    }
    {
        std::ostringstream out, err;
        REQUIRE(mlpslam::cli::run({"mlpslam", "eval", "--gt", g, "--est", e, "--json"}, out, err) == 0);
        const auto j = nlohmann::json::parse(out.str());
        CHECK_FALSE(j.contains("scale"));
        CHECK(j.at("ate_rmse_m").get<double>() > 1.0);  // SE(3) cannot fix the scale
    }
    {
        // Shorter than 100 m: KITTI errors are null; plain text output.
        mlpslam::write_kitti_poses(dir / "short.txt", straight(50));
        std::ostringstream out, err, out_json;
        const std::string s = (dir / "short.txt").string();
        REQUIRE(mlpslam::cli::run({"mlpslam", "eval", "--gt", s, "--est", s}, out, err) == 0);
        CHECK(out.str().find("ate_rmse_m: 0") != std::string::npos);
        REQUIRE(mlpslam::cli::run({"mlpslam", "eval", "--gt", s, "--est", s, "--json"}, out_json, err) == 0);
        const auto j = nlohmann::json::parse(out_json.str());
        CHECK(j.at("t_err_pct").is_null());
        CHECK(j.at("r_err_deg_per_100m").is_null());
    }
    {
        // Mismatched lengths and a malformed line: status 2 and a message naming the file / line.
        std::ostringstream out, err;
        const std::string s = (dir / "short.txt").string();
        CHECK(mlpslam::cli::run({"mlpslam", "eval", "--gt", g, "--est", s}, out, err) == 2);
        CHECK(err.str().find("short.txt") != std::string::npos);
        CHECK(err.str().find("50") != std::string::npos);
        std::ofstream(dir / "bad.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n";
        std::ostringstream out2, err2;
        CHECK(mlpslam::cli::run({"mlpslam", "eval", "--gt", (dir / "bad.txt").string(), "--est", s}, out2, err2) == 2);
        CHECK(err2.str().find("bad.txt:2:") != std::string::npos);
    }
    {
        // TUM files associated by timestamp.
        std::vector<mlpslam::TimedPose> tg, te;
        const auto h = helix(40);
        for (std::size_t i = 0; i < h.size(); ++i) {
            tg.push_back({100.0 + 0.1 * static_cast<double>(i), h[i]});
            te.push_back({100.004 + 0.1 * static_cast<double>(i), some_rigid_motion() * h[i]});
        }
        mlpslam::write_tum_trajectory(dir / "gt.tum", tg);
        mlpslam::write_tum_trajectory(dir / "est.tum", te);
        std::ostringstream out, err;
        REQUIRE(mlpslam::cli::run({"mlpslam", "eval", "--format", "tum", "--gt", (dir / "gt.tum").string(), "--est",
                                   (dir / "est.tum").string(), "--json"},
                                  out, err) == 0);
        const auto j = nlohmann::json::parse(out.str());
        CHECK(j.at("frames") == 40);
        CHECK(j.at("ate_rmse_m").get<double>() == Approx(0.0).margin(1e-6));
    }
    std::filesystem::remove_all(dir);
}
