// mlpslam demo on short sequences: it runs, prints every run, writes the trajectory plot and the
// labelled frame, removes its simulated data unless kept; the embedded default model is the
// committed data/models/default.txt; run_demo's refusals.

#include "cli_support.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/vo/demo.hpp>
#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"
#include "mlpslam/default_model.hpp"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using test::run_cli;
using test::scratch;

namespace {

}  // namespace

TEST_CASE("the embedded default model is data/models/default.txt", "[demo][model]") {
    const fs::path file = fs::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / "default.txt";
    INFO("committed default model: " << file.string());
    REQUIRE(fs::exists(file));
    CHECK(test::slurp(file) == cli::default_model_text());
    const MlpModel m = cli::default_model();
    CHECK(m.input_names().front() == "e_I");
    CHECK(m.layer_sizes().back() == 2);
}

TEST_CASE("mlpslam demo runs on short sequences and writes its files", "[demo][cli]") {
    const auto dir = scratch("mlpslam_test_demo");
    std::string out, err;
    REQUIRE(run_cli({"demo", "--frames", "12", "--seeds", "1", "--features", "1000", "--out-dir", (dir / "out").string(),
                     "--json"},
                    out, err) == 0);
    INFO(err);
    const auto j = nlohmann::json::parse(out);
    REQUIRE(j["runs"].size() == 8);  // two scenarios, one seed, four modes
    REQUIRE(j["summary"].size() == 8);
    for (const auto& s : j["summary"]) {
        CHECK(s["runs"] == 1);
        CHECK(s["median_ate_m"] == s["min_ate_m"]);
    }
    for (const auto& r : j["runs"]) {
        CHECK(r["frames"] == 12);
        CHECK(r["ate_rmse_m"].get<double>() >= 0.0);
        CHECK(r["ate_rmse_m"].get<double>() < 1.0);  // 1.2 s of driving: a lost track would be metres off
        CHECK(r.contains("live_labels"));
    }
    CHECK(j["runs"][0]["sequence"] == "jam_s1");
    CHECK(j["runs"][0]["mode"] == "none");
    CHECK(j["runs"][7]["sequence"] == "depot_s1");
    CHECK(j["runs"][7]["scenario"] == "depot");
    CHECK(j["runs"][7]["mode"] == "full");
    CHECK(j["runs"][7]["live_labels"]["candidates"]["points"].get<std::size_t>() > 0);
    CHECK(j["data_dir"].is_null());
    const cv::Mat plot = cv::imread(j["trajectory_plot"].get<std::string>(), cv::IMREAD_COLOR);
    CHECK(plot.cols == 2 * 640);
    CHECK(plot.rows == 560 + 260);  // the top views above the position errors
    const std::string figure = j["figure"].get<std::string>();
    CHECK(fs::path(figure).parent_path() == dir / "out");
    const cv::Mat frame = cv::imread(figure, cv::IMREAD_COLOR);
    CHECK(frame.cols == 1241);
    CHECK(frame.rows == 376);
    // the temporary sequences are gone; no other file was left in the output folder
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir / "out")) files += e.is_regular_file(), (void)e;
    CHECK(files == 2);

    // --data-dir keeps the sequences where asked; the text table names every run
    REQUIRE(run_cli({"demo", "--frames", "10", "--seeds", "2", "--features", "500", "--out-dir", (dir / "out2").string(),
                     "--data-dir", (dir / "data").string()},
                    out, err) == 0);
    CHECK(fs::exists(dir / "data" / "sequences" / "jam_s2" / "image_0" / "000009.png"));
    CHECK(fs::exists(dir / "data" / "poses" / "depot_s1.txt"));
    CHECK(out.find("| depot_s2 | boxdrop |") != std::string::npos);
    CHECK(out.find("| depot | boxdrop | 2 |") != std::string::npos);  // the summary over the two seeds
    CHECK(out.find("trajectory plot: ") != std::string::npos);
    CHECK(out.find("simulated sequences: ") != std::string::npos);
    // run without --model: mode full takes the embedded default model
    REQUIRE(run_cli({"run", "--kitti-odom", (dir / "data").string(), "--seq", "depot_s1", "--mode", "full", "--features",
                     "500", "--out", (dir / "t.txt").string(), "--json"},
                    out, err) == 0);
    CHECK(nlohmann::json::parse(out)["frames"] == 10);

    CHECK(run_cli({"demo", "--frames", "3"}, out, err) == cli::kExitBadInput);
}

TEST_CASE("run_demo refuses what it cannot run", "[demo]") {
    vo::DemoConfig c;
    c.model = cli::default_model();
    c.out_dir = scratch("mlpslam_test_demo_refusals");
    c.modes = {FilterMode::Cfp};
    CHECK_THROWS_AS(vo::run_demo(c), InvalidArgument);
    c.modes = {FilterMode::None};
    c.sequences = {{sim::Scenario::Parked, {1}, 10}, {sim::Scenario::Parked, {2}, 10}};
    CHECK_THROWS_AS(vo::run_demo(c), InvalidArgument);
    c.sequences = {{sim::Scenario::Parked, {}, 10}};  // no seed
    CHECK_THROWS_AS(vo::run_demo(c), InvalidArgument);
    c.sequences = {{sim::Scenario::Parked, {1}, 10}};
    c.figure_sequence = 1;
    CHECK_THROWS_AS(vo::run_demo(c), InvalidArgument);
    c.figure_sequence = 0;
    c.out_dir.clear();
    CHECK_THROWS_AS(vo::run_demo(c), InvalidArgument);
}
