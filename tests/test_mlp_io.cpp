// The MLP weights file: exact round trip, and clear errors for bad files.

#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/mlp/io.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace mlpslam;

namespace {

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
        std::istringstream in(test::weights_text(m));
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
        CHECK(test::weights_text(back) == test::weights_text(m));
    }
    const auto dir = std::filesystem::temp_directory_path() / "mlpslam_test_mlp_io";
    std::filesystem::create_directories(dir);
    const MlpModel m = test::random_mlp({3, 16, 2}, 2);
    save_mlp(dir / "m.txt", m);
    CHECK(test::weights_text(load_mlp(dir / "m.txt")) == test::weights_text(m));
    CHECK_THROWS_AS(load_mlp(dir / "missing.txt"), DataError);
    std::filesystem::remove_all(dir);
}

TEST_CASE("MLP weights file errors name the file and the line", "[mlp][io]") {
    const std::string good = test::weights_text(test::random_mlp({3, 4, 2}, 5));
    // Lines: 1 magic, 2 dims, 3 inputs, 4 scaling, 5 mean, 6 std, 7 trained_on, 8 layers,
    // 9 layer 3 4, 10-13 rows, 14 bias, 15 layer 4 2, 16-17 rows, 18 bias, 19 end.
    CHECK(test::weights_parse_error(good) == "no error");
    CHECK_THAT(good, Catch::StartsWith("mlpslam-mlp 2\ndims 3\ninputs e_I e_D e_Re\n"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 1, "mlpslam-mlp 4")), Catch::Contains("model.txt:1") && Catch::Contains("version"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 1, "hello")), Catch::Contains("model.txt:1"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 3, "inputs e_I e_D")), Catch::Contains("model.txt:3") && Catch::Contains("names"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 3, "inputs e_I e_D e_I")), Catch::Contains("model.txt:3") && Catch::Contains("twice"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 4, "scaling log1p raw")), Catch::Contains("model.txt:4"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 5, "mean 1 2")), Catch::Contains("model.txt:5"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 6, "std 1 0 1")), Catch::Contains("model.txt:6") && Catch::Contains("> 0"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 9, "layer 2 4")), Catch::Contains("model.txt:9") && Catch::Contains("inputs"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 9, "layer 3 5000")), Catch::Contains("model.txt:9") && Catch::Contains("4096"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 8, "layers 17")), Catch::Contains("model.txt:8") && Catch::Contains("1..16"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 11, "0.1 nan 0.3")), Catch::Contains("model.txt:11") && Catch::Contains("finite"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 11, "0.1 inf 0.3")), Catch::Contains("model.txt:11"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 11, "0.1 0.3")), Catch::Contains("model.txt:11") && Catch::Contains("expected 3"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 14, "bias 1 2 3")), Catch::Contains("model.txt:14"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 15, "layer 4 3")), Catch::Contains("model.txt:15") && Catch::Contains("2 logits"));
    CHECK_THAT(test::weights_parse_error(replace_line(good, 19, "more")), Catch::Contains("model.txt:19"));
    // Truncated after the first weight row of layer 2.
    std::istringstream in(good);
    std::string cut, l;
    for (int n = 1; n <= 16 && std::getline(in, l); ++n) cut += l + "\n";
    CHECK_THAT(test::weights_parse_error(cut), Catch::Contains("model.txt:17") && Catch::Contains("unexpected end of file"));
    CHECK_THAT(test::weights_parse_error(""), Catch::Contains("model.txt:1") && Catch::Contains("unexpected end of file"));
}

TEST_CASE("MLP weights file is read by the one line reader: line cap, CR endings, float range", "[mlp][io]") {
    const std::string good = test::weights_text(test::random_mlp({3, 4, 2}, 5));
    // A value beyond the float range is named as such, not as "not a number".
    CHECK_THAT(test::weights_parse_error(replace_line(good, 11, "0.1 1e39 0.3")),
               Catch::Contains("model.txt:11") && Catch::Contains("beyond the float range"));
    // Old Mac (CR only) and Windows (CRLF) line ends read as the same model.
    std::string cr = good, crlf;
    for (char& c : cr)
        if (c == '\n') c = '\r';
    for (char c : good) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    CHECK(test::weights_parse_error(cr) == "no error");
    CHECK(test::weights_parse_error(crlf) == "no error");
    // A line past limits::kMaxLineBytes is refused with its number, before it is held whole.
    const std::string long_comment = "# " + std::string(limits::kMaxLineBytes + 10, 'x');
    CHECK_THAT(test::weights_parse_error("mlpslam-mlp 2\n" + long_comment + "\n"), Catch::Contains("model.txt:2"));
}

TEST_CASE("MLP weights file version 2 names the inputs, version 1 still loads", "[mlp][io]") {
    MlpModel plus = test::random_mlp({5, 8, 2}, 4);
    plus.inputs = {"e_I", "e_D", "e_Re", "depth_z", "box_u"};
    std::istringstream in(test::weights_text(plus));
    const MlpModel back = parse_mlp(in, "mem");
    CHECK(back.inputs == plus.inputs);
    CHECK(test::weights_text(back) == test::weights_text(plus));
    // a version-1 file: the same without the inputs line reads as the three errors
    const std::string v2 = test::weights_text(test::random_mlp({3, 4, 2}, 5));
    std::string v1 = replace_line(v2, 1, "mlpslam-mlp 1");
    v1.erase(v1.find("inputs e_I e_D e_Re\n"), std::string("inputs e_I e_D e_Re\n").size());
    std::istringstream in1(v1);
    const MlpModel old = parse_mlp(in1, "v1.txt");
    CHECK(old.inputs.empty());
    CHECK(old.input_names() == std::vector<std::string>{"e_I", "e_D", "e_Re"});
    CHECK(test::weights_text(old) == v2);
    // a version-1 file wider than the errors: the extra inputs have no name mlpslam knows
    CHECK(default_mlp_input_names(4) == std::vector<std::string>{"e_I", "e_D", "e_Re", "input4"});
    // names are validated as the rest of the model
    plus.inputs[4] = "depth_z";
    CHECK_THROWS_AS(plus.validate(), InvalidArgument);
    plus.inputs[4] = "box u";
    CHECK_THROWS_AS(plus.validate(), InvalidArgument);
}

TEST_CASE("MLP weights file: trained_on is always valid UTF-8", "[mlp][io]") {
    MlpModel m = test::random_mlp({3, 4, 2}, 6);
    m.trained_on = std::string("caf\xC3\xA9 ok, bad \xFF\xFE byte, cut \xE2\x82 end\ttab");
    const std::string text = test::weights_text(m);
    std::istringstream in(text);
    const MlpModel back = parse_mlp(in, "mem");
    CHECK(back.trained_on == "caf\xC3\xA9 ok, bad \xEF\xBF\xBD\xEF\xBF\xBD byte, cut \xEF\xBF\xBD\xEF\xBF\xBD end tab");
    // a file written by someone else with raw bytes in it reads back as valid UTF-8 too
    std::istringstream raw(replace_line(text, 7, "trained_on \xC0\xAF overlong"));
    CHECK(parse_mlp(raw, "mem").trained_on == "\xEF\xBF\xBD\xEF\xBF\xBD overlong");
}

TEST_CASE("MLP widths beyond the limits are refused before anything is allocated", "[mlp][io]") {
    CHECK_THROWS_WITH(MlpModel::zeros({3, 100000, 100000, 2}), Catch::Contains("4096"));
    CHECK_THROWS_WITH(MlpModel::zeros(std::vector<std::size_t>(19, 3)), Catch::Contains("kMaxMlpLayers"));
    CHECK_NOTHROW(MlpModel::zeros({3, 4096, 2}));
}
