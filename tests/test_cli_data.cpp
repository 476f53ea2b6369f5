// mlpslam data check, in-process.
#include <catch2/catch.hpp>

#include "mlpslam/cli.hpp"

#include <mlpslam/io/labelled_csv.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using Catch::Matchers::Contains;

namespace {
struct Result {
    int status;
    std::string out, err;
};
Result run(std::vector<std::string> args) {
    args.insert(args.begin(), "mlpslam");
    std::ostringstream out, err;
    const int status = mlpslam::cli::run(args, out, err);
    return {status, out.str(), err.str()};
}
std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto p = std::filesystem::temp_directory_path() / name;
    std::ofstream(p) << text;
    return p;
}
}  // namespace

TEST_CASE("data check --json prints rows and class counts") {
    const auto p = write("mlpslam_cli_ok.csv",
                         "u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D,track\n"
                         "1,2,3,0,4,5,1,0,0,0,0,1\n1,2,3,0,4,5,1,1,0,0,0,1\n1,2,3,1,4,5,2,dynamic,0,0,0,2\n");
    const auto r = run({"data", "check", p.string(), "--json"});
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["rows"] == 3);
    CHECK(j["static"] == 1);
    CHECK(j["dynamic"] == 2);
    CHECK(j["frames"] == 2);
    const auto human = run({"data", "check", p.string()});
    CHECK(human.status == 0);
    CHECK_THAT(human.out, Contains("3 rows") && Contains("2 dynamic"));
}

TEST_CASE("data check: malformed and missing files exit 2 naming the line or file") {
    const auto p = write("mlpslam_cli_bad.csv", "u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D\n1,2,3,0,4,5,1,0,0,0,0\n1,2,x,0,4,5,1,0,0,0,0\n");
    const auto r = run({"data", "check", p.string(), "--json"});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("mlpslam_cli_bad.csv:3"));
    CHECK(r.out.empty());
    const auto missing = run({"data", "check", "/nonexistent/x.csv"});
    CHECK(missing.status == 2);
    CHECK_THAT(missing.err, Contains("/nonexistent/x.csv"));
}

TEST_CASE("command line: help, version, usage errors") {
    const auto help = run({"--help"});
    CHECK(help.status == 0);
    CHECK_THAT(help.out, Contains("data"));
    const auto sub_help = run({"data", "check", "--help"});
    CHECK(sub_help.status == 0);
    CHECK_THAT(sub_help.out, Contains("--json"));
    CHECK(run({"--version"}).status == 0);
    CHECK(run({}).status == 2);
    CHECK(run({"no-such-command"}).status == 2);
    CHECK(run({"data", "check"}).status == 2);
}
