// Metrics with dynamic as the positive class; ROC and AUC.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <vector>

using namespace mlpslam;

TEST_CASE("confusion matrix and its ratios, worked by hand") {
    // truth:     1 1 1 1 0 0 0 0 0 0
    // predicted: 1 1 1 0 1 0 0 0 0 0  -> TP 3, FN 1, FP 1, TN 5
    const std::vector<std::uint8_t> truth{1, 1, 1, 1, 0, 0, 0, 0, 0, 0};
    const std::vector<std::uint8_t> pred{1, 1, 1, 0, 1, 0, 0, 0, 0, 0};
    const auto m = confusion_matrix(truth, pred);
    CHECK(m.true_positive == 3);
    CHECK(m.false_negative == 1);
    CHECK(m.false_positive == 1);
    CHECK(m.true_negative == 5);
    CHECK(m.accuracy() == Approx(0.8));
    CHECK(m.precision() == Approx(0.75));
    CHECK(m.recall() == Approx(0.75));
    CHECK(m.f1() == Approx(0.75));
    CHECK(m.balanced_accuracy() == Approx(0.5 * (0.75 + 5.0 / 6.0)));
    // Everything dynamic on a balanced set: accuracy 50 %, F1 66.7 % (why thresholds maximise accuracy).
    const std::vector<std::uint8_t> bal{1, 1, 0, 0}, all{1, 1, 1, 1};
    const auto d = confusion_matrix(bal, all);
    CHECK(d.accuracy() == Approx(0.5));
    CHECK(d.f1() == Approx(2.0 / 3.0));
    // Empty denominators are 0, not NaN.
    const auto e = confusion_matrix(std::vector<std::uint8_t>{0, 0}, std::vector<std::uint8_t>{0, 0});
    CHECK(e.precision() == 0.0);
    CHECK(e.f1() == 0.0);
    CHECK(ConfusionMatrix{}.accuracy() == 0.0);
    CHECK_THROWS_AS(confusion_matrix(bal, std::vector<std::uint8_t>{1}), InvalidArgument);
}

TEST_CASE("ROC curve and AUC") {
    const std::vector<std::uint8_t> truth{1, 1, 0, 0};
    const std::vector<float> perfect{0.9f, 0.8f, 0.2f, 0.1f};
    CHECK(roc_auc(roc_curve(truth, perfect)) == Approx(1.0));
    const std::vector<float> inverted{0.1f, 0.2f, 0.8f, 0.9f};
    CHECK(roc_auc(roc_curve(truth, inverted)) == Approx(0.0));
    const std::vector<float> tied{0.5f, 0.5f, 0.5f, 0.5f};
    CHECK(roc_auc(roc_curve(truth, tied)) == Approx(0.5));
    // One inversion out of four positive-negative pairs: AUC 0.75.
    const std::vector<float> one_swap{0.9f, 0.3f, 0.5f, 0.1f};
    const auto curve = roc_curve(truth, one_swap);
    CHECK(roc_auc(curve) == Approx(0.75));
    CHECK(curve.front().true_positive_rate == 0.0);
    CHECK(curve.back().true_positive_rate == 1.0);
    CHECK(curve.back().false_positive_rate == 1.0);
}

TEST_CASE("feature normaliser: log1p then z-score, fitted on the data it is given") {
    FeatureBatch x(3, 4);
    const float e_re[4] = {0.0f, std::exp(1.0f) - 1.0f, std::exp(2.0f) - 1.0f, std::exp(3.0f) - 1.0f};
    for (std::size_t i = 0; i < 4; ++i) {
        x(kIntensityFeature, i) = 5.0f;  // constant: stddev falls back to 1
        x(kEpipolarFeature, i) = static_cast<float>(i);
        x(kReprojectionFeature, i) = e_re[i];
    }
    const auto n = FeatureNormalizer::fit(x, FeatureNormalizer::error_feature_scaling());
    CHECK(n.mean[kReprojectionFeature] == Approx(1.5));
    CHECK(n.stddev[kReprojectionFeature] == Approx(std::sqrt(1.25)));
    CHECK(n.stddev[kIntensityFeature] == 1.0f);
    FeatureBatch y;
    n.apply(x, y);
    CHECK(y(kReprojectionFeature, 3) == Approx(1.5 / std::sqrt(1.25)));
    CHECK(y(kEpipolarFeature, 0) == Approx(-1.5 / std::sqrt(1.25)));
    CHECK(n.apply_one(kReprojectionFeature, e_re[3]) == Approx(y(kReprojectionFeature, 3)));
    CHECK(parse_feature_scaling("raw") == FeatureScaling::Raw);
    CHECK_THROWS_AS(parse_feature_scaling("log"), InvalidArgument);
    FeatureBatch bad(3, 2);
    bad(0, 0) = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_AS(FeatureNormalizer::fit(bad, FeatureNormalizer::error_feature_scaling()), InvalidArgument);
    CHECK_THROWS_AS(FeatureNormalizer::fit(x, {FeatureScaling::Raw}), InvalidArgument);
    FeatureBatch two(2, 3);
    CHECK_THROWS_AS(n.apply(two, y), InvalidArgument);
}
