// Svm (libsvm): grid search, the dense decision function against libsvm's own, and the
// comparison with e_D only on the synthetic set.

#include "synthetic_dataset.hpp"

#include <catch2/catch.hpp>

#ifdef MLPSLAM_HAVE_LIBSVM
#include <mlpslam/baselines.hpp>
#include <mlpslam/baselines/svm.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/concepts.hpp>

#include <cmath>
#include <vector>

using namespace mlpslam;

static_assert(ScoringClassifier<Svm>);

namespace {

struct SvmParts {
    FeatureBatch train, validation, test;
    std::vector<std::uint8_t> train_labels, validation_labels, test_labels;
};

SvmParts svm_parts() {
    testing::SyntheticDatasetConfig config;
    config.frames = 8;  // about 1,100 training points
    config.seed = 9;
    const auto ds = testing::make_synthetic_dataset(config);
    const auto split = balanced_split(ds.labels(), 1);
    SvmParts p;
    ds.error_features(split.train, p.train);
    ds.error_features(split.validation, p.validation);
    ds.error_features(split.test, p.test);
    for (auto i : split.train) p.train_labels.push_back(ds.rows[i].label);
    for (auto i : split.validation) p.validation_labels.push_back(ds.rows[i].label);
    for (auto i : split.test) p.test_labels.push_back(ds.rows[i].label);
    return p;
}

std::vector<FeatureScaling> log1p_scaling() {
    const auto s = error_scaling(FeatureScaling::Log1p);
    return {s.begin(), s.end()};
}

}  // namespace

TEST_CASE("SVM grid search picks finite C and gamma and beats e_D only", "[baselines][svm]") {
    const SvmParts p = svm_parts();
    REQUIRE(p.train.count() <= 2000);
    Svm svm;
    const auto r = svm.fit_grid_search(p.train, p.train_labels, p.validation, p.validation_labels, log1p_scaling());
    CHECK(r.cells.size() == 16);
    CHECK(std::isfinite(svm.c()));
    CHECK(svm.c() > 0.0);
    CHECK(std::isfinite(svm.gamma()));
    CHECK(svm.gamma() > 0.0);
    CHECK(r.validation_accuracy > 0.6);
    CHECK(svm.support_vectors() > 0);
    std::vector<std::uint8_t> pred(p.test.count());
    svm.classify(p.test, pred);
    const double svm_acc = confusion_matrix(p.test_labels, pred).accuracy();
    EpipolarOnly epi(error_scaling(FeatureScaling::Log1p));
    epi.fit(p.train, p.train_labels);
    epi.classify(p.test, pred);
    const double epi_acc = confusion_matrix(p.test_labels, pred).accuracy();
    CHECK(svm_acc > epi_acc + 0.05);

    // deterministic: the same search gives the same model
    Svm again;
    const auto r2 = again.fit_grid_search(p.train, p.train_labels, p.validation, p.validation_labels, log1p_scaling());
    CHECK(r2.c == r.c);
    CHECK(again.gamma() == svm.gamma());
    CHECK(again.decision(p.test, 3) == svm.decision(p.test, 3));
}

TEST_CASE("SVM dense decision function equals libsvm's svm_predict_values", "[baselines][svm]") {
    const SvmParts p = svm_parts();
    Svm svm;
    svm.fit(p.train, p.train_labels, log1p_scaling(), {10.0, 0.5});
    CHECK(svm.gamma() == 0.5);
    // the same problem through libsvm's C API directly
    const std::size_t n = p.train.count(), dims = 3;
    FeatureBatch z_train, z_test;
    svm.normalizer().apply(p.train, z_train);
    svm.normalizer().apply(p.test, z_test);
    std::vector<svm_node> nodes(n * (dims + 1));
    std::vector<svm_node*> rows(n);
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t d = 0; d < dims; ++d)
            nodes[i * (dims + 1) + d] = {static_cast<int>(d + 1), z_train(d, i)};
        nodes[i * (dims + 1) + dims] = {-1, 0.0};
        rows[i] = &nodes[i * (dims + 1)];
        y[i] = p.train_labels[i] ? 1.0 : -1.0;
    }
    svm_problem problem{static_cast<int>(n), y.data(), rows.data()};
    svm_parameter param{};
    param.svm_type = C_SVC;
    param.kernel_type = RBF;
    param.gamma = 0.5;
    param.cache_size = 200;
    param.eps = 1e-3;
    param.C = 10.0;
    param.shrinking = 1;
    svm_model* model = svm_train(&problem, &param);
    REQUIRE(model != nullptr);
    const double sign = model->label[0] == 1 ? 1.0 : -1.0;
    std::vector<std::uint8_t> labels(p.test.count());
    svm.classify(p.test, labels);
    std::size_t agree = 0;
    for (std::size_t i = 0; i < p.test.count(); ++i) {
        svm_node x[4];
        for (std::size_t d = 0; d < dims; ++d) x[d] = {static_cast<int>(d + 1), z_test(d, i)};
        x[3] = {-1, 0.0};
        double dec = 0.0;
        const double predicted = svm_predict_values(model, x, &dec);
        CHECK(svm.decision(p.test, i) == Approx(sign * dec).margin(1e-9));
        agree += (predicted > 0) == (labels[i] != 0);
    }
    CHECK(agree == p.test.count());
    svm_free_and_destroy_model(&model);
}
#else
TEST_CASE("SVM tests need libsvm", "[baselines][svm]") { FAIL("built without MLPSLAM_HAVE_LIBSVM: libsvm-dev missing"); }
#endif
