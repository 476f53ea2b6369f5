// classify-eval and train with several sources: --train repeated (each split on its own),
// comma-pooled files, --test-part test scoring exactly the rows --data scores, and the refusals.

#include "synthetic_dataset.hpp"

#include "cli_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using test::run_cli;

namespace {

std::string write_synthetic(const fs::path& dir, const char* name, std::uint64_t seed) {
    testing::SyntheticDatasetConfig c;
    c.seed = seed;
    c.frames = 15;
    const auto path = (dir / name).string();
    write_labelled_csv(path, testing::make_synthetic_dataset(c));
    return path;
}

}  // namespace

TEST_CASE("classify-eval and train over several sources", "[eval][sources][cli]") {
    const auto dir = fs::temp_directory_path() / "mlpslam_test_sources_cli";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string a = write_synthetic(dir, "a.csv", 1), b = write_synthetic(dir, "b.csv", 2),
                      real = write_synthetic(dir, "real.csv", 3);
    const std::vector<std::string> common{"--drop-ambiguous", "--min-motion-px", "1", "--methods", "pointslot",
                                          "--seeds", "2", "--no-timings", "--json"};
    auto eval = [&](std::vector<std::string> args) {
        args.insert(args.begin(), "classify-eval");
        args.insert(args.end(), common.begin(), common.end());
        std::string out, err;
        INFO(err);
        REQUIRE(run_cli(args, out, err) == 0);
        return nlohmann::json::parse(out);
    };
    const auto alone = eval({"--data", real});
    const auto pooled = eval({"--train", a + "," + b, "--test", real, "--test-part", "test"});
    const auto both = eval({"--train", a + "," + b, "--train", real, "--test", real, "--test-part", "test"});
    // the same test rows as --data, whatever is trained on
    CHECK(pooled["split"]["test"] == alone["split"]["test"]);
    CHECK(both["split"]["test"] == alone["split"]["test"]);
    // training: the pool's train part, then the real source's
    CHECK(both["split"]["train"].get<std::size_t>() ==
          pooled["split"]["train"].get<std::size_t>() + alone["split"]["train"].get<std::size_t>());
    const auto all = eval({"--train", a, "--test", real});
    CHECK(all["split"]["test"].get<std::size_t>() > alone["split"]["test"].get<std::size_t>());

    std::string out, err;
    // a fit source scored on all its rows, --test-part without --train, an unknown part
    CHECK(run_cli({"classify-eval", "--train", real, "--test", real, "--methods", "pointslot"}, out, err) == 2);
    CHECK(run_cli({"classify-eval", "--data", real, "--test-part", "test", "--methods", "pointslot"}, out, err) == 2);
    CHECK(run_cli({"classify-eval", "--train", a, "--test", real, "--test-part", "some", "--methods", "pointslot"}, out,
                  err) != 0);

    // train: two sources; one source as before
    const auto model = (dir / "m.txt").string();
    REQUIRE(run_cli({"train", "--data", a + "," + b, "--data", real, "--out", model, "--epochs", "2", "--hidden", "4",
                     "--drop-ambiguous", "--min-motion-px", "1", "--json"},
                    out, err) == 0);
    const auto t2 = nlohmann::json::parse(out);
    REQUIRE(run_cli({"train", "--data", real, "--out", model, "--epochs", "2", "--hidden", "4", "--drop-ambiguous",
                     "--min-motion-px", "1", "--seed", "0", "--json"},
                    out, err) == 0);
    const auto t1 = nlohmann::json::parse(out);
    CHECK(t1["train"] == alone["split"]["train"]);
    CHECK(t1["test"] == alone["split"]["test"]);
    CHECK(t2["train"].get<std::size_t>() > t1["train"].get<std::size_t>());
    CHECK(run_cli({"train", "--data", "," + a, "--out", model}, out, err) == 2);  // an empty file name
}
