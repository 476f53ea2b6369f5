// Labelled CSV reading and writing, the balanced split, and atomic writes.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace mlpslam;
using Catch::Matchers::Contains;

namespace {

const char* kHeader = "u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D";

LabelledDataset parse(const std::string& text) {
    std::istringstream in(text);
    return parse_labelled_csv(in, "mem.csv");
}

std::string parse_error(const std::string& text) {
    try {
        (void)parse(text);
    } catch (const DataError& e) {
        return e.what();
    }
    return "no error";
}

std::filesystem::path temp_dir() {
    auto dir = std::filesystem::temp_directory_path() /
               ("mlpslam_test_" + std::to_string(std::hash<std::string>{}(Catch::getResultCapture().getCurrentTestName())));
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace

TEST_CASE("labelled CSV: the paper's eleven columns, words for classes, extra columns kept") {
    const auto ds = parse(std::string(kHeader) + ",track,object,motion_px\n"
                          "100.5,50,12.25,3,101,51.5,4,0,12,2.5,0.25,7,Car,0\n"
                          "\n"
                          "200,60,30,3,205,60,4,dynamic,3,40.5,1.5,9,Cyclist,3.25\r\n"
                          "10,20,5,3,11,21,4,Static,0,0,0,9,Cyclist,1\n");
    REQUIRE(ds.size() == 3);
    CHECK(ds.rows[0].u1 == 100.5f);
    CHECK(ds.rows[0].z1 == 12.25f);
    CHECK(ds.rows[0].id1 == 3);
    CHECK(ds.rows[0].id2 == 4);
    CHECK(ds.rows[0].label == 0);
    CHECK(ds.rows[0].e_intensity == 12.0f);
    CHECK(ds.rows[0].e_reprojection_px2 == 2.5f);
    CHECK(ds.rows[0].e_epipolar_px == 0.25f);
    CHECK(ds.rows[1].label == 1);
    CHECK(ds.rows[2].label == 0);
    CHECK(ds.line_of(1) == 4);
    CHECK(ds.extra_columns == std::vector<std::string>{"track", "object", "motion_px"});
    CHECK(ds.extra(1, 1) == "Cyclist");
    CHECK(ds.extra_numbers("motion_px") == std::vector<double>{0.0, 3.25, 1.0});
    CHECK_THROWS_WITH(ds.extra_numbers("object"), Contains("mem.csv:2") && Contains("'Car'"));
    CHECK_THROWS_WITH(ds.extra_numbers("nope"), Contains("no column named 'nope'"));

    FeatureBatch x;
    const std::vector<std::size_t> idx{1, 0};
    ds.error_features(idx, x);
    CHECK(x(kIntensityFeature, 0) == 3.0f);
    CHECK(x(kEpipolarFeature, 0) == 1.5f);
    CHECK(x(kReprojectionFeature, 1) == 2.5f);
    const auto sub = ds.subset(idx);
    CHECK(sub.size() == 2);
    CHECK(sub.extra(0, 1) == "Cyclist");
    CHECK(sub.line_of(0) == 4);
}

TEST_CASE("labelled CSV: write then read round-trips exactly") {
    LabelledDataset ds;
    ds.extra_columns = {"track", "ambiguous"};
    Rng rng(5);
    for (int i = 0; i < 200; ++i) {
        LabelledPoint p{static_cast<float>(rng.uniform(0, 1242)), static_cast<float>(rng.uniform(0, 375)),
                        static_cast<float>(rng.uniform(1, 80)), i, static_cast<float>(rng.uniform(0, 1242)),
                        static_cast<float>(rng.uniform(0, 375)), i + 1, static_cast<std::uint8_t>(i % 2),
                        static_cast<float>(rng.uniform(0, 1000)), static_cast<float>(std::exp(rng.uniform(-5, 11))),
                        static_cast<float>(rng.uniform(0, 3))};
        const std::vector<std::string> extras{std::to_string(i % 7), std::to_string(i % 3 == 0)};
        ds.append(p, extras);
    }
    const auto path = temp_dir() / "roundtrip.csv";
    write_labelled_csv(path, ds);
    const auto back = read_labelled_csv(path);
    REQUIRE(back.size() == ds.size());
    CHECK(back.extra_columns == ds.extra_columns);
    CHECK(back.extra_values == ds.extra_values);
    for (std::size_t i = 0; i < ds.size(); ++i) {
        const auto& a = ds.rows[i];
        const auto& b = back.rows[i];
        CHECK(a.u1 == b.u1);
        CHECK(a.v1 == b.v1);
        CHECK(a.z1 == b.z1);
        CHECK(a.u2 == b.u2);
        CHECK(a.id2 == b.id2);
        CHECK(a.label == b.label);
        CHECK(a.e_reprojection_px2 == b.e_reprojection_px2);
        CHECK(a.e_epipolar_px == b.e_epipolar_px);
    }
    CHECK_THROWS_AS(ds.append(LabelledPoint{}, std::vector<std::string>{"1"}), InvalidArgument);
    // A value that would break the CSV, or extras that do not fill the table, are refused before writing.
    auto broken = ds;
    broken.extra_values[3] = "1,5";
    std::ostringstream sink;
    CHECK_THROWS_AS(write_labelled_csv(sink, broken), InvalidArgument);
    broken = ds;
    broken.rows.push_back(LabelledPoint{});
    CHECK_THROWS_AS(write_labelled_csv(sink, broken), InvalidArgument);
}

TEST_CASE("labelled CSV: headerless files and extra columns") {
    const auto ds = parse("1,2,3,0,4,5,1,1,0,0,0\n1,2,3,0,4,5,1,0,0,0,0\n");
    CHECK(ds.size() == 2);
    CHECK(ds.extra_columns.empty());
    const auto with_extra = parse("1,2,3,0,4,5,1,1,0,0,0,42\n");
    CHECK(with_extra.extra_columns == std::vector<std::string>{"extra1"});
    CHECK(parse(std::string(kHeader) + "\n").empty());
    CHECK(parse("").empty());
}

TEST_CASE("labelled CSV: malformed input names the file, the line and the problem") {
    const std::string h = std::string(kHeader) + "\n";
    CHECK_THAT(parse_error(h + "1,2,3,0,4,5,1,0,0,0\n"), Contains("mem.csv:2") && Contains("10 fields, expected 11"));
    CHECK_THAT(parse_error(h + "1,2,3,0,4,5,1,0,0,0,0\n1,2,3,0,4,5,1,0,0,0,0,9\n"), Contains("mem.csv:3"));
    CHECK_THAT(parse_error(h + "1,2,nan,0,4,5,1,0,0,0,0\n"), Contains("mem.csv:2") && Contains("'z1'") && Contains("nan"));
    CHECK_THAT(parse_error(h + "1,2,inf,0,4,5,1,0,0,0,0\n"), Contains("'z1'"));
    CHECK_THAT(parse_error(h + "1,2,3,0,4,5,1,0,0,abc,0\n"), Contains("'e_Re'") && Contains("abc"));
    CHECK_THAT(parse_error(h + "1,2,3,0.5,4,5,1,0,0,0,0\n"), Contains("'id1'") && Contains("integer"));
    CHECK_THAT(parse_error(h + "1,2,3,0,4,5,1,moving,0,0,0\n"), Contains("'class'") && Contains("moving"));
    CHECK_THAT(parse_error(h + "1,2,3,0,4,5,1,2,0,0,0\n"), Contains("'class'"));
    CHECK_THAT(parse_error(h + "1,2,3,0,4,5,1,0,,0,0\n"), Contains("'e_I'"));
    CHECK_THAT(parse_error("u1,v1,z1,id1,u2,v2,id2,label,e_I,e_Re,e_D\n"), Contains("mem.csv:1") && Contains("'label'"));
    CHECK_THAT(parse_error("u1,v1,z1\n"), Contains("mem.csv:1") && Contains("header"));
    CHECK_THAT(parse_error(std::string(kHeader) + ",\n"), Contains("no name"));
    CHECK_THROWS_WITH(read_labelled_csv("/nonexistent/dir/file.csv"), Contains("/nonexistent/dir/file.csv"));
}

TEST_CASE("atomic writes never corrupt the file that was there") {
    const auto path = temp_dir() / "keep.csv";
    {
        std::ofstream(path) << "precious\n";
    }
    CHECK_THROWS_AS(write_file_atomically(path, [](std::ostream& out) {
                        out << "half written";
                        throw DataError("x", 0, "interrupted");
                    }),
                    DataError);
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    CHECK(line == "precious");
    for (const auto& e : std::filesystem::directory_iterator(path.parent_path()))
        CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
    CHECK_THROWS_WITH(write_file_atomically("/nonexistent/dir/out.csv", [](std::ostream&) {}),
                      Contains("/nonexistent/dir/out.csv"));
}

TEST_CASE("balanced split: 70/20/10, 1:1 in every part, disjoint, seeded") {
    std::vector<std::uint8_t> labels;
    for (int i = 0; i < 1000; ++i) labels.push_back(0);
    for (int i = 0; i < 400; ++i) labels.push_back(1);
    const auto s = balanced_split(labels, 7);
    CHECK(s.train.size() == 560);
    CHECK(s.test.size() == 160);
    CHECK(s.validation.size() == 80);
    for (const auto* part : {&s.train, &s.test, &s.validation}) {
        std::size_t dyn = 0;
        for (auto i : *part) dyn += labels[i];
        CHECK(dyn * 2 == part->size());
    }
    std::set<std::size_t> all;
    for (const auto* part : {&s.train, &s.test, &s.validation}) all.insert(part->begin(), part->end());
    CHECK(all.size() == 800);
    const auto again = balanced_split(labels, 7);
    CHECK(again.train == s.train);
    CHECK(again.test == s.test);
    CHECK(balanced_split(labels, 8).train != s.train);
    // Classes are interleaved, not one block after the other.
    std::size_t dyn_first_half = 0;
    for (std::size_t k = 0; k < s.train.size() / 2; ++k) dyn_first_half += labels[s.train[k]];
    CHECK(dyn_first_half > 100);
    CHECK(dyn_first_half < 180);
    // One class missing: every part is empty rather than unbalanced.
    const std::vector<std::uint8_t> only_static(50, 0);
    const auto empty = balanced_split(only_static, 1);
    CHECK(empty.train.empty());
    CHECK(empty.test.empty());
    CHECK_THROWS_AS(balanced_split(labels, 1, {0.5, 0.5, 0.5}), InvalidArgument);
}
