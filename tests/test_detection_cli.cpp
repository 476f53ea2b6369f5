// The detector stand-in on the shared drive's tracklet boxes (vo::apply_detector) and through
// `mlpslam run --detector`: ideal leaves the trajectory bytes alone, noisy is deterministic in
// its seed and reported in the JSON, bad values are refused.

#include "cli_support.hpp"

#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include <mlpslam/vo/detector.hpp>
#include <mlpslam/vo/sequence.hpp>
#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;

TEST_CASE("detector stand-in on the shared drive's tracklet boxes", "[detection][real]") {
    require_drive();
    const vo::StereoSequence truth = vo::raw_sequence(kDateDir, kDrive, true);
    REQUIRE(truth.has_boxes());
    vo::StereoSequence ideal = truth;
    const DetectorStandInStats si = vo::apply_detector(ideal, DetectorStandInConfig{});
    CHECK(si.false_positives == 0);
    for (std::size_t t = 0; t < truth.size(); ++t) {
        REQUIRE(ideal.boxes[t].size() == truth.boxes[t].size());
        for (std::size_t k = 0; k < truth.boxes[t].size(); ++k) CHECK(ideal.boxes[t][k].box.x_min == truth.boxes[t][k].box.x_min);
        CHECK(ideal.box_is_moving[t] == truth.box_is_moving[t]);
    }

    DetectorStandInConfig config;
    config.kind = DetectorKind::Noisy;
    config.seed = 2;
    vo::StereoSequence noisy = truth;
    const DetectorStandInStats s = vo::apply_detector(noisy, config);
    REQUIRE(noisy.boxes.size() == truth.size());
    const double miss = static_cast<double>(s.missed) / static_cast<double>(s.truth_boxes);
    INFO("truth " << s.truth_boxes << " missed " << s.missed << " fp " << s.false_positives << " out "
                  << s.output_boxes << " out-false " << s.output_false << " coasting " << s.output_coasting
                  << " tracks " << s.tracks);
    CHECK(s.truth_boxes > 300);
    CHECK(miss > 0.05);   // 10 % misses plus boxes clipped away at the border
    CHECK(miss < 0.2);
    CHECK(s.false_positives > 0);
    // min_hits 1: every detection is output in its frame (a new track from its first hit), so
    // every false positive shows once there, and the rest of the output is coasting
    CHECK(s.output_false == s.false_positives);
    CHECK(s.output_boxes - s.output_coasting == s.detections);
    // the tracker gives back at least about as many boxes as there are, with far fewer ids than
    // boxes; more, since every track, one-hit ones too (false positives, a track broken by
    // jitter), coasts up to max_age frames past its last detection (a mask that errs on the side
    // a SLAM map needs: on this drive 1.31 x with seed 2)
    CHECK(static_cast<double>(s.output_boxes) > 0.85 * static_cast<double>(s.truth_boxes));
    CHECK(static_cast<double>(s.output_boxes) < 1.4 * static_cast<double>(s.truth_boxes));
    CHECK(s.tracks < s.truth_boxes / 4);
    std::size_t moving_true = 0, moving_out = 0;
    for (std::size_t t = 0; t < truth.size(); ++t) {
        REQUIRE(noisy.box_is_moving[t].size() == noisy.boxes[t].size());
        for (auto f : truth.box_is_moving[t]) moving_true += f;
        for (auto f : noisy.box_is_moving[t]) moving_out += f;
        for (const auto& b : noisy.boxes[t]) {
            CHECK(b.box.is_valid());
            CHECK(b.box.x_max <= 1241.0f);
            CHECK(b.track_id >= 0);
        }
    }
    CHECK(moving_true > 50);
    CHECK(static_cast<double>(moving_out) > 0.8 * static_cast<double>(moving_true));
    CHECK(static_cast<double>(moving_out) < 1.4 * static_cast<double>(moving_true));
}

TEST_CASE("mlpslam run --detector: ideal is today's run, noisy is seeded and reported", "[detection][cli][real]") {
    require_drive();
    const auto dir = scratch("mlpslam_test_detector_run");
    auto run = [&](const std::string& name, std::vector<std::string> extra, nlohmann::json* j = nullptr) {
        // --threads 1: one thread, so equal settings give equal bytes
        std::vector<std::string> args{"run", "--threads", "1", "--kitti-raw", kDateDir.string(), "--drive", kDrive,
                                      "--mode", "boxes", "--frames", "6", "--out", (dir / (name + ".txt")).string(),
                                      "--json"};
        args.insert(args.end(), extra.begin(), extra.end());
        std::string out, err;
        INFO(err);
        REQUIRE(run_cli(args, out, err) == 0);
        if (j) *j = nlohmann::json::parse(out);
        return slurp(dir / (name + ".txt"));
    };
    nlohmann::json ji, jn;
    const std::string plain = run("plain", {});
    CHECK(run("ideal", {"--detector", "ideal"}, &ji) == plain);
    CHECK(ji["detector"]["kind"] == "ideal");
    const std::string a = run("a", {"--detector", "noisy", "--detector-seed", "3", "--detector-miss", "0.3"}, &jn);
    CHECK(run("b", {"--detector", "noisy", "--detector-seed", "3", "--detector-miss", "0.3"}) == a);
    CHECK(jn["detector"]["kind"] == "noisy");
    CHECK(jn["detector"]["seed"] == 3);
    CHECK(jn["detector"]["miss_rate"].get<double>() == Approx(0.3));
    CHECK(jn["detector"]["jitter_px"].get<double>() == Approx(5.0));
    CHECK(jn["detector"]["missed"].get<int>() > 0);
    CHECK(jn.contains("ate_rmse_m"));
    CHECK(a != plain);  // other boxes, other points kept: another trajectory
    CHECK(jn["detector"]["min_hits"] == 1);  // the tracker's settings are in the report, as the noise's
    CHECK(jn["detector"]["max_age"] == 2);
    nlohmann::json j2;
    run("c", {"--detector", "noisy", "--detector-seed", "3", "--detector-miss", "0.3", "--detector-min-hits", "2"}, &j2);
    CHECK(j2["detector"]["min_hits"] == 2);
    // a track waits for its second hit: fewer boxes out than with the default
    CHECK(j2["detector"]["output_boxes"].get<int>() < jn["detector"]["output_boxes"].get<int>());

    std::string out, err;
    const auto traj = (dir / "bad.txt").string();
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--out", traj, "--detector", "yolo"}, out,
                  err) == 2);
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--out", traj, "--detector", "noisy",
                   "--detector-miss", "1.5"},
                  out, err) == 2);
    CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--out", traj, "--detector", "noisy",
                   "--detector-jitter-px", "-1"},
                  out, err) == 2);
    // Noise settings without the noisy detector are refused, not ignored.
    for (const auto& [option, value] : {std::pair{"--detector-seed", "1"}, std::pair{"--detector-miss", "0.2"},
                                        std::pair{"--detector-min-hits", "2"}}) {
        INFO(option);
        CHECK(run_cli({"run", "--kitti-raw", kDateDir.string(), "--drive", kDrive, "--out", traj, option, value}, out, err) !=
              0);
        CHECK(err.find("needs --detector noisy") != std::string::npos);
        CHECK_FALSE(std::filesystem::exists(traj));
    }
}
