// The library's third use: every classifier evaluated directly on the committed labelled
// CSV built from the real KITTI drive (data/kitti_raw_2011_09_26_0001_k1.csv).
#include <catch2/catch.hpp>

#include "mlpslam/cli.hpp"

#include <mlpslam/io/labelled_csv.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

using Catch::Matchers::Contains;

namespace {

std::string real_csv() {
    const std::filesystem::path p = std::filesystem::path(MLPSLAM_SOURCE_DIR) / "data" / "kitti_raw_2011_09_26_0001_k1.csv";
    if (!std::filesystem::exists(p)) FAIL("the committed real labelled CSV is missing: " << p.string());
    return p.string();
}

nlohmann::json classify_eval(std::vector<std::string> extra) {
    std::vector<std::string> args{"mlpslam", "classify-eval", "--data", real_csv(), "--json", "--svm-grid-points", "800"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::ostringstream out, err;
    const int status = mlpslam::cli::run(args, out, err);
    INFO(err.str());
    REQUIRE(status == 0);
    return nlohmann::json::parse(out.str());
}

std::map<std::string, nlohmann::json> by_name(const nlohmann::json& j) {
    std::map<std::string, nlohmann::json> m;
    for (const auto& e : j["methods"]) m[e["name"].get<std::string>()] = e;
    return m;
}

}  // namespace

TEST_CASE("real data: every method runs on the filtered K=1 set, with sane fitted parameters", "[real]") {
    const auto j = classify_eval({"--drop-ambiguous", "--min-motion-px", "1", "--seed", "3"});
    const auto m = by_name(j);
    for (const char* name : {"mlp", "mlp+", "svm", "pointslot", "cfp", "epipolar"}) {
        INFO(name);
        REQUIRE(m.count(name) == 1);
        const auto& e = m.at(name);
        for (const char* metric : {"accuracy", "precision", "recall", "f1"}) {
            const double v = e[metric].get<double>();
            CHECK(std::isfinite(v));
            CHECK(v >= 0.0);
            CHECK(v <= 1.0);
        }
        CHECK(e["us_per_1k"].get<double>() > 0.0);
    }
    // The split is balanced and 70/20/10.
    const double train = j["split"]["train"], test = j["split"]["test"], val = j["split"]["validation"];
    CHECK(train > 1000);
    CHECK(test == Approx(train * 2.0 / 7.0).margin(4));
    CHECK(val == Approx(train / 7.0).margin(6));  // validation takes the rounding remainder of each class
    // Thresholds are finite and in a sane range (e_Re in px^2, e_D in px).
    const auto& ps = m.at("pointslot")["params"];
    CHECK(ps["tau_Re_px2"].get<double>() > 0.1);
    CHECK(ps["tau_Re_px2"].get<double>() < 1e4);
    const auto& ep = m.at("epipolar")["params"];
    CHECK(std::isfinite(ep["tau_D_px"].get<double>()));
    CHECK(ep["tau_D_px"].get<double>() < 100.0);
    const auto& cfp = m.at("cfp")["params"];
    CHECK(cfp["tau_Re_px2"].get<double>() > 0.0);
    CHECK(cfp["eps_m"].get<double>() > 0.0);
    const auto& svm = m.at("svm")["params"];
    CHECK(svm["C"].get<double>() > 0.0);
    CHECK(svm["gamma"].get<double>() > 0.0);
    // The learned classifiers beat e_D only, which is blind on this drive (docs/results.md).
    const double epipolar = m.at("epipolar")["accuracy"];
    CHECK(epipolar < 0.6);
    for (const char* learned : {"mlp", "mlp+", "svm"}) {
        INFO(learned);
        CHECK(m.at(learned)["accuracy"].get<double>() > epipolar + 0.05);
    }
    // The MLP given its box's depth statistics and position beats the same MLP without them.
    CHECK(m.at("mlp+")["f1"].get<double>() > m.at("mlp")["f1"].get<double>() + 0.05);
}

TEST_CASE("real data: results are identical for a fixed seed and change with the seed", "[real]") {
    const std::vector<std::string> args{"--drop-ambiguous", "--min-motion-px", "1", "--methods", "mlp,mlp+,pointslot,cfp",
                                        "--seed", "5"};
    const auto a = by_name(classify_eval(args));
    const auto b = by_name(classify_eval(args));
    for (const char* name : {"mlp", "mlp+", "pointslot", "cfp"}) {
        INFO(name);
        CHECK(a.at(name)["accuracy"] == b.at(name)["accuracy"]);
        CHECK(a.at(name)["f1"] == b.at(name)["f1"]);
    }
    CHECK(a.at("pointslot")["params"]["tau_Re_px2"] == b.at("pointslot")["params"]["tau_Re_px2"]);
    auto other = args;
    other.back() = "6";
    const auto c = by_name(classify_eval(other));
    CHECK(c.at("mlp")["accuracy"] != a.at("mlp")["accuracy"]);
}

TEST_CASE("real data: the filters name what they need and change what they keep", "[real]") {
    const auto all = classify_eval({"--methods", "pointslot"});
    const auto filtered = classify_eval({"--methods", "pointslot", "--drop-ambiguous", "--min-motion-px", "1"});
    CHECK(all["split"]["train"].get<int>() > filtered["split"]["train"].get<int>());
    const auto ds = mlpslam::read_labelled_csv(real_csv());
    CHECK(ds.extra_index("motion_px"));
    CHECK(ds.extra_index("ambiguous"));
}
