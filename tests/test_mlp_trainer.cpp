// The MLP trainer: accuracy on a separable set, no collapse with the default preset, reproducibility.

#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/mlp/trainer.hpp>

#include <chrono>
#include <cstdio>
#include <sstream>

using namespace mlpslam;

namespace {

ConfusionMatrix evaluate(const MlpModel& model, const test::ToyFeatureSet& s) {
    MlpClassifier c(model);
    std::vector<std::uint8_t> pred(s.y.size());
    c.classify(s.x, pred);
    ConfusionMatrix cm;
    for (std::size_t i = 0; i < s.y.size(); ++i) cm.add(s.y[i], pred[i]);
    return cm;
}

}  // namespace

TEST_CASE("MLP trainer reaches 99 % on a separable set", "[mlp][trainer]") {
    const auto data = test::separable_toy_set(3000, 5);
    const auto train = test::slice(data, 0, 2000), val = test::slice(data, 2000, 2400), test_set = test::slice(data, 2400, 3000);
    TrainerConfig cfg = TrainerConfig::defaults();
    cfg.hidden = {16};
    cfg.epochs = 20;
    cfg.milestones = {15};
    const auto r = train_mlp(train.x, train.y, val.x, val.y, FeatureNormalizer::error_feature_scaling(), cfg);
    REQUIRE(r.history.size() == 20);
    CHECK(r.best_epoch >= 1);
    CHECK(r.best_val_loss == r.history[r.best_epoch - 1].val_loss);
    for (const auto& e : r.history) CHECK(e.val_loss >= r.best_val_loss);
    CHECK(r.history[16].learning_rate == Approx(1e-4));
    CHECK(evaluate(r.model, test_set).accuracy() >= 0.99);
}

TEST_CASE("MLP default preset never collapses to one class on a noisy heavy-tailed set", "[mlp][trainer]") {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const auto data = test::noisy_toy_set(2500, 100 + seed);
        const auto train = test::slice(data, 0, 1750), val = test::slice(data, 1750, 2000), test_set = test::slice(data, 2000, 2500);
        TrainerConfig cfg = TrainerConfig::defaults();  // unmodified but for the seed
        cfg.seed = seed;
        const auto r = train_mlp(train.x, train.y, val.x, val.y, FeatureNormalizer::error_feature_scaling(), cfg);
        const auto cm = evaluate(r.model, test_set);
        INFO("seed " << seed << " accuracy " << cm.accuracy());
        const std::size_t predicted_dynamic = cm.true_positive + cm.false_positive;
        CHECK(predicted_dynamic > cm.total() / 5);
        CHECK(predicted_dynamic < cm.total() * 4 / 5);
        CHECK(cm.accuracy() > 0.75);
    }
}

TEST_CASE("MLP training is reproducible for one seed and differs across seeds", "[mlp][trainer]") {
    const auto data = test::noisy_toy_set(1200, 3);
    const auto train = test::slice(data, 0, 1000), val = test::slice(data, 1000, 1200);
    TrainerConfig cfg = TrainerConfig::defaults();
    cfg.hidden = {8, 8};
    cfg.epochs = 5;
    cfg.batch_size = 32;
    const auto a = train_mlp(train.x, train.y, val.x, val.y, FeatureNormalizer::error_feature_scaling(), cfg);
    const auto b = train_mlp(train.x, train.y, val.x, val.y, FeatureNormalizer::error_feature_scaling(), cfg);
    std::ostringstream sa, sb;
    write_mlp(sa, a.model);
    write_mlp(sb, b.model);
    CHECK(sa.str() == sb.str());
    for (std::size_t l = 0; l < a.model.layers.size(); ++l) CHECK(a.model.layers[l].weights == b.model.layers[l].weights);
    cfg.seed = 2;
    const auto c = train_mlp(train.x, train.y, val.x, val.y, FeatureNormalizer::error_feature_scaling(), cfg);
    CHECK(c.model.layers[0].weights != a.model.layers[0].weights);
}

TEST_CASE("MLP trainer rejects bad input", "[mlp][trainer]") {
    const auto data = test::separable_toy_set(100, 1);
    TrainerConfig cfg;
    cfg.epochs = 1;
    CHECK_THROWS_AS(train_mlp(FeatureView{}, {}, FeatureView{}, {}, FeatureNormalizer::error_feature_scaling(), cfg),
                    InvalidArgument);
    cfg.batch_size = 0;
    CHECK_THROWS_AS(train_mlp(data.x, data.y, FeatureView{}, {}, FeatureNormalizer::error_feature_scaling(), cfg),
                    InvalidArgument);
    CHECK_THROWS_AS(TrainerConfig::preset("fast"), InvalidArgument);
    CHECK(TrainerConfig::preset("paper").learning_rate == 0.1);
    CHECK(TrainerConfig::preset("paper").batch_size == 8);
    CHECK(TrainerConfig::preset("paper").epochs == 150);
    CHECK(TrainerConfig::preset("paper").milestones == std::vector<std::size_t>{50, 100});
}

// The measurement behind the `default` preset (docs/mlp.md). Hidden: run it with
//   build/dev/tests/mlpslam_tests "[mlp-preset-study]"
TEST_CASE("MLP preset study", "[.][mlp-preset-study]") {
    struct Candidate {
        const char* name;
        TrainerConfig cfg;
    };
    std::vector<Candidate> candidates;
    candidates.push_back({"paper (lr 0.1, batch 8, 150 ep)", TrainerConfig::paper()});
    candidates.push_back({"default (lr 1e-3, batch 128, 80 ep)", TrainerConfig::defaults()});
    {
        TrainerConfig c = TrainerConfig::defaults();
        c.learning_rate = 1e-2;
        candidates.push_back({"lr 1e-2, batch 128, 80 ep", c});
    }
    {
        TrainerConfig c = TrainerConfig::defaults();
        c.batch_size = 32;
        candidates.push_back({"lr 1e-3, batch 32, 80 ep", c});
    }
    {
        TrainerConfig c = TrainerConfig::defaults();
        c.batch_size = 256;
        candidates.push_back({"lr 1e-3, batch 256, 80 ep", c});
    }
    for (const bool raw : {false, true}) {
        for (const auto& cand : candidates) {
            double sum = 0, worst = 1, seconds = 0;
            std::size_t collapsed = 0;
            std::string accs;
            for (std::uint64_t seed = 1; seed <= 5; ++seed) {
                const auto data = test::noisy_toy_set(10000, 1000 + seed);
                const auto train = test::slice(data, 0, 7000), val = test::slice(data, 7000, 8000),
                           test_set = test::slice(data, 8000, 10000);
                TrainerConfig cfg = cand.cfg;
                cfg.seed = seed;
                const auto t0 = std::chrono::steady_clock::now();
                double acc = 0.5;
                try {
                    const auto r = train_mlp(train.x, train.y, val.x, val.y,
                                             FeatureNormalizer::error_feature_scaling(raw), cfg);
                    const auto cm = evaluate(r.model, test_set);
                    acc = cm.accuracy();
                    const std::size_t pd = cm.true_positive + cm.false_positive;
                    if (pd < cm.total() / 20 || pd > cm.total() * 19 / 20) ++collapsed;
                } catch (const Error&) {
                    ++collapsed;
                }
                seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                sum += acc;
                worst = std::min(worst, acc);
                char b[16];
                std::snprintf(b, sizeof b, " %.3f", acc);
                accs += b;
            }
            std::printf("%-5s %-38s mean %.4f worst %.4f collapsed %zu/5  %.1f s/run  [%s ]\n", raw ? "raw" : "log1p",
                        cand.name, sum / 5, worst, collapsed, seconds / 5, accs.c_str());
            std::fflush(stdout);
        }
    }
    SUCCEED();
}
