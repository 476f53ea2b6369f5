// mlpslam train and mlpslam predict, run in-process.

#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/dataset.hpp>
#include <mlpslam/mlp_io.hpp>
#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace mlpslam;

namespace {

LabelledDataset toy_csv_dataset(std::size_t count, std::uint64_t seed) {
    const auto s = test::noisy_toy_set(count, seed);
    LabelledDataset ds;
    for (std::size_t i = 0; i < count; ++i) {
        LabelledPoint p;
        p.u1 = static_cast<float>(i % 1000);
        p.v1 = 100;
        p.z1 = 10;
        p.id1 = 0;
        p.u2 = p.u1 + 1;
        p.v2 = 100;
        p.id2 = 1;
        p.label = s.y[i];
        p.e_intensity = s.x(kIntensityFeature, i);
        p.e_epipolar_px = s.x(kEpipolarFeature, i);
        p.e_reprojection_px2 = s.x(kReprojectionFeature, i);
        ds.append(p);
    }
    return ds;
}

int run_cli(const std::vector<std::string>& args, std::string& out, std::string& err) {
    std::ostringstream o, e;
    std::vector<std::string> full{"mlpslam"};
    full.insert(full.end(), args.begin(), args.end());
    const int status = cli::run(full, o, e);
    out = o.str();
    err = e.str();
    return status;
}

}  // namespace

TEST_CASE("mlpslam train and predict", "[mlp][cli]") {
    const auto dir = std::filesystem::temp_directory_path() / "mlpslam_test_mlp_cli";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string csv = (dir / "toy.csv").string(), model = (dir / "m.txt").string();
    write_labelled_csv(csv, toy_csv_dataset(1500, 9));

    std::string out, err;
    REQUIRE(run_cli({"train", "--data", csv, "--out", model, "--hidden", "16", "--epochs", "60", "--seed", "3", "--json"},
                    out, err) == 0);
    const auto j = nlohmann::json::parse(out);
    CHECK(j["shape"] == "3-16-2");
    CHECK(j["test_accuracy"].get<double>() > 0.75);
    CHECK(j["best_epoch"].get<int>() >= 1);
    CHECK(j["curves"] == model + ".curves.csv");
    REQUIRE(std::filesystem::exists(model + ".curves.csv"));
    {
        std::ifstream curves(model + ".curves.csv");
        std::string header;
        std::getline(curves, header);
        CHECK(header == "epoch,lr,train_loss,val_loss,val_accuracy");
        std::size_t rows = 0;
        for (std::string l; std::getline(curves, l);) ++rows;
        CHECK(rows == 60);
    }
    const MlpModel m = load_mlp(model);
    CHECK_THAT(m.trained_on, Catch::Contains("toy.csv") && Catch::Contains("seed 3"));

    const std::string pred = (dir / "pred.csv").string();
    REQUIRE(run_cli({"predict", "--model", model, "--data", csv, "--out", pred, "--json"}, out, err) == 0);
    const auto p = nlohmann::json::parse(out);
    CHECK(p["rows"] == 1500);
    CHECK(p["accuracy"].get<double>() > 0.75);
    CHECK(p["roc_auc"].get<double>() > 0.8);
    std::ifstream pf(pred);
    std::string header;
    std::getline(pf, header);
    CHECK(header == "row,line,label,predicted,p_dynamic");

    REQUIRE(run_cli({"predict", "--model", model, "--data", csv, "--backend", "scalar"}, out, err) == 0);
    CHECK_THAT(out, Catch::Contains("accuracy") && Catch::Contains("(scalar)"));

    // A damaged model file: exit status 2 and a message naming file and line.
    {
        std::ofstream bad(dir / "bad.txt");
        bad << "mlpslam-mlp 1\ndims 3\nscaling log1p raw\n";
    }
    CHECK(run_cli({"predict", "--model", (dir / "bad.txt").string(), "--data", csv}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("bad.txt:3"));
    CHECK(run_cli({"train", "--data", csv, "--out", model, "--preset", "fast"}, out, err) == 2);
    std::filesystem::remove_all(dir);
}
