// The evidence suite's library (eval/suite.hpp) on hand-made inputs: the suite file (lists,
// ranges, every error with file and line), the summary statistics and paired comparisons on known
// numbers, the purpose, oracle-ceiling and target checks passing and failing, the plan's shell
// lines and their resume, and the Markdown report. No simulation or VO run.

#include <catch2/catch.hpp>

#include <mlpslam/error.hpp>
#include <mlpslam/eval/suite.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::eval;
using Catch::Matchers::Contains;

namespace {

/// The DataError `text` raises when parsed as suite "bad.txt" (fails when it raises none).
DataError parse_error(const std::string& text) {
    try {
        (void)parse_suite_text(text, "bad.txt");
    } catch (const DataError& e) {
        return e;
    }
    FAIL("expected a DataError for:\n" << text);
    return DataError("", 0, "");
}

/// One run's result.
SuiteRunResult run(const std::string& name, std::uint64_t rep, const std::string& mode, double ate) {
    SuiteRunResult r;
    r.name = name, r.replicate = rep, r.mode = mode, r.ate_rmse_m = ate, r.frames = 20;
    return r;
}

/// `mode`'s ATE over replicates 1.. of `name`.
void add(std::vector<SuiteRunResult>& out, const std::string& name, const std::string& mode, std::vector<double> ates) {
    for (std::size_t i = 0; i < ates.size(); ++i) out.push_back(run(name, i + 1, mode, ates[i]));
}

/// The check `name` of `entry`, or nullptr.
const SuiteCheck* find_check(const std::vector<SuiteCheck>& checks, const std::string& entry, const std::string& name) {
    for (const SuiteCheck& c : checks)
        if (c.entry == entry && c.name == name) return &c;
    return nullptr;
}

}  // namespace

TEST_CASE("a suite file reads scenarios, drives, modes, paths, lists and ranges", "[suite]") {
    const SuiteSpec s = parse_suite_text(
        "# the evidence suite\n"
        "\n"
        "scenario parked 1-5 120 movers-hurt   # five seeds\n"
        "scenario junction 1,3,7 60 boxes-hurt\n"
        "  scenario static 2-3,9 10 none\n"
        "drive 2011_09_26 2011_09_26_drive_0001_sync 0-4 none\n"
        "modes none,oracle,boxdrop,full\n"
        "model-without-boxes data/models/other.txt\n"
        "fit-on data/other.csv\n",
        "suite.txt");
    CHECK(s.file == "suite.txt");
    REQUIRE(s.entries.size() == 4);
    CHECK(s.entries[0].name == "parked");
    CHECK(s.entries[0].replicates == std::vector<std::uint64_t>{1, 2, 3, 4, 5});
    CHECK(s.entries[0].frames == 120);
    CHECK(s.entries[0].purpose == SuitePurpose::MoversHurt);
    CHECK(s.entries[0].line == 3);
    CHECK(s.entries[1].replicates == std::vector<std::uint64_t>{1, 3, 7});
    CHECK(s.entries[1].purpose == SuitePurpose::BoxesHurt);
    CHECK(s.entries[2].replicates == std::vector<std::uint64_t>{2, 3, 9});
    CHECK(s.entries[3].is_drive());
    CHECK(s.entries[3].date_dir == "2011_09_26");
    CHECK(s.entries[3].name == "2011_09_26_drive_0001_sync");
    CHECK(s.entries[3].replicates == std::vector<std::uint64_t>{0, 1, 2, 3, 4});
    CHECK(s.entries[3].frames == 0);
    CHECK(s.modes == std::vector<FilterMode>{FilterMode::None, FilterMode::Oracle, FilterMode::BoxDrop, FilterMode::Full});
    CHECK(s.model_without_boxes == "data/models/other.txt");
    CHECK(s.fit_on == "data/other.csv");
    CHECK(s.run_count() == (5 + 3 + 3 + 5) * 4);
    CHECK(format_replicates(s.entries[2].replicates) == "2,3,9");
    CHECK(format_replicates(s.entries[0].replicates) == "1-5");

    // the defaults: every mode, the shipped errors-only model and the K = 1 CSV
    const SuiteSpec d = parse_suite_text("scenario parked 1 20 none\r\n");  // CRLF too
    CHECK(d.modes.size() == kFilterModes.size());
    CHECK(d.has_mode(FilterMode::Cfp));
    CHECK(d.model_without_boxes == "data/models/mlp_kitti_0001_k1.txt");
    CHECK(d.fit_on == "data/kitti_raw_2011_09_26_0001_k1.csv");
}

TEST_CASE("every suite-file error names the file, the line and the bad value", "[suite]") {
    struct Case {
        const char* text;
        std::size_t line;
        const char* says;
    };
    const Case cases[] = {
        {"scenario parked 1-5 20 none\nscenarios junction 1 20 none\n", 2, "unknown keyword 'scenarios'"},
        {"scenario parked 5-1 20 none\n", 1, "range '5-1' ends (1) below its start (5)"},
        {"scenario parked 1-x 20 none\n", 1, "range '1-x'"},
        {"scenario parked 1,,2 20 none\n", 1, "empty item"},
        {"scenario parked 1,2,1 20 none\n", 1, "1 is given twice"},
        {"scenario parked -3 20 none\n", 1, "range '-3'"},
        {"scenario parked 1-100000 20 none\n", 1, "more than 1000 replicates"},
        {"scenario parked 1 0 none\n", 1, "frame count is 0"},
        {"scenario parked 1 ten none\n", 1, "frame count 'ten'"},
        {"scenario parked 1 20 movers\n", 1, "unknown purpose 'movers'"},
        {"scenario parked 1 20\n", 1, "takes 4 values"},
        {"\n\nscenario parked 1 20 none\nscenario parked 2 20 none\n", 4, "'parked' is given twice (first on line 3)"},
        {"scenario pa/rked 1 20 none\n", 1, "scenario name 'pa/rked'"},
        {"drive 2011_09_26 d 0-4\n", 1, "takes 4 values (DATE_DIR DRIVE FIRSTS PURPOSE)"},
        {"drive 2011_09_26 d 4-0 none\n", 1, "bad first-frame list"},
        {"drive .. d 0 none\n", 1, "date folder '..'"},
        {"scenario parked 1 20 none\nmodes none,fast\n", 2, "unknown mode 'fast'"},
        {"scenario parked 1 20 none\nmodes none,none\n", 2, "mode 'none' is given twice"},
        {"scenario parked 1 20 none\nmodes none\nmodes full\n", 3, "'modes' is given twice (first on line 2)"},
        {"scenario parked 1 20 none\nfit-on a b\n", 2, "'fit-on' takes 1 values"},
        {"modes none,full\nscenario parked 1 20 movers-hurt\n", 2, "needs mode 'oracle'"},
        {"modes none,oracle,full\nscenario parked 1 20 boxes-hurt\n", 2, "needs mode 'boxdrop'"},
    };
    for (const Case& c : cases) {
        INFO(c.text);
        const DataError e = parse_error(c.text);
        CHECK(e.file() == "bad.txt");
        CHECK(e.line() == c.line);
        CHECK_THAT(e.what(), Contains(c.says));
        CHECK_THAT(e.what(), Contains("bad.txt:" + std::to_string(c.line)));
    }
    // the bad word's position is the column: SEEDS is the 3rd word of a scenario line
    CHECK(parse_error("scenario parked 5-1 20 none\n").column() == 3);
    CHECK(parse_error("# nothing\n\n").line() == 0);
    CHECK_THAT(parse_error("# nothing\n\n").what(), Contains("no scenario or drive"));
    CHECK_THROWS_AS(read_suite("/nonexistent/suite.txt"), DataError);
    CHECK_THROWS_WITH(read_suite("/nonexistent/suite.txt"), Contains("/nonexistent/suite.txt"));
}

TEST_CASE("suite summaries: medians, quartiles, min-max and paired comparisons on known numbers", "[suite]") {
    const SuiteSpec spec = parse_suite_text("scenario parked 1-5 20 movers-hurt\nmodes none,oracle,boxdrop,full\n");
    std::vector<SuiteRunResult> r;
    add(r, "parked", "none", {2.0, 4.0, 1.0, 3.0, 5.0});
    add(r, "parked", "oracle", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "parked", "boxdrop", {1.0, 2.0, 0.5, 4.0, 2.5});
    add(r, "parked", "full", {1.0, 2.0, 1.0, 2.0, 5.0});  // ties with none on seeds 3 and 5
    r.push_back(run("other", 1, "none", 99.0));          // not in the suite: left out
    r[0].live = SuiteLiveLabels{0.8, 0.6, 0.7, 100};
    r[1].live = SuiteLiveLabels{0.9, 0.9, 0.9, 50};
    r[2].live = SuiteLiveLabels{0.0, 0.0, 0.0, 0};  // no scored point: not in the median
    r[0].observable = SuiteLiveLabels{0.5, 0.4, 0.44, 80};
    r[1].observable = SuiteLiveLabels{0.7, 0.8, 0.75, 40};
    r[2].observable = SuiteLiveLabels{0.9, 0.9, 0.9, 20};
    r[3].observable = SuiteLiveLabels{1.0, 1.0, 1.0, 0};  // no scored point: not in the medians
    r[0].static_point_loss = 0.10;
    r[1].static_point_loss = 0.02;
    r[2].static_point_loss = 0.04;  // seeds 4 and 5 report none (NaN): left out
    r[3].failures = 2;
    const auto s = summarise_suite(spec, r);
    REQUIRE(s.size() == 1);
    REQUIRE(s[0].modes.size() == 4);
    const SuiteModeSummary& none = *s[0].find("none");
    CHECK(none.ate.n == 5);
    CHECK(none.ate.median == Approx(3.0));
    CHECK(none.ate.min == 1.0);
    CHECK(none.ate.max == 5.0);
    CHECK(none.ate.q1 == Approx(2.0));
    CHECK(none.ate.q3 == Approx(4.0));
    CHECK(none.replicates == std::vector<std::uint64_t>{1, 2, 3, 4, 5});
    CHECK(none.ate_values == std::vector<double>{2.0, 4.0, 1.0, 3.0, 5.0});
    CHECK(none.live_f1_median == Approx(0.8));  // of 0.7 and 0.9
    CHECK(none.observable_precision_median == Approx(0.7));  // of 0.5, 0.7, 0.9
    CHECK(none.observable_recall_median == Approx(0.8));
    CHECK(none.observable_f1_median == Approx(0.75));
    CHECK(none.static_point_loss_median == Approx(0.04));  // of 0.10, 0.02, 0.04
    CHECK(none.failures == 2);
    CHECK(std::isnan(s[0].find("full")->live_f1_median));
    CHECK(std::isnan(s[0].find("full")->observable_f1_median));
    CHECK(std::isnan(s[0].find("full")->static_point_loss_median));
    CHECK(s[0].median("boxdrop") == Approx(2.0));
    CHECK(std::isnan(s[0].median("cfp")));
    REQUIRE(s[0].paired.size() == 3);
    const SuitePairedComparison& vs_none = *s[0].pair("none");
    CHECK(vs_none.paired == 5);
    CHECK(vs_none.wins == 3);  // strictly lower: the ties on seeds 3 and 5 are no wins
    CHECK(vs_none.median_ratio == Approx(2.0 / 3.0));  // ratios 0.5, 0.5, 1, 0.667, 1
    const SuitePairedComparison& vs_boxdrop = *s[0].pair("boxdrop");
    CHECK(vs_boxdrop.wins == 1);  // 1<1 no, 2<2 no, 1<0.5 no, 2<4 yes, 5<2.5 no
    CHECK(vs_boxdrop.median_ratio == Approx(1.0));
    CHECK(s[0].pair("oracle")->wins == 0);

    // pairing is by replicate: a seed only one mode has is left out
    std::vector<SuiteRunResult> gap = {run("parked", 1, "full", 1.0), run("parked", 2, "full", 3.0),
                                       run("parked", 2, "none", 4.0), run("parked", 3, "none", 0.5)};
    const auto g = summarise_suite(spec, gap);
    CHECK(g[0].pair("none")->paired == 1);
    CHECK(g[0].pair("none")->wins == 1);
    CHECK(g[0].pair("none")->median_ratio == Approx(0.75));
    CHECK(g[0].find("oracle")->ate.n == 0);
    CHECK(std::isnan(g[0].median("oracle")));

    const SampleStats even = sample_stats({4.0, 1.0, 3.0, 2.0});
    CHECK(even.median == Approx(2.5));
    CHECK(even.q1 == Approx(1.75));
    CHECK(even.q3 == Approx(3.25));
}

TEST_CASE("suite checks: purposes pass and fail, the oracle ceiling, the targets", "[suite]") {
    const SuiteSpec spec = parse_suite_text(
        "scenario parked 1-5 20 movers-hurt\n"
        "scenario junction 1-5 20 boxes-hurt\n"
        "scenario static 1-5 20 none\n"
        "drive 2011_09_26 d 0-4 none\n"
        "modes none,oracle,boxdrop,boxes,full\n");
    std::vector<SuiteRunResult> r;
    // parked: movers hurt (none 3.0 = 3 x oracle), full close to the oracle and below none on 5 of 5
    add(r, "parked", "none", {3.0, 3.0, 3.0, 3.0, 3.0});
    add(r, "parked", "oracle", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "parked", "boxdrop", {1.1, 1.1, 1.1, 1.1, 1.1});
    add(r, "parked", "boxes", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "parked", "full", {1.2, 1.2, 1.2, 1.2, 1.2});
    // junction: boxdrop only 1.2 x oracle (fails boxes-hurt, needs 1.3); boxes beats the oracle by far
    add(r, "junction", "none", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "junction", "oracle", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "junction", "boxdrop", {1.2, 1.2, 1.2, 1.2, 1.2});
    add(r, "junction", "boxes", {0.5, 0.5, 0.5, 0.5, 0.5});
    add(r, "junction", "full", {1.1, 1.1, 1.3, 1.3, 1.3});  // below boxdrop on 2 of 5
    // static: no purpose; oracle exactly 1.1 x the best (boundary passes)
    add(r, "static", "none", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "static", "oracle", {1.1, 1.1, 1.1, 1.1, 1.1});
    add(r, "static", "boxdrop", {1.05, 1.05, 1.05, 1.05, 1.05});
    add(r, "static", "boxes", {1.0, 1.0, 1.0, 1.0, 1.0});
    add(r, "static", "full", {1.06, 1.06, 1.06, 1.06, 1.06});  // 1.06 > 1.05 x 1.0: target missed
    // drive: full equal to none (passes <=), below boxdrop
    add(r, "d", "none", {0.5, 0.5, 0.5, 0.5, 0.5});
    add(r, "d", "oracle", {0.5, 0.5, 0.5, 0.5, 0.5});
    add(r, "d", "boxdrop", {0.6, 0.6, 0.6, 0.6, 0.6});
    add(r, "d", "boxes", {0.5, 0.5, 0.5, 0.5, 0.5});
    add(r, "d", "full", {0.5, 0.5, 0.5, 0.5, 0.5});
    for (auto& x : r) x.replicate -= x.name == "d" ? 1 : 0;  // the drive's first frames are 0-4
    const auto summaries = summarise_suite(spec, r);
    const auto checks = check_suite(summaries);

    const SuiteCheck* movers = find_check(checks, "parked", "movers-hurt");
    REQUIRE(movers != nullptr);
    CHECK(movers->kind == SuiteCheckKind::Purpose);
    CHECK(movers->fatal());
    CHECK(movers->passed);
    CHECK(movers->value == Approx(3.0));
    CHECK_THAT(movers->numbers, Contains("none 3.000 m / oracle 1.000 m = 3.00 x (>= 1.50 x)"));
    CHECK(find_check(checks, "parked", "boxes-hurt") == nullptr);
    CHECK(find_check(checks, "parked", "oracle-ceiling")->passed);
    CHECK(find_check(checks, "parked", "full-vs-oracle")->passed);       // 1.2 <= 1.25
    CHECK(find_check(checks, "parked", "full-beats-none")->passed);      // 5 of 5
    CHECK_FALSE(find_check(checks, "parked", "full-vs-baselines")->passed);  // 1.2 > 1.05 x boxdrop 1.1
    CHECK_THAT(find_check(checks, "parked", "full-vs-baselines")->numbers, Contains("boxdrop 1.100 m"));

    const SuiteCheck* boxes = find_check(checks, "junction", "boxes-hurt");
    REQUIRE(boxes != nullptr);
    CHECK_FALSE(boxes->passed);
    CHECK(boxes->value == Approx(1.2));
    CHECK_THAT(boxes->sentence, Contains("does not show what it is for"));
    const SuiteCheck* ceiling = find_check(checks, "junction", "oracle-ceiling");
    CHECK_FALSE(ceiling->passed);  // oracle 1.0 = 2 x boxes 0.5
    CHECK(ceiling->kind == SuiteCheckKind::OracleCeiling);
    CHECK_FALSE(ceiling->fatal());
    CHECK_THAT(ceiling->numbers, Contains("best (boxes) 0.500 m"));
    const SuiteCheck* beats = find_check(checks, "junction", "full-beats-boxdrop");
    CHECK_FALSE(beats->passed);
    CHECK(beats->numbers == "full lower on 2 of 5 paired seeds (>= 80 %)");
    CHECK(find_check(checks, "junction", "full-beats-none") == nullptr);

    CHECK(find_check(checks, "static", "oracle-ceiling")->passed);  // 1.1 x exactly
    CHECK_FALSE(find_check(checks, "static", "full-vs-baselines")->passed);
    CHECK(find_check(checks, "static", "movers-hurt") == nullptr);

    const SuiteCheck* drive = find_check(checks, "d", "full-vs-none-and-boxdrop");
    REQUIRE(drive != nullptr);
    CHECK(drive->passed);
    CHECK(find_check(checks, "d", "full-vs-baselines") == nullptr);  // the drive has its own target

    const auto failed = failed_purposes(checks);
    REQUIRE(failed.size() == 1);
    CHECK(failed[0]->entry == "junction");

    // a purpose whose modes have no run fails (it cannot pass by absence)
    std::vector<SuiteRunResult> partial;
    add(partial, "parked", "none", {3.0});
    const auto p = check_suite(summarise_suite(spec, partial));
    CHECK_FALSE(find_check(p, "parked", "movers-hurt")->passed);
    CHECK_THAT(find_check(p, "parked", "movers-hurt")->sentence, Contains("oracle has no run"));
    CHECK(failed_purposes(p).size() == 2);  // and junction's boxes-hurt, which has no run at all

    // a suite without oracle has no ceiling; without full no target
    const SuiteSpec bare = parse_suite_text("scenario parked 1 20 none\nmodes none,boxdrop\n");
    std::vector<SuiteRunResult> b{run("parked", 1, "none", 1.0), run("parked", 1, "boxdrop", 1.0)};
    CHECK(check_suite(summarise_suite(bare, b)).empty());
}

TEST_CASE("the suite plan: simulations then runs, the right flags, resume of completed runs", "[suite]") {
    const SuiteSpec spec = parse_suite_text(
        "scenario parked 1-2 20 none\n"
        "drive 2011_09_26 2011_09_26_drive_0001_sync 3 none\n"
        "modes none,mlp,full,cfp\n");
    SuitePlanPaths paths;
    paths.data = "build/suite/data";
    paths.runs = "build/suite/runs";
    paths.binary = "build/release/bin/mlpslam";
    const SuitePlan plan = plan_suite(spec, paths);
    REQUIRE(plan.simulate.size() == 2);
    REQUIRE(plan.run.size() == 3 * 4);
    CHECK(plan.simulate[0].command ==
          "build/release/bin/mlpslam --quiet simulate --out build/suite/data/parked_s1_f20.tmp --seq 00 --scenario parked "
          "--frames 20 --seed 1 > /dev/null && mv -T build/suite/data/parked_s1_f20.tmp build/suite/data/parked_s1_f20");
    CHECK(plan.simulate[1].output == fs::path("build/suite/data/parked_s2_f20"));
    const SuiteJob& none = plan.run[0];
    CHECK(none.entry == "parked");
    CHECK(none.replicate == 1);
    CHECK(none.mode == "none");
    CHECK(none.output == fs::path("build/suite/runs/parked/1/none.json"));
    CHECK(none.command ==
          "mkdir -p build/suite/runs/parked/1 build/suite/data/trajectories/parked_s1_f20 && build/release/bin/mlpslam "
          "--quiet run --threads 1 --kitti-odom build/suite/data/parked_s1_f20 --seq 00 --mode none --json --out "
          "build/suite/data/trajectories/parked_s1_f20/none.txt > build/suite/runs/parked/1/none.json.tmp && mv "
          "build/suite/runs/parked/1/none.json.tmp build/suite/runs/parked/1/none.json");
    CHECK_THAT(plan.run[1].command, Contains("--mode mlp --model data/models/mlp_kitti_0001_k1.txt --json"));
    CHECK_THAT(plan.run[2].command, Contains("--mode full --json"));  // full: the shipped model, no --model
    CHECK_THAT(plan.run[3].command, Contains("--mode cfp --fit-on data/kitti_raw_2011_09_26_0001_k1.csv --json"));
    const SuiteJob& drive = plan.run[8];
    CHECK(drive.entry == "2011_09_26_drive_0001_sync");
    CHECK(drive.replicate == 3);
    CHECK_THAT(drive.command, Contains("run --threads 1 --kitti-raw ../shared/data/kitti_raw/2011_09_26 --drive "
                                       "2011_09_26_drive_0001_sync --first 3 --mode none --json --out "
                                       "build/suite/data/trajectories/2011_09_26_drive_0001_sync_first3/none.txt"));
    CHECK_THAT(drive.command, Contains("> build/suite/runs/2011_09_26_drive_0001_sync/3/none.json.tmp && mv "));
    const std::string text = plan.text();
    CHECK(text.rfind("# simulate\nbuild/release/bin/mlpslam --quiet simulate", 0) == 0);
    CHECK_THAT(text, Contains("\n# run\nmkdir -p build/suite/runs/parked/1 "));

    // resume: seed 1 complete, seed 2 half done and its sequence there; the drive's full done
    SuitePlanState state;
    state.run_done = [](const SuiteEntry& e, std::uint64_t rep, FilterMode mode, const fs::path& json) {
        CHECK(json.filename() == std::string(to_string(mode)) + ".json");
        if (e.is_drive()) return mode == FilterMode::Full;
        return rep == 1 || mode == FilterMode::None || mode == FilterMode::ClassifierOnly;
    };
    state.sequence = [](const SuiteEntry& e, const fs::path& dir) {
        CHECK(e.name == "parked");
        return dir.filename() == "parked_s2_f20" ? SequenceState::Current : SequenceState::Missing;
    };
    const SuitePlan resumed = plan_suite(spec, paths, state);
    CHECK(resumed.simulate.empty());      // seed 1 needs no run, seed 2's sequence is there
    CHECK(resumed.simulations_done == 2);
    CHECK(resumed.runs_done == 4 + 2 + 1);
    REQUIRE(resumed.run.size() == 2 + 3);
    CHECK(resumed.run[0].replicate == 2);
    CHECK(resumed.run[0].mode == "full");
    CHECK(resumed.run[1].mode == "cfp");

    // seed 2's sequence rendered by another simulator: rendered again, replacing it, and every
    // run on it done again although its JSON is complete
    state.sequence = [](const SuiteEntry&, const fs::path& dir) {
        return dir.filename() == "parked_s2_f20" ? SequenceState::Stale : SequenceState::Missing;
    };
    const SuitePlan stale = plan_suite(spec, paths, state);
    REQUIRE(stale.simulate.size() == 1);
    CHECK(stale.simulations_stale == 1);
    CHECK(stale.simulate[0].command ==
          "build/release/bin/mlpslam --quiet simulate --out build/suite/data/parked_s2_f20.tmp --seq 00 --scenario parked "
          "--frames 20 --seed 2 > /dev/null && rm -rf build/suite/data/parked_s2_f20 && mv -T "
          "build/suite/data/parked_s2_f20.tmp build/suite/data/parked_s2_f20");
    CHECK(stale.runs_done == 4 + 1);  // seed 1 and the drive's full
    REQUIRE(stale.run.size() == 4 + 3);
    for (std::size_t i = 0; i < 4; ++i) CHECK(stale.run[i].replicate == 2);

    // paths with blanks are quoted for the shell; the repo root prefixes model and fit-on
    SuitePlanPaths odd = paths;
    odd.data = "my data";
    odd.repo = "/src/mlp slam";
    const SuitePlan q = plan_suite(spec, odd);
    CHECK_THAT(q.simulate[0].command, Contains("--out 'my data/parked_s1_f20.tmp'"));
    CHECK_THAT(q.run[1].command, Contains("--model '/src/mlp slam/data/models/mlp_kitti_0001_k1.txt'"));
    CHECK(shell_quote("it's") == "'it'\\''s'");
}

TEST_CASE("the suite report: check table on top, a table per scenario, paired lines, figures, missing runs",
          "[suite]") {
    const SuiteSpec spec = parse_suite_text("scenario parked 1-3 20 movers-hurt\nmodes none,oracle,full\n", "s.txt");
    std::vector<SuiteRunResult> r;
    add(r, "parked", "none", {2.0, 3.0, 4.0});
    add(r, "parked", "oracle", {1.0, 1.0, 1.25});
    add(r, "parked", "full", {1.1, 1.2, 1.3});
    r[6].live = SuiteLiveLabels{0.9, 0.8, 0.85, 10};
    const auto summaries = summarise_suite(spec, r);
    const auto checks = check_suite(summaries);
    SuiteReportOptions options;
    options.figures = {{"parked", "figures/suite_parked.png"}};
    options.missing = {"parked seed 4 full: runs/parked/4/full.json"};
    const std::string md = suite_report(spec, summaries, checks, options);
    CHECK(md.rfind("# Evidence suite\n", 0) == 0);
    CHECK_THAT(md, Contains("Suite `s.txt`: 1 scenario and 0 drives, 3 modes, 9 runs asked for, 8 found."));
    CHECK_THAT(md, Contains("| parked | movers-hurt | purpose | PASS | none 3.000 m / oracle 1.000 m = 3.00 x (>= 1.50 x) |"));
    CHECK(md.find("## Checks") < md.find("## parked"));
    CHECK_THAT(md, Contains("Simulated scenario `parked`, seeds 1-3 (3), 20 frames, purpose movers-hurt."));
    CHECK_THAT(md, Contains("| mode | n | median ATE (m) | min-max (m) | live F1 median | observable P / R / F1 (medians) | "
                            "static-point loss (median) | failed frames |"));
    CHECK_THAT(md, Contains("| none | 3 | 3.000 | 2.000-4.000 | - | - | - | 0 |"));
    CHECK_THAT(md, Contains("| full | 3 | 1.200 | 1.100-1.300 | 0.850 | - | - | 0 |"));
    CHECK_THAT(md, Contains("- full vs none: full lower on 3 of 3, median ratio full/none 0.400"));
    CHECK_THAT(md, Contains("- PASS movers-hurt (purpose): "));
    CHECK_THAT(md, Contains("![parked: ATE per mode](figures/suite_parked.png)"));
    CHECK_THAT(md, Contains("## Missing runs"));
    CHECK_THAT(md, Contains("- parked seed 4 full: runs/parked/4/full.json"));

    const std::string table = suite_check_table(checks);
    CHECK(table.rfind("result  kind", 0) == 0);
    CHECK_THAT(table, Contains("PASS    purpose        parked    movers-hurt"));
    CHECK_THAT(table, Contains("purpose: 1 of 1 pass; oracle ceiling: 1 of 1 pass; target: "));
}
