// ORB-SLAM2 with the filters inside it (examples/orbslam2/, issue 20), run for real. Hidden: it
// needs the two ORB-SLAM2 trees scripts/orbslam2_host.sh builds (about 10 minutes, not part of
// CI). Run it with
//   scripts/orbslam2_host.sh ../shared/peers/orbslam2/ORB_SLAM2-f2e6f51.tar.gz \
//       ../shared/peers/orbslam2/vocabulary.txt.gz build/orbslam2 --build-only
//   build/release/tests/mlpslam_tests "[host]"
// (MLPSLAM_ORBSLAM2_BUILD names another build folder). Asked for and not built, it fails naming
// what is missing.

#include <catch2/catch.hpp>

#include "cli_support.hpp"
#include "shared_data.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

fs::path orbslam2_build() {
    const char* env = std::getenv("MLPSLAM_ORBSLAM2_BUILD");
    return env != nullptr ? fs::path(env) : fs::path(MLPSLAM_SOURCE_DIR) / "build" / "orbslam2";
}

// Runs one driver on the first 40 frames of the shared drive; returns its run.json.
nlohmann::json run_driver(const fs::path& build, const std::string& runner, const std::string& mode, const fs::path& out) {
    const fs::path exe = build / runner / "run_orbslam2";
    INFO("no ORB-SLAM2 driver at " << exe.string() << " (scripts/orbslam2_host.sh ... --build-only)");
    REQUIRE(fs::exists(exe));
    std::string cmd = exe.string() + " --vocabulary " + (build / "vocabulary.txt").string() + " --settings " +
                      (fs::path(MLPSLAM_SOURCE_DIR) / ".." / "shared" / "peers" / "orbslam2" / "kitti_raw_2011_09_26.yaml").string() +
                      " --kitti-raw " + mlpslam::test::kDateDir.string() + " --drive " + mlpslam::test::kDrive +
                      " --frames 40 --mode " + mode + " --out " + out.string() + " --quiet";
    if (mode == "full") cmd += " --model " + (fs::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / "mlp_plus_kitti_0001_k1.txt").string();
    cmd += " > " + (out.parent_path() / (mode + ".log")).string() + " 2>&1";
    INFO(cmd);
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::ifstream in(out / "run.json");
    REQUIRE(in);
    nlohmann::json j;
    in >> j;
    return j;
}

}  // namespace

TEST_CASE("ORB-SLAM2 runs the shared drive untouched and with the filters inside it", "[.host]") {
    mlpslam::test::require_drive();
    const fs::path build = orbslam2_build();
    INFO("no vocabulary at " << (build / "vocabulary.txt").string());
    REQUIRE(fs::exists(build / "vocabulary.txt"));
    const fs::path dir = mlpslam::test::scratch("mlpslam_orbslam2_host");

    const nlohmann::json plain = run_driver(build, "runner-plain", "unmodified", dir / "unmodified");
    CHECK(plain["build"] == "orbslam2");
    CHECK(plain["poses"] == 40);
    REQUIRE(plain["ate_rmse_m"].is_number());
    CHECK(plain["ate_rmse_m"].get<double>() < 0.5);
    CHECK_FALSE(plain.contains("filters"));

    const nlohmann::json full = run_driver(build, "runner-hosted", "full", dir / "full");
    CHECK(full["build"] == "orbslam2+mlpslam");
    CHECK(full["poses"] == 40);
    CHECK(full["lost_frames"] == 0);
    REQUIRE(full["ate_rmse_m"].is_number());
    CHECK(full["ate_rmse_m"].get<double>() < 0.5);
    const auto& f = full["filters"];
    CHECK(f["frames_judged"].get<int>() >= 35);  // every tracked frame after the first
    CHECK(f["ms"]["median"].get<double>() > 0.0);
    CHECK(f["correspondences"]["median"].get<double>() > 100);
    CHECK(f["box_matches"]["median"].get<double>() > 0);  // the drive has cars in view throughout
    CHECK(f["coarse_pose_failed_frames"].get<int>() == 0);

    // the plain build refuses the filter modes, naming why
    std::string out, err;
    const fs::path exe = build / "runner-plain" / "run_orbslam2";
    const std::string cmd = exe.string() + " --vocabulary x --settings y --kitti-raw " + mlpslam::test::kDateDir.string() +
                            " --drive " + mlpslam::test::kDrive + " --mode full --out " + (dir / "refused").string() +
                            " > " + (dir / "refused.log").string() + " 2>&1";
    CHECK(std::system(cmd.c_str()) != 0);
    CHECK(mlpslam::test::slurp(dir / "refused.log").find("mode 'unmodified' only") != std::string::npos);
}
