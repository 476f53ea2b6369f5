// The MLP weights file: exact round trip, and clear errors for bad files.

#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/mlp.hpp>
#include <mlpslam/mlp_io.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace mlpslam;

namespace {

std::string to_text(const MlpModel& m) {
    std::ostringstream s;
    write_mlp(s, m);
    return s.str();
}

std::string parse_error(const std::string& text) {
    std::istringstream in(text);
    try {
        (void)parse_mlp(in, "model.txt");
    } catch (const DataError& e) {
        return e.what();
    }
    return "no error";
}

std::string replace_line(const std::string& text, std::size_t line, const std::string& with) {
    std::istringstream in(text);
    std::string out, l;
    for (std::size_t n = 1; std::getline(in, l); ++n) out += (n == line ? with : l) + "\n";
    return out;
}

}  // namespace

TEST_CASE("MLP weights file round-trips exactly", "[mlp][io]") {
    for (const auto& shape : std::vector<std::vector<std::size_t>>{{3, 64, 64, 2}, {8, 5, 2}, {1, 2}}) {
        MlpModel m = test::random_mlp(shape, 11);
        m.trained_on = "unit test\nsecond line";
        std::istringstream in(to_text(m));
        const MlpModel back = parse_mlp(in, "mem");
        CHECK(back.trained_on == "unit test second line");
        CHECK(back.normalizer.scaling == m.normalizer.scaling);
        CHECK(back.normalizer.mean == m.normalizer.mean);
        CHECK(back.normalizer.stddev == m.normalizer.stddev);
        REQUIRE(back.layers.size() == m.layers.size());
        for (std::size_t l = 0; l < m.layers.size(); ++l) {
            CHECK(back.layers[l].weights == m.layers[l].weights);
            CHECK(back.layers[l].bias == m.layers[l].bias);
        }
        CHECK(to_text(back) == to_text(m));
    }
    const auto dir = std::filesystem::temp_directory_path() / "mlpslam_test_mlp_io";
    std::filesystem::create_directories(dir);
    const MlpModel m = test::random_mlp({3, 16, 2}, 2);
    save_mlp(dir / "m.txt", m);
    CHECK(to_text(load_mlp(dir / "m.txt")) == to_text(m));
    CHECK_THROWS_AS(load_mlp(dir / "missing.txt"), DataError);
    std::filesystem::remove_all(dir);
}

TEST_CASE("MLP weights file errors name the file and the line", "[mlp][io]") {
    const std::string good = to_text(test::random_mlp({3, 4, 2}, 5));
    // Lines: 1 magic, 2 dims, 3 scaling, 4 mean, 5 std, 6 trained_on, 7 layers, 8 layer 3 4,
    // 9-12 rows, 13 bias, 14 layer 4 2, 15-16 rows, 17 bias, 18 end.
    CHECK(parse_error(good) == "no error");
    CHECK_THAT(parse_error(replace_line(good, 1, "mlpslam-mlp 2")), Catch::Contains("model.txt:1") && Catch::Contains("version"));
    CHECK_THAT(parse_error(replace_line(good, 1, "hello")), Catch::Contains("model.txt:1"));
    CHECK_THAT(parse_error(replace_line(good, 3, "scaling log1p raw")), Catch::Contains("model.txt:3"));
    CHECK_THAT(parse_error(replace_line(good, 4, "mean 1 2")), Catch::Contains("model.txt:4"));
    CHECK_THAT(parse_error(replace_line(good, 5, "std 1 0 1")), Catch::Contains("model.txt:5") && Catch::Contains("> 0"));
    CHECK_THAT(parse_error(replace_line(good, 8, "layer 2 4")), Catch::Contains("model.txt:8") && Catch::Contains("inputs"));
    CHECK_THAT(parse_error(replace_line(good, 10, "0.1 nan 0.3")), Catch::Contains("model.txt:10") && Catch::Contains("finite"));
    CHECK_THAT(parse_error(replace_line(good, 10, "0.1 inf 0.3")), Catch::Contains("model.txt:10"));
    CHECK_THAT(parse_error(replace_line(good, 10, "0.1 0.3")), Catch::Contains("model.txt:10") && Catch::Contains("expected 3"));
    CHECK_THAT(parse_error(replace_line(good, 13, "bias 1 2 3")), Catch::Contains("model.txt:13"));
    CHECK_THAT(parse_error(replace_line(good, 14, "layer 4 3")), Catch::Contains("model.txt:14") && Catch::Contains("2 logits"));
    CHECK_THAT(parse_error(replace_line(good, 18, "more")), Catch::Contains("model.txt:18"));
    // Truncated after the first weight row of layer 2.
    std::istringstream in(good);
    std::string cut, l;
    for (int n = 1; n <= 15 && std::getline(in, l); ++n) cut += l + "\n";
    CHECK_THAT(parse_error(cut), Catch::Contains("model.txt:16") && Catch::Contains("unexpected end of file"));
    CHECK_THAT(parse_error(""), Catch::Contains("model.txt:1") && Catch::Contains("unexpected end of file"));
}
