// `mlpslam suite` on a tiny runs folder written here (no simulation, no VO run): the report
// round trip (Markdown, box plots, summary JSON, check table, exit status), missing and malformed
// runs, the plan's resume; and the box-plot drawer of opencv/box_plot.hpp.

#include "cli_support.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/opencv/box_plot.hpp>
#include <mlpslam/sim/sequence.hpp>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;
using Catch::Matchers::Contains;

namespace {

void write_text(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
}

/// What `mlpslam run --json` prints, cut down to the keys the suite reads.
void write_run(const fs::path& runs, const std::string& name, int rep, const std::string& mode, double ate,
               int frames = 20, bool live = false) {
    nlohmann::json j{{"sequence", "00"},
                     {"mode", mode},
                     {"frames", frames},
                     {"failures", nlohmann::json::array()},
                     {"translation_unobservable_frames", 0},
                     {"ate_rmse_m", ate}};
    if (mode == "full") j["failures"].push_back({{"frame", 7}, {"reason", "too few inliers"}});
    if (live)
        j["live_labels"] = {{"candidates", {{"precision", 0.9}, {"recall", 0.8}, {"f1", 0.85}, {"points", 40}}},
                            {"observable", {{"precision", 0.9}, {"recall", 0.6}, {"f1", 0.72}, {"points", 30}}},
                            {"static_point_loss", 0.04},
                            {"in_box", {{"f1", 0.5}}}};
    write_text(runs / name / std::to_string(rep) / (mode + ".json"), j.dump());
}

/// Counts the pixels of `image` (BGR) that are not white.
int non_white(const cv::Mat& image) {
    int n = 0;
    for (int r = 0; r < image.rows; ++r)
        for (int c = 0; c < image.cols; ++c) n += image.at<cv::Vec3b>(r, c) != cv::Vec3b(255, 255, 255);
    return n;
}

}  // namespace

TEST_CASE("box plots: one panel per scenario, one box per mode, the expected size, ink on white", "[suite][plot]") {
    std::vector<opencv::BoxPanel> panels(2);
    panels[0].title = "parked";
    panels[0].boxes = {{"none", opencv::plot_colour(0), {2.0, 3.0, 4.0, 2.5, 3.5}},
                       {"oracle", opencv::plot_colour(1), {1.0, 1.1, 0.9, 1.0, 1.2}},
                       {"full", opencv::plot_colour(2), {1.1, std::nan(""), 1.3}}};
    panels[1].title = "junction";
    panels[1].boxes = {{"none", opencv::plot_colour(0), {}}, {"full", opencv::plot_colour(2), {0.5}}};
    const int width = opencv::box_plot_width(3);
    CHECK(width == 360);
    CHECK(opencv::box_plot_width(9) == 72 + 84 * 9);
    const cv::Mat image = opencv::draw_box_plots(panels, width, 300);
    CHECK(image.cols == 2 * width);
    CHECK(image.rows == 300);
    CHECK(image.type() == CV_8UC3);
    const cv::Mat left = image(cv::Rect(0, 0, width, 300)), right = image(cv::Rect(width, 0, width, 300));
    CHECK(non_white(left) > 2000);
    CHECK(non_white(right) > 500);
    // the first box's fill, a light tint of its colour, sits between its quartiles (2.5 and 3.5 m)
    bool tinted = false;
    for (int r = 40; r < 256 && !tinted; ++r) {
        const cv::Vec3b p = image.at<cv::Vec3b>(r, 56 + 48);
        tinted = p != cv::Vec3b(255, 255, 255) && p[0] > 200;
    }
    CHECK(tinted);
    CHECK_THROWS_AS(opencv::draw_box_plots({}, 400), InvalidArgument);
    CHECK_THROWS_AS(opencv::draw_box_plots(panels, 100), InvalidArgument);

    // linear from 0 while the values span under 30 x; logarithmic once one mode lost the track by
    // metres beside runs of centimetres, where a linear axis squeezes every good run onto its floor
    CHECK_FALSE(opencv::box_plot_log_scale(panels[0]));
    opencv::BoxPanel lost;
    lost.title = "overtake";
    lost.boxes = {{"none", opencv::plot_colour(0), {36.9, 33.7, 40.1}}, {"oracle", opencv::plot_colour(1), {0.15, 0.26, 1.05}},
                  {"full", opencv::plot_colour(2), {0.19, 0.33, 0.0, std::nan("")}}};
    CHECK(opencv::box_plot_log_scale(lost));
    // the oracle's highest run (1.05 m) sits a third up the axis, not on its floor as on a linear
    // one (1.05 / 46 of the height): ink in its column above the lowest fifth of the plot area
    // (inside the frame, whose top row is ink in every image)
    const int oracle_x = 56 + static_cast<int>((width - 56 - 16) * 1.5 / 3.0);
    auto raised = [&](const cv::Mat& image) {
        for (int r = 40 + 1; r < 40 + (300 - 40 - 44) * 4 / 5; ++r) {
            const cv::Vec3b p = image.at<cv::Vec3b>(r, oracle_x);
            if (p != cv::Vec3b(255, 255, 255) && p != cv::Vec3b(225, 225, 225)) return true;
        }
        return false;
    };
    CHECK(raised(opencv::draw_box_plots(std::span<const opencv::BoxPanel>(&lost, 1), width, 300)));
    lost.y_scale = opencv::AxisScale::Linear;
    CHECK_FALSE(opencv::box_plot_log_scale(lost));
    CHECK_FALSE(raised(opencv::draw_box_plots(std::span<const opencv::BoxPanel>(&lost, 1), width, 300)));
    panels[0].y_scale = opencv::AxisScale::Log;
    CHECK(opencv::box_plot_log_scale(panels[0]));
    opencv::BoxPanel nothing;
    nothing.boxes = {{"none", opencv::plot_colour(0), {0.0, std::nan("")}}};
    CHECK_FALSE(opencv::box_plot_log_scale(nothing));
    nothing.y_scale = opencv::AxisScale::Log;  // no positive value: still drawn, on a decade of its own
    CHECK(opencv::draw_box_plots(std::span<const opencv::BoxPanel>(&nothing, 1), width, 300).rows == 300);
}

TEST_CASE("mlpslam suite report: Markdown, box plots, summary JSON, checks, and the exit status", "[suite][cli]") {
    const fs::path dir = scratch("mlpslam_test_suite_report");
    const fs::path suite = dir / "suite.txt", runs = dir / "runs", out = dir / "report" / "report.md",
                   figures = dir / "report" / "figures", summary = dir / "summary.json";
    write_text(suite, "# tiny\nscenario parked 1-2 20 movers-hurt\nscenario junction 1-2 20 none\nmodes none,oracle,full\n");
    for (int seed : {1, 2}) {
        write_run(runs, "parked", seed, "none", 3.0 + seed);
        write_run(runs, "parked", seed, "oracle", 1.0);
        write_run(runs, "parked", seed, "full", 1.1, 20, true);
        write_run(runs, "junction", seed, "none", 1.0);
        write_run(runs, "junction", seed, "oracle", 1.0);
        write_run(runs, "junction", seed, "full", 0.9);
    }
    fs::create_directories(out.parent_path());
    const std::vector<std::string> args{"--quiet", "suite",     "report",          "--suite",     suite.string(),
                                        "--runs",  runs.string(), "--out",         out.string(), "--figures",
                                        figures.string(), "--json", summary.string()};
    std::string stdout_text, stderr_text;
    REQUIRE(run_cli(args, stdout_text, stderr_text) == 0);
    CHECK(stderr_text.empty());
    CHECK_THAT(stdout_text, Contains("PASS    purpose        parked"));
    CHECK_THAT(stdout_text, Contains("purpose: 1 of 1 pass"));
    const std::string md = slurp(out);
    CHECK_THAT(md, Contains("| parked | movers-hurt | purpose | PASS |"));
    CHECK_THAT(md, Contains("| none | 2 | 4.500 | 4.000-5.000 | - | - | - | 0 |"));
    // one failed frame a run; the observable candidates' scores and the static-point loss read
    // from live_labels.observable and live_labels.static_point_loss
    CHECK_THAT(md, Contains("| full | 2 | 1.100 | 1.100-1.100 | 0.850 | 0.900 / 0.600 / 0.720 | 0.040 | 2 |"));
    CHECK_THAT(md, Contains("- full vs none: full lower on 2 of 2"));
    CHECK_THAT(md, Contains("![parked: ATE per mode](figures/suite_parked.png)"));
    for (const char* name : {"parked", "junction"}) {
        const cv::Mat png = cv::imread((figures / ("suite_" + std::string(name) + ".png")).string());
        REQUIRE_FALSE(png.empty());
        CHECK(png.cols == opencv::box_plot_width(3));
        CHECK(png.rows == 420);
    }
    const auto j = nlohmann::json::parse(slurp(summary));
    CHECK(j["entries"].size() == 2);
    CHECK(j["entries"][0]["modes"][0]["median"].get<double>() == Approx(4.5));
    CHECK(j["entries"][0]["modes"][0]["ate_rmse_m"]["2"].get<double>() == Approx(5.0));
    CHECK(j["entries"][0]["paired"][0]["wins"] == 2);
    const auto& full_summary = j["entries"][0]["modes"][2];
    CHECK(full_summary["mode"] == "full");
    CHECK(full_summary["observable_f1_median"].get<double>() == Approx(0.72));
    CHECK(full_summary["observable_recall_median"].get<double>() == Approx(0.6));
    CHECK(full_summary["static_point_loss_median"].get<double>() == Approx(0.04));
    CHECK(j["entries"][0]["modes"][0]["observable_f1_median"].is_null());  // none scores nothing
    CHECK(j["checks"][0]["name"] == "movers-hurt");
    CHECK(j["checks"][0]["passed"] == true);

    // a purpose that fails: status 1, the check named on stderr, the report still written
    write_run(runs, "parked", 1, "none", 1.2);
    write_run(runs, "parked", 2, "none", 1.2);
    fs::remove(out);
    CHECK(run_cli(args, stdout_text, stderr_text) == 1);
    CHECK_THAT(stderr_text, Contains("1 purpose check failed: parked movers-hurt"));
    CHECK_THAT(stdout_text, Contains("FAIL    purpose        parked"));
    CHECK_THAT(slurp(out), Contains("| parked | movers-hurt | purpose | **FAIL** |"));

    // a missing run: status 1, named on stderr and in the report
    write_run(runs, "parked", 1, "none", 4.0);
    write_run(runs, "parked", 2, "none", 5.0);
    fs::remove(runs / "junction" / "2" / "full.json");
    CHECK(run_cli(args, stdout_text, stderr_text) == 1);
    CHECK_THAT(stderr_text, Contains("1 of 12 runs missing"));
    CHECK_THAT(stderr_text, Contains("junction seed 2 full: " + (runs / "junction" / "2" / "full.json").string()));
    CHECK_THAT(slurp(out), Contains("## Missing runs"));

    // a malformed JSON names its file (bad input: status 2); so does a run of another length
    write_text(runs / "junction" / "2" / "full.json", "{\"ate_rmse_m\": 0.9, \"frames\": 2");
    CHECK(run_cli(args, stdout_text, stderr_text) == 2);
    CHECK_THAT(stderr_text, Contains((runs / "junction" / "2" / "full.json").string() + ": not valid JSON"));
    write_run(runs, "junction", 2, "full", 0.9, 60);
    CHECK(run_cli(args, stdout_text, stderr_text) == 2);
    CHECK_THAT(stderr_text, Contains("is a run of 60 frames, the suite's scenario has 20"));
    write_text(runs / "junction" / "2" / "full.json", "{\"frames\": 20, \"failures\": []}");
    CHECK(run_cli(args, stdout_text, stderr_text) == 2);
    CHECK_THAT(stderr_text, Contains("has no number 'ate_rmse_m'"));

    // an unknown scenario is refused with the suite's file and line
    write_text(dir / "bad.txt", "scenario parkd 1 20 none\n");
    CHECK(run_cli({"suite", "report", "--suite", (dir / "bad.txt").string(), "--runs", runs.string(), "--out",
                   out.string()},
                  stdout_text, stderr_text) == 2);
    CHECK_THAT(stderr_text, Contains((dir / "bad.txt").string() + ":1:2: unknown scenario 'parkd' (parked,"));
    fs::remove_all(dir);
}

TEST_CASE("mlpslam suite plan: one shell line per job, completed runs and present sequences left out", "[suite][cli]") {
    const fs::path dir = scratch("mlpslam_test_suite_plan");
    const fs::path suite = dir / "suite.txt", runs = dir / "runs", data = dir / "data";
    write_text(suite, "scenario parked 1-2 20 none\ndrive 2011_09_26 2011_09_26_drive_0001_sync 0 none\n"
                      "modes none,mlp,epipolar\n");
    const std::vector<std::string> args{"--quiet", "suite", "plan", "--suite", suite.string(), "--data", data.string(),
                                        "--runs", runs.string(), "--binary", "bin/mlpslam", "--repo", "/repo"};
    std::string out, err;
    REQUIRE(run_cli(args, out, err) == 0);
    std::vector<std::string> lines;
    {
        std::istringstream in(out);
        for (std::string l; std::getline(in, l);) lines.push_back(l);
    }
    REQUIRE(lines.size() == 1 + 2 + 1 + 9);
    CHECK(lines[0] == "# simulate");
    CHECK_THAT(lines[1], Contains("bin/mlpslam --quiet simulate --out " + (data / "parked_s1_f20.tmp").string() +
                                  " --seq 00 --scenario parked --frames 20 --seed 1 > /dev/null && mv -T "));
    CHECK(lines[3] == "# run");
    CHECK_THAT(lines[4], Contains("bin/mlpslam --quiet run --threads 1 --kitti-odom " + (data / "parked_s1_f20").string() +
                                  " --seq 00 --mode none --json --out "));
    CHECK_THAT(lines[5], Contains("--mode mlp --model /repo/data/models/mlp_kitti_0001_k1.txt --json"));
    CHECK_THAT(lines[6], Contains("--mode epipolar --fit-on /repo/data/kitti_raw_2011_09_26_0001_k1.csv --json"));
    CHECK_THAT(lines[10], Contains("run --threads 1 --kitti-raw ../shared/data/kitti_raw/2011_09_26 --drive "
                                   "2011_09_26_drive_0001_sync --first 0 --mode none"));
    CHECK_THAT(lines[4], Contains(" > " + (runs / "parked" / "1" / "none.json.tmp").string() + " && mv "));

    // seed 1 done (a cut-short JSON is not), seed 2's sequence simulated: neither is simulated again
    for (const char* mode : {"none", "mlp", "epipolar"}) write_run(runs, "parked", 1, mode, 1.0);
    write_text(runs / "parked" / "2" / "none.json", "{\"ate_rmse_m\": 1");
    write_text(data / "parked_s2_f20" / "poses" / "00.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
    const fs::path stamp = data / "parked_s2_f20" / "sequences" / "00" / "simulator.txt";
    write_text(stamp, "mlpslam simulator " + std::to_string(sim::simulator_version(sim::Scenario::Parked)) + "\n");
    REQUIRE(run_cli(args, out, err) == 0);
    CHECK(out.find("simulate --out") == std::string::npos);
    CHECK(out.find("--kitti-odom " + (data / "parked_s1_f20").string()) == std::string::npos);
    CHECK_THAT(out, Contains("--kitti-odom " + (data / "parked_s2_f20").string() + " --seq 00 --mode none"));
    CHECK(std::count(out.begin(), out.end(), '\n') == 2 + 3 + 3);

    // without --quiet the counts go to stderr
    REQUIRE(run_cli({"suite", "plan", "--suite", suite.string(), "--data", data.string(), "--runs", runs.string()}, out,
                    err) == 0);
    CHECK_THAT(err, Contains("0 simulations and 6 runs to do (3 of 9 runs complete)"));

    // seed 2's sequence rendered by an older simulator: rendered again, replacing it, with its runs
    write_text(stamp, "mlpslam simulator 1\n");
    REQUIRE(run_cli({"suite", "plan", "--suite", suite.string(), "--data", data.string(), "--runs", runs.string()}, out,
                    err) == 0);
    CHECK_THAT(out, Contains("--seed 2 > /dev/null && rm -rf " + (data / "parked_s2_f20").string() + " && mv -T "));
    CHECK_THAT(err, Contains("1 simulations and 6 runs to do (3 of 9 runs complete)"));
    CHECK_THAT(err, Contains("1 sequence(s) rendered by another version of their scenario's simulator"));
    fs::remove_all(dir);
}
