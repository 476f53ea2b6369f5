// C++ inference equals PyTorch's on the committed golden files (scripts/export_torch.py golden tests/data).

#include <catch2/catch.hpp>
#include <mlpslam/mlp.hpp>
#include <mlpslam/mlp_io.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace mlpslam;

TEST_CASE("MLP inference equals PyTorch on the golden files", "[mlp][golden]") {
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
    for (auto backend : {MlpBackend::Scalar, MlpBackend::Avx2, MlpBackend::Avx512}) {
        if (!mlp_backend_available(backend)) {
            WARN("CPU lacks " << to_string(backend) << ": not compared with PyTorch");
            continue;
        }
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
}
