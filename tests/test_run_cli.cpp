// mlpslam run on the first frames of the shared KITTI raw drive (every mode), on a KITTI odometry
// tree made from the same images, its determinism, its figure, and its refusals.

#include "mlp_test_support.hpp"

#include "cli_support.hpp"

#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/mlp/trainer.hpp>
#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;

namespace {

/// A small MLP on toy errors, for the classifier modes (the point is the plumbing, not accuracy).
std::string toy_model(const fs::path& dir) {
    const auto s = test::separable_toy_set(600, 4);
    TrainerConfig tc;
    tc.hidden = {8};
    tc.epochs = 5;
    const std::vector<FeatureScaling> scaling{FeatureScaling::Log1p, FeatureScaling::Raw, FeatureScaling::Log1p};
    const auto result = train_mlp(s.x, s.y, s.x, s.y, scaling, tc);
    const auto path = (dir / "toy_model.txt").string();
    save_mlp(path, result.model);
    return path;
}

}  // namespace

TEST_CASE("mlpslam run tracks the shared drive in every mode", "[run][cli][real]") {
    require_drive();
    const auto dir = scratch("mlpslam_test_run");
    const std::string model = toy_model(dir);
    for (const char* mode : {"none", "oracle", "boxdrop", "boxes", "mlp", "full"}) {
        INFO("mode " << mode);
        const auto traj = (dir / (std::string(mode) + ".txt")).string();
        std::string out, err;
        std::vector<std::string> args{"run", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--mode", mode,
                                      "--frames", "6", "--out", traj, "--json"};
        if (std::string(mode) == "mlp" || std::string(mode) == "full") args.insert(args.end(), {"--model", model});
        REQUIRE(run_cli(args, out, err) == 0);
        const auto j = nlohmann::json::parse(out);
        CHECK(j["frames"] == 6);
        CHECK(j["failures"].empty());
        CHECK(j["mean_fine_inliers"].get<double>() > 100.0);
        REQUIRE(j.contains("live_labels"));
        // the in-box points broken down by object class and by depth add up to the in-box total
        const auto& live = j["live_labels"];
        std::size_t by_class = 0, by_depth = 0;
        for (const auto& [name, c] : live["in_box_by_class"].items()) by_class += c["points"].get<std::size_t>();
        for (const auto& bin : live["in_box_by_depth"]) by_depth += bin["points"].get<std::size_t>();
        CHECK(by_class == live["in_box"]["points"].get<std::size_t>());
        CHECK(by_depth == live["in_box"]["points"].get<std::size_t>());
        CHECK(live["in_box_by_class"].contains("Car"));  // the drive's parked cars
        CHECK(live["in_box_by_depth"].size() == 4);
        CHECK(live["static_point_loss"].get<double>() >= 0.0);
        CHECK(live["static_point_loss"].get<double>() <= 1.0);
        if (std::string(mode) == "none") CHECK(live["static_point_loss"].get<double>() == 0.0);  // refuses nothing
        if (std::string(mode) == "boxdrop") CHECK(live["static_point_loss"].get<double>() > 0.5);  // drops the boxes
        CHECK(j["ms"]["total"]["median"].get<double>() > 0.0);
        CHECK(j["peak_rss_mb"].get<double>() > 10.0);  // the process's peak resident memory, read from /proc
        CHECK(j["translation_unobservable_frames"] == 0);  // a street of near parked cars pins the translation
        CHECK(j["translation_sigma_m"]["frames"] == 5);
        CHECK(j["translation_sigma_m"]["max"].get<double>() < 0.02);
        const auto poses = read_kitti_poses(traj);
        REQUIRE(poses.size() == 6);
        CHECK(poses[0].translation.norm() == 0.0);
        // about 1 m a frame forward: the camera really moved, along +z
        CHECK(poses[5].translation.z() > 3.0);
        CHECK(poses[5].translation.z() < 7.0);
        CHECK(j["ate_rmse_m"].get<double>() < 0.2);
        CHECK(j["ground_truth_at_image_times"]["ate_rmse_m"].get<double>() < 0.2);
    }
}

TEST_CASE("mlpslam run writes the same trajectory twice and draws its labels", "[run][cli][real]") {
    require_drive();
    const auto dir = scratch("mlpslam_test_run_determinism");
    std::string out, err;
    const auto a = (dir / "a.txt").string(), b = (dir / "b.txt").string(), png = (dir / "f.png").string();
    // --threads 1: one thread, the same bytes every run
    REQUIRE(run_cli({"run", "--threads", "1", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--mode", "boxes",
                     "--frames", "5", "--out", a, "--figure", "3", "--figure-out", png},
                    out, err) == 0);
    REQUIRE(run_cli({"run", "--threads", "1", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--mode", "boxes",
                     "--frames", "5", "--out", b},
                    out, err) == 0);
    CHECK(slurp(a) == slurp(b));
    // the default, two threads (local BA in the background), paced as a camera: says so and times it
    REQUIRE(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--mode", "boxes", "--frames", "8",
                     "--rate", "20", "--out", b, "--json"},
                    out, err) == 0);
    const auto j = nlohmann::json::parse(out);
    CHECK(j["threads"] == 2);
    CHECK(j["rate_hz"] == 20.0);
    CHECK(j["wall_s"].get<double>() >= 7.0 / 20.0);  // frame 7 is not handed over before 0.35 s
    CHECK(j["ms"]["latency"]["median"].get<double>() > 0);
    CHECK(j["local_map"]["local_ba_runs"].get<int>() >= 1);
    CHECK(j["local_map"]["local_ba_interrupted"].get<int>() >= 0);
    CHECK(run_cli({"run", "--threads", "3", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--out", b}, out, err) ==
          cli::kExitBadInput);
    const cv::Mat figure = cv::imread(png, cv::IMREAD_COLOR);
    REQUIRE_FALSE(figure.empty());
    CHECK(figure.cols == 1242);
}

TEST_CASE("mlpslam run --belief keeps evidence over time, the same bytes every run", "[run][cli][real][belief]") {
    require_drive();
    const auto dir = scratch("mlpslam_test_run_belief");
    const auto a = (dir / "a.txt").string(), b = (dir / "b.txt").string(), plain = (dir / "plain.txt").string();
    std::string out, err;
    const std::vector<std::string> base{"run", "--threads", "1", "--kitti-raw", kDateDir.string(), "--drive", kDrive,
                                        "--mode", "full", "--frames", "20", "--json"};
    auto with = [&](std::vector<std::string> extra, const std::string& traj) {
        std::vector<std::string> args = base;
        args.insert(args.end(), extra.begin(), extra.end());
        args.insert(args.end(), {"--out", traj});
        REQUIRE(run_cli(args, out, err) == 0);
        return nlohmann::json::parse(out);
    };
    const auto off = with({"--no-belief"}, plain);
    CHECK(off["belief"]["enabled"] == false);
    CHECK(off["belief"]["overruled"] == 0);
    const auto on = with({}, a);  // on in full by default
    CHECK(on["belief"]["enabled"] == true);
    CHECK(on["belief"]["keep_frame_refusals"] == true);  // by default the beliefs only add refusals
    const auto asked = with({"--belief"}, b);
    CHECK(asked["belief"]["overruled"] == on["belief"]["overruled"]);
    CHECK(slurp(a) == slurp(b));
    std::vector<std::string> both = base;
    both.insert(both.end(), {"--belief", "--no-belief", "--out", b});
    CHECK(run_cli(both, out, err) == cli::kExitBadInput);
    CHECK(err.find("excludes") != std::string::npos);
    // Overruling, the stage acts within these 20 frames (the default rule, which only adds
    // refusals, first does at frame 40-70 on this drive): so this tells whether the pipeline's
    // stage is on by default, not only what the report says.
    const auto overrule = with({"--belief-overrule"}, a);
    CHECK(overrule["belief"]["enabled"] == true);
    CHECK(overrule["belief"]["keep_frame_refusals"] == false);
    CHECK(overrule["belief"]["overruled"].get<int>() > 0);  // the drive's parked cars keep points one frame doubted
    with({"--belief", "--belief-overrule"}, b);
    CHECK(slurp(a) == slurp(b));
    CHECK(slurp(a) != slurp(plain));
    const auto overrule_off = with({"--no-belief", "--belief-overrule"}, b);
    CHECK(overrule_off["belief"]["overruled"] == 0);
    CHECK(slurp(b) == slurp(plain));
    // so fewer static points are refused than frame by frame
    CHECK(overrule["live_labels"]["static_point_loss"].get<double>() < off["live_labels"]["static_point_loss"].get<double>());
    // a rule mode stays a single-frame baseline unless told
    const auto fit_on = (fs::path(MLPSLAM_SOURCE_DIR) / "data" / "kitti_raw_2011_09_26_0001_k1.csv").string();
    REQUIRE(run_cli({"run", "--threads", "1", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--mode", "epipolar",
                     "--fit-on", fit_on, "--frames", "20", "--json", "--belief-overrule", "--out", b},
                    out, err) == 0);
    const auto rule = nlohmann::json::parse(out);
    CHECK(rule["belief"]["enabled"] == false);
    CHECK(rule["belief"]["overruled"] == 0);
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--belief", "--belief-decay", "0", "--out", b},
                  out, err) == cli::kExitBadInput);
    CHECK(err.find("decay") != std::string::npos);
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--mode", "boxdrop", "--belief", "--out", b},
                  out, err) == cli::kExitBadInput);
    CHECK(err.find("needs a mode with a classifier") != std::string::npos);
}

TEST_CASE("mlpslam run --far-stereo: the drive's far disparities read short, so auto stays mono", "[run][cli][real][far_stereo]") {
    require_drive();
    const auto dir = scratch("mlpslam_test_run_far_stereo");
    std::string out, err;
    auto run = [&](const std::string& setting, const std::string& traj) {
        REQUIRE(run_cli({"run", "--threads", "1", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--mode", "none",
                         "--frames", "30", "--far-stereo", setting, "--json", "--out", traj},
                        out, err) == 0);
        return nlohmann::json::parse(out)["local_map"]["far_stereo"];
    };
    const auto a = (dir / "auto.txt").string(), m = (dir / "mono.txt").string(), s = (dir / "stereo.txt").string();
    const auto checked = run("auto", a);
    INFO(checked.dump());
    CHECK(checked["setting"] == "auto");
    CHECK(checked["measurements"].get<int>() >= 5);
    // beyond 35 baselines this drive's disparities read 0.25-0.45 px short of the map's own depths
    CHECK(checked["median_bias_px"].get<double>() < -0.2);
    CHECK(checked["median_relative_depth_error"].get<double>() > 0.01);
    CHECK(checked["frames_trusted"] == 0);
    CHECK(checked["first_trusted_frame"].is_null());
    const auto mono = run("mono", m);
    CHECK(mono["measurements"] == 0);  // no check
    CHECK(slurp(a) == slurp(m));       // never trusted: the mono run, byte for byte
    run("stereo", s);
    CHECK(slurp(s) != slurp(m));
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--far-stereo", "sometimes", "--out", s},
                  out, err) == cli::kExitBadInput);
    CHECK(err.find("--far-stereo 'sometimes'") != std::string::npos);
}

TEST_CASE("mlpslam run reads the KITTI odometry layout and refuses box modes without boxes", "[run][cli][real]") {
    require_drive();
    const auto root = scratch("mlpslam_test_run_odometry");
    const kitti::RawDrive drive = kitti::load_raw_drive(kDateDir, kDrive);
    const auto seq = root / "sequences" / "00";
    fs::create_directories(seq / "image_0");
    fs::create_directories(seq / "image_1");
    fs::create_directories(root / "poses");
    const std::size_t frames = 6;
    {
        std::ofstream times(seq / "times.txt");
        for (std::size_t i = 0; i < frames; ++i) {
            char name[16];
            std::snprintf(name, sizeof name, "%06zu.png", i);
            fs::create_symlink(drive.left_images[i], seq / "image_0" / name);
            fs::create_symlink(drive.right_images[i], seq / "image_1" / name);
            times << drive.times_s[i] << '\n';
        }
        std::ofstream calib(seq / "calib.txt");
        for (const auto& [key, p] : {std::pair{"P0", drive.calibration.p_rect_00}, std::pair{"P1", drive.calibration.p_rect_01}}) {
            calib << key << ':';
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 4; ++c) calib << ' ' << p(r, c);
            calib << '\n';
        }
    }
    write_kitti_poses(root / "poses" / "00.txt", std::span(drive.poses).first(frames));
    std::string out, err;
    const auto traj = (root / "est.txt").string();
    REQUIRE(run_cli({"run", "--kitti-odom", root.string(), "--seq", "00", "--mode", "none", "--out", traj, "--json"}, out,
                    err) == 0);
    const auto j = nlohmann::json::parse(out);
    CHECK(j["frames"] == frames);
    CHECK(j["ate_rmse_m"].get<double>() < 0.2);
    CHECK_FALSE(j.contains("live_labels"));
    CHECK(run_cli({"run", "--kitti-odom", root.string(), "--seq", "00", "--mode", "boxdrop", "--out", traj}, out, err) == 2);
    CHECK(err.find("needs object boxes") != std::string::npos);
}

TEST_CASE("mlpslam run refuses bad options before any work", "[run][cli]") {
    std::string out, err;
    const auto dir = scratch("mlpslam_test_run_bad");
    const auto traj = (dir / "t.txt").string();
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--mode", "dynaslam", "--out", traj}, out,
                  err) == 2);
    CHECK(err.find("unknown mode 'dynaslam'") != std::string::npos);
    // without --model, full takes the embedded default (tests/test_demo_cli.cpp); mlp cannot, as
    // the default reads box context
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--mode", "mlp", "--out", traj}, out,
                  err) == 2);
    CHECK(err.find("--model") != std::string::npos);
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--out", "/nonexistent/dir/t.txt"}, out,
                  err) == 2);
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--kitti-odom", dir.string(), "--out", traj}, out, err) == 2);
    CHECK(run_cli({"run", "--kitti-raw", "/nonexistent/kitti", "--drive", "0001", "--mode", "none", "--out", traj}, out,
                  err) == 2);
    CHECK(err.find("/nonexistent/kitti") != std::string::npos);
    CHECK_FALSE(fs::exists(traj));
}
