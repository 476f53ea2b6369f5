// Temperature scaling and the operating point of the MLP: the fit, the reliability statistics,
// the weights file's version 3, and the classifier applying T and the threshold on every backend.

#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/mlp/calibration.hpp>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/random.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using namespace mlpslam;

namespace {

// n points: class-major logits with margins l1 - l0 ~ N(0, 3^2), labels drawn from
// softmax(logits / t0)[1].
struct SyntheticSet {
    std::vector<float> logits;
    std::vector<std::uint8_t> labels;
};

SyntheticSet synthetic_set(std::size_t n, double t0, std::uint64_t seed) {
    Rng rng(seed);
    SyntheticSet s{std::vector<float>(2 * n), std::vector<std::uint8_t>(n)};
    for (std::size_t i = 0; i < n; ++i) {
        s.logits[i] = static_cast<float>(2.0 * rng.normal());
        s.logits[n + i] = static_cast<float>(2.0 * rng.normal());
        const double p = 1.0 / (1.0 + std::exp(-(double(s.logits[n + i]) - double(s.logits[i])) / t0));
        s.labels[i] = rng.uniform() < p ? 1 : 0;
    }
    return s;
}

// `text` with `with` put in front of line `line` (1-based).
std::string insert_line(const std::string& text, std::size_t line, const std::string& with) {
    std::istringstream in(text);
    std::string out, l;
    for (std::size_t n = 1; std::getline(in, l); ++n) out += (n == line ? with + "\n" : "") + l + "\n";
    return out;
}

std::size_t line_count(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

}  // namespace

TEST_CASE("fit_temperature recovers the temperature the labels were drawn with", "[mlp][calibration]") {
    for (double t0 : {0.5, 1.0, 2.5}) {
        const SyntheticSet s = synthetic_set(40000, t0, 7);
        const TemperatureFit fit = fit_temperature(s.logits, s.labels);
        INFO("T0 " << t0 << ", fitted " << fit.temperature);
        CHECK(std::abs(fit.temperature - t0) < 0.04 * t0);
        CHECK_FALSE(fit.at_bound);
        CHECK(fit.nll_after <= fit.nll_before);
        CHECK(fit.evaluations < 100);
        // deterministic, and the minimum: T a little off on either side is worse
        CHECK(fit_temperature(s.logits, s.labels).temperature == fit.temperature);
        for (double f : {0.97, 1.03})
            CHECK(calibration_stats(s.logits, s.labels, f * fit.temperature).nll > fit.nll_after);
        // calibrated, the reliability curve is close to the diagonal
        const CalibrationStats before = calibration_stats(s.logits, s.labels);
        const CalibrationStats after = calibration_stats(s.logits, s.labels, fit.temperature);
        CHECK(after.ece < 0.02);
        CHECK(std::abs(after.nll - fit.nll_after) < 1e-12);
        if (t0 != 1.0) CHECK(after.ece < before.ece);
    }
    // logits without information: the fit runs to the upper bound (p -> 0.5 everywhere)
    SyntheticSet noise = synthetic_set(2000, 1.0, 3);
    Rng rng(5);
    for (auto& y : noise.labels) y = rng.uniform() < 0.5 ? 1 : 0;
    const TemperatureFit flat = fit_temperature(noise.logits, noise.labels);
    CHECK(flat.temperature > 5.0);
    // perfectly separated: the lower bound
    const std::vector<float> separated{1, -1, 0.5f, -0.5f, -1, 1, -0.5f, 0.5f};
    const std::vector<std::uint8_t> sep_labels{0, 1, 0, 1};
    const TemperatureFit sharp = fit_temperature(separated, sep_labels);
    CHECK(sharp.at_bound);
    CHECK(sharp.temperature == Approx(kMlpMinTemperature).epsilon(1e-5));
}

TEST_CASE("calibration_stats: NLL, Brier, ECE and the bins of a hand-made set", "[mlp][calibration]") {
    // four points at p = 0.25 (one dynamic), four at p = 0.9 (three dynamic)
    const float m1 = static_cast<float>(std::log(0.25 / 0.75)), m2 = static_cast<float>(std::log(0.9 / 0.1));
    std::vector<float> logits(16, 0.0f);
    for (std::size_t i = 0; i < 4; ++i) logits[8 + i] = m1;
    for (std::size_t i = 4; i < 8; ++i) logits[8 + i] = m2;
    const std::vector<std::uint8_t> labels{1, 0, 0, 0, 1, 1, 1, 0};
    const CalibrationStats s = calibration_stats(logits, labels);
    CHECK(s.count == 8);
    CHECK(s.dynamic == 4);
    REQUIRE(s.bins.size() == 10);
    CHECK(s.bins[2].count == 4);
    CHECK(s.bins[2].lower == Approx(0.2));
    CHECK(s.bins[2].mean_predicted == Approx(0.25).epsilon(1e-6));
    CHECK(s.bins[2].observed_dynamic == Approx(0.25));
    CHECK(s.bins[9].count == 4);
    CHECK(s.bins[9].observed_dynamic == Approx(0.75));
    CHECK(std::isnan(s.bins[0].mean_predicted));
    CHECK(s.ece == Approx(0.5 * 0.15).epsilon(1e-5));
    CHECK(s.mce == Approx(0.15).epsilon(1e-5));
    const double nll = -(std::log(0.25) + 3 * std::log(0.75) + 3 * std::log(0.9) + std::log(0.1)) / 8;
    CHECK(s.nll == Approx(nll).epsilon(1e-6));
    const double brier = (0.75 * 0.75 + 3 * 0.25 * 0.25 + 3 * 0.1 * 0.1 + 0.9 * 0.9) / 8;
    CHECK(s.brier == Approx(brier).epsilon(1e-6));
    // p = 1 falls in the last bin; one class is fine for the statistics
    const std::vector<float> sure{0, 200};
    const std::vector<std::uint8_t> one{1};
    CHECK(calibration_stats(sure, one, 1.0, 4).bins[3].count == 1);
}

TEST_CASE("fit_temperature and calibration_stats refuse sets they cannot use", "[mlp][calibration]") {
    const std::vector<float> none;
    const std::vector<std::uint8_t> no_labels;
    CHECK_THROWS_WITH(fit_temperature(none, no_labels), Catch::Contains("no points"));
    CHECK_THROWS_AS(calibration_stats(none, no_labels), InvalidArgument);
    const std::vector<float> logits{0, 0, 0, 1, 2, 3};
    CHECK_THROWS_WITH(fit_temperature(logits, std::vector<std::uint8_t>{1, 1, 1}),
                      Catch::Contains("both classes") && Catch::Contains("0 static and 3 dynamic"));
    CHECK_THROWS_WITH(fit_temperature(logits, std::vector<std::uint8_t>{0, 1}), Catch::Contains("6 logits for 2 labels"));
    CHECK_THROWS_WITH(fit_temperature(logits, std::vector<std::uint8_t>{0, 2, 1}), Catch::Contains("row 1"));
    std::vector<float> nan = logits;
    nan[5] = std::numeric_limits<float>::quiet_NaN();  // logit 1 of row 2
    CHECK_THROWS_WITH(fit_temperature(nan, std::vector<std::uint8_t>{0, 1, 0}),
                      Catch::Contains("row 2") && Catch::Contains("not finite"));
    nan[5] = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH(calibration_stats(nan, std::vector<std::uint8_t>{0, 1, 0}), Catch::Contains("row 2"));
    CHECK_THROWS_AS(calibration_stats(logits, std::vector<std::uint8_t>{0, 1, 0}, 0.0), InvalidArgument);
    CHECK_THROWS_AS(calibration_stats(logits, std::vector<std::uint8_t>{0, 1, 0}, 1.0, 0), InvalidArgument);
    CHECK_THROWS_AS(with_operating_point(test::random_mlp({3, 4, 2}, 1), 0.0), InvalidArgument);
    CHECK_THROWS_AS(with_operating_point(test::random_mlp({3, 4, 2}, 1), 1.0, 1.0f), InvalidArgument);
}

TEST_CASE("MLP weights file: an operating point is version 3, without one version 2 as before", "[mlp][io][calibration]") {
    // the committed models are written back byte for byte: the two Table 1 models (version 2, no
    // operating point) and the default model (version 3: the temperature and the threshold chosen
    // for the pose by scripts/choose_threshold.sh)
    for (const char* name : {"default.txt", "mlp_kitti_0001_k1.txt", "mlp_plus_kitti_0001_k1.txt"}) {
        const auto path = std::filesystem::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / name;
        std::ifstream in(path, std::ios::binary);
        const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        INFO(path.string());
        const MlpModel m = load_mlp(path);
        const bool with_operating_point = std::string(name) == "default.txt";
        CHECK(m.temperature.has_value() == with_operating_point);
        CHECK(m.threshold.has_value() == with_operating_point);
        if (with_operating_point) {
            // the threshold the protocol chose (docs/data/threshold/choice.json, "choice": t)
            std::ifstream choice_file(std::filesystem::path(MLPSLAM_SOURCE_DIR) / "docs" / "data" / "threshold" / "choice.json");
            const std::string choice{std::istreambuf_iterator<char>(choice_file), std::istreambuf_iterator<char>()};
            const auto at = choice.find("\"choice\": ");
            REQUIRE(at != std::string::npos);
            CHECK(*m.threshold == std::stof(choice.substr(at + 10)));
            CHECK(*m.temperature > 1.0f);
            CHECK_THAT(bytes, Catch::StartsWith("mlpslam-mlp 3\n"));
        }
        CHECK(test::weights_text(m) == bytes);
    }
    const MlpModel plain = test::random_mlp({3, 4, 2}, 5);
    CHECK_THAT(test::weights_text(plain), Catch::StartsWith("mlpslam-mlp 2\n"));
    MlpModel m = plain;
    m.temperature = 1.3719876f;
    m.threshold = 0.62f;
    const std::string text = test::weights_text(m);
    CHECK_THAT(text, Catch::StartsWith("mlpslam-mlp 3\n") && Catch::EndsWith("temperature 1.3719876\nthreshold 0.62\nend\n"));
    std::istringstream in(text);
    const MlpModel back = parse_mlp(in, "mem");
    CHECK(back.temperature == m.temperature);
    CHECK(back.threshold == m.threshold);
    CHECK(test::weights_text(back) == text);
    // each line is optional, in either order; T = 1 stored is kept as stored
    MlpModel t_only = plain;
    t_only.temperature = 1.0f;
    std::istringstream t_in(test::weights_text(t_only));
    const MlpModel t_back = parse_mlp(t_in, "mem");
    CHECK(t_back.temperature == 1.0f);
    CHECK_FALSE(t_back.threshold.has_value());
    std::string swapped = test::weights_text(plain);
    swapped.replace(0, 13, "mlpslam-mlp 3");
    swapped = insert_line(swapped, line_count(swapped), "threshold 0.3\ntemperature 2");
    std::istringstream s_in(swapped);
    const MlpModel s_back = parse_mlp(s_in, "mem");
    CHECK(s_back.temperature == 2.0f);
    CHECK(s_back.threshold == 0.3f);
    // a version-2 file without the lines reads as version 3 with them absent; save/load on disk
    const auto dir = std::filesystem::temp_directory_path() / "mlpslam_test_mlp_calibration_io";
    std::filesystem::create_directories(dir);
    save_mlp(dir / "m.txt", m);
    CHECK(test::weights_text(load_mlp(dir / "m.txt")) == text);
    std::filesystem::remove_all(dir);
}

TEST_CASE("MLP weights file refuses a bad operating point, naming the line", "[mlp][io][calibration]") {
    std::string v3 = test::weights_text(test::random_mlp({3, 4, 2}, 5));
    v3.replace(0, 13, "mlpslam-mlp 3");
    const std::size_t end_line = line_count(v3);  // the line of 'end'
    const std::string at = "model.txt:" + std::to_string(end_line);
    CHECK(test::weights_parse_error(v3) == "no error");
    for (const char* bad : {"temperature 0", "temperature -1", "temperature nan", "temperature inf", "temperature 1e4",
                            "temperature 0.0001", "temperature", "temperature 1 2"}) {
        INFO(bad);
        CHECK_THAT(test::weights_parse_error(insert_line(v3, end_line, bad)), Catch::Contains(at) && Catch::Contains("temperature"));
    }
    for (const char* bad : {"threshold 0", "threshold 1", "threshold 1.5", "threshold -0.2", "threshold nan"}) {
        INFO(bad);
        CHECK_THAT(test::weights_parse_error(insert_line(v3, end_line, bad)), Catch::Contains(at));
    }
    CHECK_THAT(test::weights_parse_error(insert_line(v3, end_line, "temperature 2\ntemperature 3")),
               Catch::Contains("model.txt:" + std::to_string(end_line + 1)) && Catch::Contains("twice"));
    CHECK_THAT(test::weights_parse_error(insert_line(v3, end_line, "threshold 0.5\nthreshold 0.5")), Catch::Contains("twice"));
    // in a version-2 file the lines are refused (an older reader would refuse the file by its version)
    const std::string v2 = test::weights_text(test::random_mlp({3, 4, 2}, 5));
    CHECK_THAT(test::weights_parse_error(insert_line(v2, end_line, "temperature 2")),
               Catch::Contains(at) && Catch::Contains("version-3"));
    CHECK_THAT(test::weights_parse_error("mlpslam-mlp 4\n"), Catch::Contains("model.txt:1") && Catch::Contains("versions 1, 2 and 3"));
    // the model's own check
    MlpModel m = test::random_mlp({3, 4, 2}, 5);
    m.temperature = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_AS(m.validate(), InvalidArgument);
    CHECK_THROWS_AS(test::weights_text(m), InvalidArgument);
    m.temperature = 2.0f;
    m.threshold = 0.0f;
    CHECK_THROWS_WITH(m.validate(), Catch::Contains("threshold"));
}

namespace {

// The classifier's outputs for a model with the given operating point on every backend this CPU has.
void check_operating_point(std::optional<float> temperature, std::optional<float> threshold) {
    const MlpModel plain = test::random_mlp({5, 32, 16, 2}, 21);
    MlpModel calibrated = plain;
    calibrated.temperature = temperature;
    calibrated.threshold = threshold;
    const double t = calibrated.softmax_temperature(), thr = calibrated.decision_threshold();
    const double margin = t * std::log(thr / (1.0 - thr));
    for (auto backend : {MlpBackend::Scalar, MlpBackend::Avx2, MlpBackend::Avx512}) {
        if (!mlp_backend_available(backend)) continue;
        INFO("backend " << to_string(backend) << ", T " << t << ", threshold " << thr);
        MlpClassifier base(plain, backend), op(calibrated, backend);
        for (std::size_t count : {1, 7, 33, 200, 1001}) {
            const FeatureBatch x = test::random_features(6, count, 3 * count + 1);
            std::vector<float> logits(2 * count), op_logits(2 * count), p_base(count), p_op(count), p_only(count);
            std::vector<std::uint8_t> y_base(count), y_op(count), y_only(count);
            base.logits(x, logits);
            op.logits(x, op_logits);
            CHECK(op_logits == logits);  // logits are raw
            base.classify_and_score(x, y_base, p_base);
            op.classify_and_score(x, y_op, p_op);
            op.classify(x, y_only);  // the labels-only path (AVX-512's own compare)
            op.dynamic_score(x, p_only);
            CHECK(y_only == y_op);
            CHECK(p_only == p_op);
            std::size_t wrong_label = 0, wrong_p = 0;
            for (std::size_t i = 0; i < count; ++i) {
                const float d = logits[count + i] - logits[i];
                if (y_op[i] != (d > static_cast<float>(margin) ? 1 : 0)) ++wrong_label;
                const double p = 1.0 / (1.0 + std::exp(-double(d) / t));
                if (!(std::abs(p_op[i] - p) <= 1e-6 + 1e-5 * p)) ++wrong_p;
            }
            CHECK(wrong_label == 0);
            CHECK(wrong_p == 0);
            if (thr == 0.5) CHECK(y_op == y_base);  // temperature never changes the argmax
            if (t == 1.0) CHECK(p_op == p_base);    // T = 1 scores bit for bit as without one
        }
    }
}

}  // namespace

TEST_CASE("MlpClassifier applies the temperature and the threshold on every backend", "[mlp][calibration]") {
    check_operating_point({}, {});
    check_operating_point(1.0f, 0.5f);  // stored defaults: exactly the uncalibrated outputs
    check_operating_point(2.3f, {});    // T only: argmax labels, softer scores
    check_operating_point(0.4f, 0.5f);
    check_operating_point(1.7f, 0.8f);  // threshold: fewer dynamic labels
    check_operating_point({}, 0.2f);    // more
    // the threshold moves labels in the direction it should
    const MlpModel plain = test::random_mlp({3, 16, 2}, 4);
    const FeatureBatch x = test::random_features(3, 2000, 9);
    std::size_t dynamic[3] = {};
    std::size_t k = 0;
    for (float thr : {0.2f, 0.5f, 0.8f}) {
        MlpModel m = plain;
        m.threshold = thr;
        MlpClassifier c(m);
        std::vector<std::uint8_t> y(2000);
        c.classify(x, y);
        for (auto v : y) dynamic[k] += v;
        ++k;
    }
    CHECK(dynamic[0] > dynamic[1]);
    CHECK(dynamic[1] > dynamic[2]);
}
