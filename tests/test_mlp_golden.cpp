// C++ inference equals PyTorch's on the committed golden files (scripts/export_torch.py golden tests/data).

#include <catch2/catch.hpp>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/mlp/io.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace mlpslam;

namespace {

// `backend` against PyTorch's logits and p_dynamic on the golden rows. On a CPU without the
// backend it warns and compares nothing; ctest runs the [cpu-...] cases through entries that
// report "skipped" there instead (tests/main.cpp --skip-unless-cpu).
void check_golden(MlpBackend backend) {
    if (!mlp_backend_available(backend)) {
        WARN("CPU lacks " << to_string(backend) << ": not compared with PyTorch");
        return;
    }
    const std::string dir = std::string(MLPSLAM_SOURCE_DIR) + "/tests/data/";
    const MlpModel model = load_mlp(dir + "mlp_golden_model.txt");
    REQUIRE(model.shape_string() == "3-16-16-2");
    std::ifstream in(dir + "mlp_golden_io.csv");
    REQUIRE(in.good());
    std::string line;
    std::getline(in, line);
    REQUIRE(line == "x0,x1,x2,logit0,logit1,p_dynamic");
    std::vector<std::array<double, 6>> rows;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::array<double, 6> r{};
        char comma = 0;
        for (std::size_t c = 0; c < 6; ++c) {
            s >> r[c];
            if (c < 5) s >> comma;
        }
        REQUIRE(s);
        rows.push_back(r);
    }
    REQUIRE(rows.size() == 61);
    FeatureBatch x(3, rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
        for (std::size_t d = 0; d < 3; ++d) x(d, i) = static_cast<float>(rows[i][d]);
    MlpClassifier c(model, backend);
    std::vector<float> logits(2 * rows.size()), p(rows.size());
    c.logits(x, logits);
    c.dynamic_score(x, p);
    for (std::size_t i = 0; i < rows.size(); ++i) {
        INFO(to_string(backend) << " row " << i);
        for (std::size_t k = 0; k < 2; ++k)
            CHECK(std::abs(logits[k * rows.size() + i] - rows[i][3 + k]) <= 1e-5 * std::abs(rows[i][3 + k]) + 1e-6);
        CHECK(std::abs(p[i] - rows[i][5]) <= 1e-5 * rows[i][5] + 1e-6);
    }
}

}  // namespace

TEST_CASE("MLP inference equals PyTorch on the golden files", "[mlp][golden]") {
    check_golden(MlpBackend::Scalar);
}

TEST_CASE("MLP AVX2 inference equals PyTorch on the golden files", "[mlp][golden][cpu-avx2]") {
    check_golden(MlpBackend::Avx2);
}

TEST_CASE("MLP AVX-512 inference equals PyTorch on the golden files", "[mlp][golden][cpu-avx512]") {
    check_golden(MlpBackend::Avx512);
}
