// mlpslam train and mlpslam predict, run in-process.

#include "mlp_test_support.hpp"

#include "cli_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/mlp/io.hpp>
#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace mlpslam;
using test::run_cli;

namespace {

LabelledDataset toy_csv_dataset(std::size_t count, std::uint64_t seed, bool with_track = false) {
    const auto s = test::noisy_toy_set(count, seed);
    LabelledDataset ds;
    if (with_track) ds.extra_columns = {"track"};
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
        p.z1 = 10.0f + static_cast<float>(i % 7) + (p.label ? 0.0f : 3.0f * static_cast<float>(i % 3));
        p.id2 = static_cast<int>(i / 40) + 1;
        if (with_track) ds.append(p, std::vector<std::string>{std::to_string(i % 4)});
        else ds.append(p);
    }
    return ds;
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

TEST_CASE("mlpslam train --context-features saves an mlp+ model, predict reads its inputs back", "[mlp][cli]") {
    const auto dir = std::filesystem::temp_directory_path() / "mlpslam_test_mlp_cli_plus";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string csv = (dir / "toy.csv").string(), plain = (dir / "plain.csv").string(),
                      model = (dir / "plus.txt").string();
    write_labelled_csv(csv, toy_csv_dataset(800, 9, true));
    write_labelled_csv(plain, toy_csv_dataset(800, 9, false));
    std::string out, err;
    REQUIRE(run_cli({"train", "--data", csv, "--out", model, "--hidden", "8", "--epochs", "5", "--context-features",
                     "depth_z,box_u", "--json"},
                    out, err) == 0);
    CHECK(nlohmann::json::parse(out)["inputs"] == nlohmann::json({"e_I", "e_D", "e_Re", "depth_z", "box_u"}));
    const MlpModel m = load_mlp(model);
    CHECK(m.inputs == std::vector<std::string>{"e_I", "e_D", "e_Re", "depth_z", "box_u"});
    REQUIRE(run_cli({"predict", "--model", model, "--data", csv, "--json"}, out, err) == 0);
    CHECK(nlohmann::json::parse(out)["inputs"].size() == 5);
    // a CSV without the track column lacks depth_z: refused before any work, naming the input and the file
    const std::string pred = (dir / "pred.csv").string();
    CHECK(run_cli({"predict", "--model", model, "--data", plain, "--out", pred}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("'depth_z'") && Catch::Contains("plain.csv"));
    CHECK_FALSE(std::filesystem::exists(pred));
    // train refuses --context-features on a CSV without track
    CHECK(run_cli({"train", "--data", plain, "--out", model, "--context-features", "depth_z"}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("track"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("mlpslam train and predict refuse bad options and models before any work", "[mlp][cli]") {
    const auto dir = std::filesystem::temp_directory_path() / "mlpslam_test_mlp_cli_bad";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const std::string csv = (dir / "toy.csv").string(), model = (dir / "m.txt").string();
    write_labelled_csv(csv, toy_csv_dataset(400, 3));
    std::string out, err;
    // an output folder that does not exist: nothing written, not even the model
    CHECK(run_cli({"train", "--data", csv, "--out", model, "--epochs", "2", "--curves", "/nonexistent/c.csv"}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("/nonexistent/c.csv"));
    CHECK_FALSE(std::filesystem::exists(model));
    // --epochs 0 is refused, not read as "the preset's"
    CHECK(run_cli({"train", "--data", csv, "--out", model, "--epochs", "0"}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("--epochs"));
    // widths beyond the limits: a clear message, never bad_alloc, and no model its reader refuses
    CHECK(run_cli({"train", "--data", csv, "--out", model, "--hidden", "100000,100000"}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("--hidden") && Catch::Contains("4096"));
    CHECK(run_cli({"train", "--data", csv, "--out", model, "--hidden", "1,1,1,1,1,1,1,1,1,1,1,1,1,1,1,1"}, out, err) == 2);
    CHECK_FALSE(std::filesystem::exists(model));
    // a version-1 model with 4 inputs on a three-error CSV: refused, naming the input
    {
        std::ofstream f(dir / "dims4.txt");
        f << "mlpslam-mlp 1\ndims 4\nscaling raw raw raw raw\nmean 0 0 0 0\nstd 1 1 1 1\ntrained_on x\nlayers 1\n"
             "layer 4 2\n1 0 0 0\n0 1 0 0\nbias 0 0\nend\n";
    }
    CHECK(run_cli({"predict", "--model", (dir / "dims4.txt").string(), "--data", csv, "--json"}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("'input4'") && Catch::Contains("dims4.txt"));
    CHECK(out.empty());
    // a model with a non-UTF-8 trained_on prints valid JSON
    REQUIRE(run_cli({"train", "--data", csv, "--out", model, "--epochs", "2", "--hidden", "4"}, out, err) == 0);
    {
        std::string text = test::slurp(model);
        const auto at = text.find("trained_on ");
        text.insert(at + 11, "\xFF\xC3 ");
        std::ofstream(model) << text;
    }
    REQUIRE(run_cli({"predict", "--model", model, "--data", csv, "--json"}, out, err) == 0);
    CHECK_NOTHROW(nlohmann::json::parse(out));
    std::filesystem::remove_all(dir);
}

TEST_CASE("mlpslam calibrate fits a temperature on train's validation part and stores it in the model", "[mlp][cli][calibration]") {
    const auto dir = test::scratch("mlpslam_test_mlp_cli_calibrate");
    const std::string csv = (dir / "toy.csv").string(), model = (dir / "m.txt").string(),
                      calibrated = (dir / "c.txt").string(), report = (dir / "report.json").string();
    write_labelled_csv(csv, toy_csv_dataset(1500, 9));
    std::string out, err;
    REQUIRE(run_cli({"train", "--data", csv, "--out", model, "--hidden", "16", "--epochs", "30", "--seed", "2"}, out, err) == 0);
    const std::string model_text = test::slurp(model);
    CHECK_THAT(model_text, Catch::StartsWith("mlpslam-mlp 2\n"));

    REQUIRE(run_cli({"calibrate", "--model", model, "--data", csv, "--seed", "2", "--out", calibrated, "--report", report,
                     "--json"},
                    out, err) == 0);
    const auto j = nlohmann::json::parse(out);
    CHECK(nlohmann::json::parse(test::slurp(report)) == j);
    const double t = j["temperature"].get<double>();
    CHECK(t > 0.05);
    CHECK(t < 20.0);
    CHECK(j["threshold"].get<double>() == 0.5);
    // 1500 rows, about 750 per class: validation is 10 % of the smaller class twice, test 20 %
    const auto n_validation = j["validation"]["before"]["count"].get<std::size_t>();
    CHECK(n_validation > 120);
    CHECK(n_validation < 160);
    CHECK(j["validation"]["before"]["dynamic"].get<std::size_t>() * 2 == n_validation);
    CHECK(j["test"]["after"]["count"].get<std::size_t>() > 2 * n_validation - 4);
    CHECK(j["validation"]["before"]["temperature"] == 1.0);
    CHECK(j["validation"]["after"]["nll"].get<double>() <= j["validation"]["before"]["nll"].get<double>() + 1e-12);
    CHECK(j["validation"]["after"]["bins"].size() == 10);
    // threshold 0.5: temperature scaling changes no decision
    CHECK(j["test"]["decisions_after"] == j["test"]["decisions_before"]);
    CHECK(test::slurp(model) == model_text);  // the input model is left as it was

    const MlpModel m = load_mlp(calibrated);
    REQUIRE(m.temperature.has_value());
    CHECK(static_cast<double>(*m.temperature) == t);
    CHECK_FALSE(m.threshold.has_value());
    CHECK_THAT(m.trained_on, Catch::Contains("; temperature fitted on the validation part of split seed 2 (" +
                                             std::to_string(n_validation) + " rows)"));
    CHECK_THAT(test::slurp(calibrated), Catch::StartsWith("mlpslam-mlp 3\n"));
    // predict reads it; calibrating it again replaces the temperature and the note
    REQUIRE(run_cli({"predict", "--model", calibrated, "--data", csv, "--json"}, out, err) == 0);
    REQUIRE(run_cli({"calibrate", "--model", calibrated, "--data", csv, "--seed", "2", "--out", calibrated, "--threshold",
                     "0.7"},
                    out, err) == 0);
    CHECK_THAT(out, Catch::Contains("temperature") && Catch::Contains("validation") && Catch::Contains("ECE"));
    const MlpModel again = load_mlp(calibrated);
    CHECK(again.temperature == m.temperature);  // fitted on the raw logits: the same T
    CHECK(again.threshold == 0.7f);
    CHECK(again.trained_on == m.trained_on);
    // a stricter threshold labels fewer points dynamic
    REQUIRE(run_cli({"calibrate", "--model", model, "--data", csv, "--seed", "2", "--out", calibrated, "--threshold",
                     "0.7", "--json"},
                    out, err) == 0);
    const auto strict = nlohmann::json::parse(out);
    const auto dynamic = [](const nlohmann::json& cm) { return cm["tp"].get<int>() + cm["fp"].get<int>(); };
    CHECK(dynamic(strict["test"]["decisions_after"]) <= dynamic(strict["test"]["decisions_before"]));

    // refused before any work: a threshold outside (0, 1), an output folder that does not exist,
    // a report on the same path as the model, a model that does not exist
    const std::string fresh = (dir / "fresh.txt").string();
    for (const char* bad : {"1", "0", "1.5", "nan"}) {
        INFO(bad);
        CHECK(run_cli({"calibrate", "--model", model, "--data", csv, "--out", fresh, "--threshold", bad}, out, err) == 2);
    }
    CHECK(run_cli({"calibrate", "--model", model, "--data", csv, "--out", "/nonexistent/c.txt"}, out, err) == 2);
    CHECK_THAT(err, Catch::Contains("--out"));
    CHECK(run_cli({"calibrate", "--model", model, "--data", csv, "--out", fresh, "--report", fresh}, out, err) == 2);
    CHECK(run_cli({"calibrate", "--model", (dir / "missing.txt").string(), "--data", csv, "--out", fresh}, out, err) == 2);
    CHECK_FALSE(std::filesystem::exists(fresh));
    std::filesystem::remove_all(dir);
}
