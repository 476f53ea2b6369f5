// mlpslam classify-eval in-process: JSON shape, determinism, filters, generalisation mode,
// the files it writes, and bad input.

#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/cli.hpp>
#include <mlpslam/io/labelled_csv.hpp>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace mlpslam;
namespace fs = std::filesystem;

namespace {

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() / ("mlpslam_baselines_" + std::to_string(std::rand()) + "_" +
                                            std::to_string(reinterpret_cast<std::uintptr_t>(this)));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

struct Run {
    int status;
    std::string out, err;
};

Run run(const std::vector<std::string>& args) {
    std::ostringstream out, err;
    std::vector<std::string> full{"mlpslam"};
    full.insert(full.end(), args.begin(), args.end());
    const int status = cli::run(full, out, err);
    return {status, out.str(), err.str()};
}

std::string write_synthetic(const TempDir& dir, const std::string& name, std::uint64_t seed, std::size_t frames) {
    testing::SyntheticDatasetConfig config;
    config.seed = seed;
    config.frames = frames;
    const auto path = (dir.path / name).string();
    write_labelled_csv(path, testing::make_synthetic_dataset(config));
    return path;
}

}  // namespace

TEST_CASE("classify-eval --json: shape and fixed-seed determinism", "[baselines][cli]") {
    TempDir dir;
    const auto csv = write_synthetic(dir, "syn.csv", 4, 8);
    const auto a = run({"classify-eval", "--data", csv, "--seed", "3", "--json"});
    INFO(a.err);
    REQUIRE(a.status == 0);
    const auto j = nlohmann::json::parse(a.out);
    REQUIRE(j.size() == 2);
    REQUIRE(j.contains("methods"));
    REQUIRE(j.contains("split"));
    for (const char* k : {"train", "test", "validation"}) CHECK(j["split"][k].get<std::size_t>() > 0);
    CHECK(j["split"]["train"].get<double>() / j["split"]["test"].get<double>() == Approx(3.5).epsilon(0.05));
    std::vector<std::string> names;
    for (const auto& m : j["methods"]) {
        names.push_back(m["name"]);
        for (const char* k : {"accuracy", "precision", "recall", "f1", "us_per_1k"}) {
            INFO(m["name"] << " " << k);
            REQUIRE(m[k].is_number());
            CHECK(m[k].get<double>() >= 0.0);
        }
        CHECK(m["accuracy"].get<double>() <= 1.0);
        CHECK(m["params"].is_object());
        CHECK_FALSE(m.contains("accuracy_std"));
    }
#ifdef MLPSLAM_HAVE_LIBSVM
    CHECK(names == std::vector<std::string>{"mlp", "mlp+", "svm", "pointslot", "cfp", "epipolar"});
#else
    CHECK(names == std::vector<std::string>{"mlp", "mlp+", "pointslot", "cfp", "epipolar"});
#endif
    // the same seed gives the same numbers (timings aside)
    const auto b = run({"classify-eval", "--data", csv, "--seed", "3", "--json"});
    REQUIRE(b.status == 0);
    const auto k = nlohmann::json::parse(b.out);
    for (std::size_t m = 0; m < j["methods"].size(); ++m) {
        auto pa = j["methods"][m]["params"], pb = k["methods"][m]["params"];
        pa.erase("fit_s"), pb.erase("fit_s");
        CHECK(pa == pb);
        for (const char* key : {"accuracy", "precision", "recall", "f1"})
            CHECK(j["methods"][m][key] == k["methods"][m][key]);
    }
}

TEST_CASE("classify-eval --seeds gives mean and std, filters and generalisation mode run", "[baselines][cli]") {
    TempDir dir;
    const auto csv = write_synthetic(dir, "syn.csv", 4, 6);
    const auto other = write_synthetic(dir, "other.csv", 5, 6);
    const auto roc = (dir.path / "roc.csv").string();
    const auto split = (dir.path / "split.json").string();
    const auto r = run({"classify-eval", "--data", csv, "--seeds", "2", "--methods", "pointslot,epipolar,cfp",
                        "--drop-ambiguous", "--min-motion-px", "1", "--json", "--roc", roc, "--split-out", split});
    INFO(r.err);
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    REQUIRE(j["methods"].size() == 3);
    for (const auto& m : j["methods"]) {
        CHECK(m["accuracy_std"].is_number());
        CHECK(m["f1_std"].is_number());
        CHECK(m["params"]["fit_s"].size() == 2);  // per-seed values
    }
    // the filtered set drops the slow movers: e_Re separates better than without the filter
    const auto unfiltered = nlohmann::json::parse(
        run({"classify-eval", "--data", csv, "--seeds", "2", "--methods", "pointslot", "--json"}).out);
    CHECK(j["methods"][0]["accuracy"].get<double>() > unfiltered["methods"][0]["accuracy"].get<double>());
    std::ifstream roc_in(roc);
    std::string header;
    std::getline(roc_in, header);
    CHECK(header == "method,threshold,fpr,tpr");
    std::size_t lines = 0;
    for (std::string line; std::getline(roc_in, line);) ++lines;
    CHECK(lines > 10);
    std::ifstream split_in(split);
    const auto s = nlohmann::json::parse(split_in);
    CHECK(s["train"].size() == j["split"]["train"].get<std::size_t>());
    CHECK(s["scaling"] == nlohmann::json({"log1p", "raw", "log1p"}));

    const auto g = run({"classify-eval", "--train", csv, "--test", other, "--methods", "pointslot,cfp", "--json"});
    INFO(g.err);
    REQUIRE(g.status == 0);
    const auto gj = nlohmann::json::parse(g.out);
    CHECK(gj["methods"][0]["accuracy"].get<double>() > 0.6);
#ifdef MLPSLAM_HAVE_LIBSVM
    // svm+: the SVM with box-context rows after the errors (the path mlp+ takes)
    const auto plus = run({"classify-eval", "--data", csv, "--methods", "svm+", "--context-features", "depth_z,depth_m", "--json"});
    INFO(plus.err);
    REQUIRE(plus.status == 0);
    const auto pj = nlohmann::json::parse(plus.out);
    CHECK(pj["methods"][0]["name"] == "svm+");
    CHECK(pj["methods"][0]["params"]["context_features"] == nlohmann::json({"depth_z", "depth_m"}));
    CHECK(pj["methods"][0]["accuracy"].get<double>() > 0.6);
#endif
    CHECK(run({"classify-eval", "--data", csv, "--methods", "pointslot", "--context-features", "depth_q"}).status == 2);
    // human output: the Table 1 markdown with the paper's figures
    const auto h = run({"classify-eval", "--data", csv, "--methods", "pointslot,epipolar"});
    REQUIRE(h.status == 0);
    CHECK(h.out.find("| Method |") != std::string::npos);
    CHECK(h.out.find("81.36") != std::string::npos);
    CHECK(h.out.find("60.10") != std::string::npos);
}

TEST_CASE("classify-eval --no-timings: two runs compare byte for byte", "[baselines][cli]") {
    TempDir dir;
    const auto csv = write_synthetic(dir, "syn.csv", 4, 6);
    const std::vector<std::string> args{"classify-eval", "--data",  csv,      "--seeds", "2", "--methods",
                                        "mlp,mlp+,pointslot,cfp,epipolar", "--mlp-hidden", "8", "--no-timings"};
    for (const bool json : {true, false}) {
        auto with = args;
        if (json) with.push_back("--json");
        const auto a = run(with), b = run(with);
        INFO(a.err);
        REQUIRE(a.status == 0);
        REQUIRE(b.status == 0);
        CHECK(a.out == b.out);
        CHECK(a.out.find("us_per_1k") == std::string::npos);
        CHECK(a.out.find("fit_s") == std::string::npos);
    }
    // with timings the same metrics, plus the times
    auto timed = args;
    timed.pop_back();
    timed.push_back("--json");
    auto untimed = args;
    untimed.push_back("--json");
    const auto t = nlohmann::json::parse(run(timed).out), u = nlohmann::json::parse(run(untimed).out);
    for (std::size_t m = 0; m < t["methods"].size(); ++m) {
        CHECK(t["methods"][m]["f1"] == u["methods"][m]["f1"]);
        CHECK(t["methods"][m].contains("us_per_1k"));
    }
}

TEST_CASE("classify-eval refuses NaN and out-of-range numbers, and widths beyond the limits", "[baselines][cli]") {
    TempDir dir;
    const auto csv = write_synthetic(dir, "syn.csv", 4, 3);
    for (const char* bad : {"nan", "-1", "inf"}) {
        const auto r = run({"classify-eval", "--data", csv, "--methods", "pointslot", "--min-motion-px", bad});
        INFO(bad << ": " << r.err);
        CHECK(r.status == 2);
        CHECK_THAT(r.err, Catch::Contains("min-motion-px"));
    }
    const auto wide = run({"classify-eval", "--data", csv, "--methods", "mlp", "--mlp-hidden", "100000"});
    CHECK(wide.status == 2);
    CHECK_THAT(wide.err, Catch::Contains("4096"));
}

TEST_CASE("classify-eval: bad input exits 2 with a message", "[baselines][cli]") {
    TempDir dir;
    // a CSV with only the paper's eleven columns
    LabelledDataset plain;
    for (int i = 0; i < 40; ++i) {
        LabelledPoint p;
        p.label = static_cast<std::uint8_t>(i % 2);
        p.e_reprojection_px2 = static_cast<float>(i);
        p.z1 = 10.0f;
        plain.append(p);
    }
    const auto plain_csv = (dir.path / "plain.csv").string();
    write_labelled_csv(plain_csv, plain);
    auto r = run({"classify-eval", "--data", plain_csv, "--min-motion-px", "1", "--methods", "pointslot"});
    CHECK(r.status == 2);
    CHECK(r.err.find("motion_px") != std::string::npos);
    r = run({"classify-eval", "--data", plain_csv, "--drop-ambiguous", "--methods", "pointslot"});
    CHECK(r.status == 2);
    CHECK(r.err.find("ambiguous") != std::string::npos);
    r = run({"classify-eval", "--data", plain_csv, "--methods", "cfp"});
    CHECK(r.status == 2);
    CHECK(r.err.find("track") != std::string::npos);
    r = run({"classify-eval", "--data", plain_csv, "--methods", "pointslot", "--json"});
    CHECK(r.status == 0);

    const auto empty = (dir.path / "empty.csv").string();
    std::ofstream(empty) << "";
    r = run({"classify-eval", "--data", empty});
    CHECK(r.status == 2);
    CHECK(r.err.find("empty.csv") != std::string::npos);
    CHECK(r.err.find("no data rows") != std::string::npos);

    r = run({"classify-eval", "--data", (dir.path / "missing.csv").string()});
    CHECK(r.status == 2);
    r = run({"classify-eval", "--data", plain_csv, "--methods", "nonsense"});
    CHECK(r.status == 2);
    CHECK(r.err.find("nonsense") != std::string::npos);
    r = run({"classify-eval", "--data", plain_csv, "--scaling", "cube"});
    CHECK(r.status == 2);
    r = run({"classify-eval"});
    CHECK(r.status == 2);
}

// Writes a synthetic CSV for manual runs: MLPSLAM_SYNTHETIC_CSV=path mlpslam_tests "[.write-synthetic]"
TEST_CASE("write the synthetic CSV for manual runs", "[.write-synthetic]") {
    const char* path = std::getenv("MLPSLAM_SYNTHETIC_CSV");
    REQUIRE(path != nullptr);
    testing::SyntheticDatasetConfig config;
    if (const char* f = std::getenv("MLPSLAM_SYNTHETIC_FRAMES")) config.frames = std::stoul(f);
    write_labelled_csv(path, testing::make_synthetic_dataset(config));
}
