// Hardening (issue 11): one test per class of damaged input the readers and commands must
// refuse by name (or read correctly), and outputs that never half-exist.
#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include "mlpslam/cli.hpp"

#include <mlpslam/camera.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/kitti/tracklets.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/random.hpp>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <bit>
#include <csignal>
#include <sys/stat.h>
#include <cstring>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using namespace mlpslam;
using namespace mlpslam::test;

namespace {

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        path = fs::temp_directory_path() / ("mlpslam_hardening_" + tag + "_" + std::to_string(::getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

void write_text(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
}

struct CliResult {
    int status;
    std::string out, err;
};
CliResult run_cli(std::vector<std::string> args) {
    args.insert(args.begin(), "mlpslam");
    std::ostringstream out, err;
    const int status = cli::run(args, out, err);
    return {status, out.str(), err.str()};
}

/// The message of the DataError `fn` throws (fails when it throws nothing or something else).
std::string data_error(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const DataError& e) {
        return e.what();
    }
    FAIL("expected a DataError");
    return {};
}

/// Rewrites LF line ends as `eol`.
std::string with_line_ends(const std::string& text, const std::string& eol) {
    std::string out;
    for (char c : text) {
        if (c == '\n') out += eol;
        else out += c;
    }
    return out;
}

const std::string kCsvHeader = "u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D";

/// Field by field, floats bit for bit (-0 differs from 0); padding ignored.
inline bool same_row(const mlpslam::LabelledPoint& a, const mlpslam::LabelledPoint& b) {
    auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
    return bits(a.u1) == bits(b.u1) && bits(a.v1) == bits(b.v1) && bits(a.z1) == bits(b.z1) && a.id1 == b.id1 &&
           bits(a.u2) == bits(b.u2) && bits(a.v2) == bits(b.v2) && a.id2 == b.id2 && a.label == b.label &&
           bits(a.e_intensity) == bits(b.e_intensity) && bits(a.e_reprojection_px2) == bits(b.e_reprojection_px2) &&
           bits(a.e_epipolar_px) == bits(b.e_epipolar_px);
}

}  // namespace

TEST_CASE("every text reader reads LF, CRLF, CR-only line ends and a UTF-8 BOM alike", "[hardening]") {
    const std::string csv = kCsvHeader + ",track\n1,2,3,0,4,5,1,0,1,2,3,7\n\n1.5,2,3,1,4,5,2,dynamic,1,2,3,8\n";
    const std::string calib = "P0: 700 0 15 0 0 700 10 0 0 0 1 0\nP1: 700 0 15 -378 0 700 10 0 0 0 1 0\n";
    const std::string poses = "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.5 0 1 0 0 0 0 1 1\n";
    const std::string tum = "# t x y z qx qy qz qw\n0.0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n";
    const std::string stamps = "2011-09-26 13:02:25.964389445\n2011-09-26 13:02:26.068102380\n";
    std::string oxts = "49.0 8.4 116";
    for (int i = 3; i < 30; ++i) oxts += " 0.1";
    oxts += "\n";
    for (const std::string eol : {"\n", "\r\n", "\r"}) {
        for (const std::string bom : {"", "\xEF\xBB\xBF"}) {
            INFO("line end " << (eol == "\n" ? "LF" : eol == "\r" ? "CR" : "CRLF") << (bom.empty() ? "" : " with BOM"));
            auto in = [&](const std::string& text) { return std::istringstream(bom + with_line_ends(text, eol)); };
            {
                auto s = in(csv);
                const LabelledDataset ds = parse_labelled_csv(s, "m.csv");
                REQUIRE(ds.size() == 2);
                CHECK(ds.extra_columns == std::vector<std::string>{"track"});
                CHECK(ds.extra_values == std::vector<std::string>{"7", "8"});
                CHECK(ds.rows[1].u1 == 1.5f);
                CHECK(ds.source_lines == std::vector<std::size_t>{2, 4});
            }
            {
                auto s = in(calib);
                const auto f = kitti::parse_key_value_file(s, "calib.txt");
                CHECK(f.values("P1", 12)[3] == -378.0);
                CHECK(f.entries.at("P1").line == 2);
            }
            {
                auto s = in(poses);
                const auto p = parse_kitti_poses(s, "p.txt");
                REQUIRE(p.size() == 2);
                CHECK(p[1].translation.z() == 1.0);
            }
            {
                auto s = in(tum);
                const auto p = parse_tum_trajectory(s, "t.txt");
                REQUIRE(p.size() == 2);
                CHECK(p[1].pose.translation.x() == 1.0);
            }
            {
                auto s = in(stamps);
                const auto t = kitti::parse_raw_timestamps(s, "timestamps.txt");
                REQUIRE(t.size() == 2);
                CHECK(t[1] == Approx(0.103712935).margin(1e-6));
            }
            {
                auto s = in(oxts);
                CHECK(kitti::parse_oxts_packet(s, "0.txt").alt_m() == 116.0);
            }
        }
    }
}

TEST_CASE("no reader holds a line longer than limits::kMaxLineBytes", "[hardening]") {
    const std::string huge(limits::kMaxLineBytes + 10, '1');
    const std::vector<std::pair<const char*, std::function<void(std::istream&)>>> readers{
        {"labelled CSV", [](std::istream& in) { (void)parse_labelled_csv(in, "f"); }},
        {"key-value", [](std::istream& in) { (void)kitti::parse_key_value_file(in, "f"); }},
        {"number rows", [](std::istream& in) { (void)kitti::parse_number_rows(in, "f", 0); }},
        {"KITTI poses", [](std::istream& in) { (void)parse_kitti_poses(in, "f"); }},
        {"TUM", [](std::istream& in) { (void)parse_tum_trajectory(in, "f"); }},
        {"raw timestamps", [](std::istream& in) { (void)kitti::parse_raw_timestamps(in, "f"); }},
        {"times.txt", [](std::istream& in) { (void)kitti::parse_odometry_times(in, "f"); }},
        {"OXTS", [](std::istream& in) { (void)kitti::parse_oxts_packet(in, "f"); }},
    };
    for (const auto& [what, read] : readers) {
        INFO(what);
        std::istringstream in("\n" + huge + "\n");  // line 1 empty (skipped by every reader), line 2 too long
        CHECK_THAT(data_error([&] { read(in); }), Contains("f:2") && Contains("kMaxLineBytes"));
    }
    // A device that never ends a line: the reader stops at the cap and names line 1.
    CHECK_THAT(data_error([] { (void)read_labelled_csv("/dev/zero"); }), Contains("/dev/zero:1") && Contains("kMaxLineBytes"));
    CHECK_THAT(data_error([] { (void)kitti::read_number_rows("/dev/zero", 0, "times file"); }), Contains("/dev/zero:1"));
}

TEST_CASE("labelled CSV: values beyond float range are refused by line and column", "[hardening]") {
    std::istringstream in(kCsvHeader + "\n1,2,3,0,4,5,1,0,0,0,0\n1,2,3,0,4,5,1,0,1e39,0,0\n");
    CHECK_THAT(data_error([&] { (void)parse_labelled_csv(in, "m.csv"); }),
               Contains("m.csv:3:9") && Contains("'e_I'") && Contains("float range"));
    std::istringstream ids(kCsvHeader + "\n1,2,3,3e9,4,5,1,0,0,0,0\n");
    CHECK_THAT(data_error([&] { (void)parse_labelled_csv(ids, "m.csv"); }), Contains("m.csv:2:4") && Contains("'id1'"));
    // Subnormal magnitudes are numbers, read as the nearest float.
    std::istringstream tiny(kCsvHeader + "\n1,2,3,0,4,5,1,0,1e-50,0,0\n");
    CHECK(parse_labelled_csv(tiny, "m.csv").rows[0].e_intensity == 0.0f);
}

TEST_CASE("labelled CSV: whatever the writer writes reads back identically, or it refuses first", "[hardening]") {
    Rng rng(11);
    LabelledDataset ds;
    ds.extra_columns = {"track", "object", "note"};
    const std::vector<std::string> words{"Car", "", "1", "Tram", "a b", "\xff\xfe"};
    for (int i = 0; i < 300; ++i) {
        LabelledPoint p;
        auto f = [&] { return static_cast<float>((rng.uniform() - 0.5) * std::pow(10.0, rng.uniform() * 76 - 38)); };
        p.u1 = f(), p.v1 = f(), p.z1 = f(), p.u2 = f(), p.v2 = f();
        p.e_intensity = f(), p.e_reprojection_px2 = f(), p.e_epipolar_px = f();
        p.id1 = static_cast<int>(rng.uniform() * 4e9 - 2e9);
        p.id2 = i == 0 ? std::numeric_limits<int>::max() : i == 1 ? std::numeric_limits<int>::min() : i;
        p.label = static_cast<std::uint8_t>(i % 2);
        const std::vector<std::string> extras{std::to_string(i), words[static_cast<std::size_t>(i) % words.size()],
                                              words[static_cast<std::size_t>(i + 1) % words.size()]};
        ds.append(p, extras);
    }
    ds.rows[5].u1 = std::numeric_limits<float>::denorm_min();
    ds.rows[6].u1 = -0.0f;
    ds.rows[7].u1 = std::numeric_limits<float>::max();
    std::ostringstream out;
    write_labelled_csv(out, ds);
    std::istringstream in(out.str());
    const LabelledDataset back = parse_labelled_csv(in, "round.csv");
    REQUIRE(back.size() == ds.size());
    CHECK(back.extra_columns == ds.extra_columns);
    CHECK(back.extra_values == ds.extra_values);
    for (std::size_t r = 0; r < ds.size(); ++r) {
        INFO("row " << r);
        CHECK(same_row(back.rows[r], ds.rows[r]));
    }

    // What the reader would refuse or change, the writer refuses before writing a byte.
    auto refused = [&](const std::function<void(LabelledDataset&)>& damage) {
        LabelledDataset bad = ds;
        damage(bad);
        std::ostringstream o;
        CHECK_THROWS_AS(write_labelled_csv(o, bad), InvalidArgument);
        CHECK(o.str().empty());
    };
    refused([](LabelledDataset& d) { d.rows[3].e_intensity = std::numeric_limits<float>::infinity(); });
    refused([](LabelledDataset& d) { d.rows[3].z1 = std::numeric_limits<float>::quiet_NaN(); });
    refused([](LabelledDataset& d) { d.extra_values[4] = " padded"; });
    refused([](LabelledDataset& d) { d.extra_values[4] = "two\rlines"; });
    refused([](LabelledDataset& d) { d.extra_columns[1] = "name "; });
    refused([](LabelledDataset& d) { d.extra_values[4] = std::string(limits::kMaxLineBytes, 'x'); });
}

TEST_CASE("json: --json output never dies on bytes that are not UTF-8", "[hardening]") {
    TempDir tmp("utf8");
    const fs::path csv = tmp.path / "bad\xff-name.csv";
    write_text(csv, kCsvHeader + ",\xff\xfe\n1,2,3,0,4,5,1,0,1,2,3,x\n");
    const auto r = run_cli({"data", "check", csv.string(), "--json"});
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j.at("rows") == 1);
    CHECK(j.at("extra_columns")[0].get<std::string>() == "\xEF\xBF\xBD\xEF\xBF\xBD");  // two U+FFFD
    CHECK(cli::json_text(nlohmann::json{{"k", std::string("\xc3")}}) == "{\"k\":\"\xEF\xBF\xBD\"}");
}

TEST_CASE("images: too small, too large or not the calibration's size are refused by file", "[hardening]") {
    TempDir tmp("images");
    const fs::path one = tmp.path / "one.png";
    REQUIRE(cv::imwrite(one.string(), cv::Mat(1, 1, CV_8UC1, cv::Scalar(9))));
    CHECK_THAT(data_error([&] { (void)opencv::read_gray_image(one); }),
               Contains("one.png") && Contains("1x1") && Contains("kMinImageSidePx"));

    StereoCamera camera;
    camera.fx = camera.fy = 700, camera.cx = 30, camera.cy = 20, camera.baseline_m = 0.5;
    opencv::StereoOrbFrontend frontend(camera);
    const cv::Mat tiny(1, 1, CV_8UC1, cv::Scalar(1));
    CHECK_THROWS_WITH(frontend.process(tiny, tiny), Contains("1x1") && Contains("kMinImageSidePx"));

    // Odometry layout: frame 1 is 96x64, the camera (from frame 0) 64x64.
    const fs::path seq = tmp.path / "sequences" / "s";
    for (int i = 0; i < 2; ++i)
        for (const char* cam : {"image_0", "image_1"}) {
            fs::create_directories(seq / cam);
            char name[16];
            std::snprintf(name, sizeof name, "%06d.png", i);
            REQUIRE(cv::imwrite((seq / cam / name).string(), cv::Mat(64, i == 0 ? 64 : 96, CV_8UC1, cv::Scalar(5))));
        }
    write_text(seq / "calib.txt", "P0: 700 0 32 0 0 700 32 0 0 0 1 0\nP1: 700 0 32 -378 0 700 32 0 0 0 1 0\n");
    write_text(seq / "times.txt", "0\n0.1\n");
    const auto s = kitti::load_odometry_sequence(tmp.path, "s");
    CHECK(opencv::read_stereo_pair(s.image_files(0)).left.cols == 64);
    CHECK_THAT(data_error([&] { (void)opencv::read_stereo_pair(s.image_files(1)); }),
               Contains("000001.png") && Contains("96x64") && Contains("calibration says 64x64"));
}

TEST_CASE("timestamps that go backwards or repeat are refused by line", "[hardening]") {
    std::istringstream equal("2011-09-26 13:02:25.9\n2011-09-26 13:02:25.9\n");
    CHECK_THAT(data_error([&] { (void)kitti::parse_raw_timestamps(equal, "timestamps.txt"); }),
               Contains("timestamps.txt:2") && Contains("strictly increase"));
    std::istringstream back("0\n0.2\n\n0.1\n");
    CHECK_THAT(data_error([&] { (void)kitti::parse_odometry_times(back, "times.txt"); }),
               Contains("times.txt:4") && Contains("0.1"));
    std::istringstream tum("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
    CHECK_THAT(data_error([&] { (void)parse_tum_trajectory(tum, "t.txt"); }), Contains("t.txt:2"));
}

TEST_CASE("implausible physical values are refused with the value", "[hardening]") {
    auto p = [](double fx, double tx) {
        Eigen::Matrix<double, 3, 4> m;
        m << fx, 0, 600, tx, 0, fx, 180, 0, 0, 0, 1, 0;
        return m;
    };
    CHECK_THROWS_WITH(StereoCamera::from_projection_matrices(p(700, 0), p(700, -700e-300)), Contains("1e-300"));
    CHECK_THROWS_WITH(StereoCamera::from_projection_matrices(p(1e300, 0), p(1e300, -1e300)), Contains("1e+300"));
    CHECK_NOTHROW(StereoCamera::from_projection_matrices(p(707, 0), p(707, -381.8)));

    TempDir tmp("calib");
    const fs::path seq = tmp.path / "sequences" / "s";
    for (const char* cam : {"image_0", "image_1"}) {
        fs::create_directories(seq / cam);
        REQUIRE(cv::imwrite((seq / cam / "000000.png").string(), cv::Mat(64, 64, CV_8UC1, cv::Scalar(5))));
    }
    write_text(seq / "times.txt", "0\n");
    write_text(seq / "calib.txt", "P0: 700 0 32 0 0 700 32 0 0 0 1 0\nP1: 700 0 32 -7e-298 0 700 32 0 0 0 1 0\n");
    CHECK_THAT(data_error([&] { (void)kitti::load_odometry_sequence(tmp.path, "s"); }),
               Contains("calib.txt:2") && Contains("baseline 1e-300"));

    std::string oxts = "49.0 8.4 1e300";
    for (int i = 3; i < 30; ++i) oxts += " 0";
    std::istringstream in(oxts);
    CHECK_THAT(data_error([&] { (void)kitti::parse_oxts_packet(in, "0000000000.txt"); }),
               Contains("0000000000.txt:1:3") && Contains("altitude 1e+300"));

    std::istringstream far("1 0 0 1e300 0 1 0 0 0 0 1 0\n");
    CHECK_THAT(data_error([&] { (void)parse_kitti_poses(far, "est.txt"); }), Contains("est.txt:1") && Contains("kMaxCoordinateM"));
}

TEST_CASE("commands: a gap or RPE step longer than the data, NaN options, unwritable outputs exit 2 by name",
          "[hardening]") {
    TempDir tmp("cli");
    std::string gt, est;
    for (int i = 0; i < 5; ++i) {
        gt += "1 0 0 " + std::to_string(i) + " 0 1 0 0 0 0 1 0\n";
        est += "1 0 0 " + std::to_string(i) + " 0 1 0 0 0 0 1 " + (i == 3 ? "1e300" : "0") + "\n";
    }
    write_text(tmp.path / "gt.txt", gt);
    write_text(tmp.path / "est.txt", est);
    const std::string g = (tmp.path / "gt.txt").string(), e = (tmp.path / "est.txt").string();
    auto r = run_cli({"eval", "--gt", g, "--est", e});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("est.txt:4"));
    r = run_cli({"eval", "--gt", g, "--est", g, "--rpe-step", "5"});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("--rpe-step 5") && Contains("no pair"));
    CHECK(run_cli({"eval", "--gt", g, "--est", g, "--rpe-step", "4"}).status == 0);
    CHECK(run_cli({"eval", "--gt", g, "--est", g, "--format", "tum", "--max-time-difference", "nan"}).status == 2);
    CHECK(run_cli({"eval", "--gt", g, "--est", g, "--rpe-step", "0"}).status == 2);

    const std::string out = (tmp.path / "out.csv").string();
    for (const std::vector<std::string>& bad :
         {std::vector<std::string>{"--moving-speed", "nan"}, {"--sigma-disparity", "inf"}, {"--gap", "0"}, {"--features", "-1"}}) {
        std::vector<std::string> args{"label", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--out", out};
        args.insert(args.end(), bad.begin(), bad.end());
        INFO(bad[0] << " " << bad[1]);
        CHECK(run_cli(args).status == 2);
    }
    r = run_cli({"label", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--out", "/nonexistent/dir/out.csv"});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("/nonexistent/dir/out.csv") && Contains("--out"));
    r = run_cli({"label", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--out", tmp.path.string()});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("is a folder"));

    INFO("shared KITTI raw drive missing: " << kDateDir.string());
    REQUIRE(fs::is_directory(kDateDir));
    r = run_cli({"label", "--kitti-raw", kDateDir.string(), "--drive", "0001", "--out", out, "--gap", "108"});
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains("2011_09_26_drive_0001_sync") && Contains("gap 108") && Contains("108 frames"));
    CHECK_FALSE(fs::exists(out));
}

TEST_CASE("outputs: temporaries of killed writers are removed, by the signal or by the next write", "[hardening]") {
    TempDir tmp("atomic");
    const fs::path target = tmp.path / "out.csv";
    auto temporaries = [&] {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(tmp.path))
            if (e.path().filename().string().find(".tmp-") != std::string::npos) names.push_back(e.path().filename().string());
        return names;
    };

    // A writer killed by SIGTERM in the middle of its write leaves neither the target nor a temporary.
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        ::signal(SIGTERM, SIG_DFL);  // Catch2 installs its own handler; the library only takes default ones
        remove_temporaries_on_signals();
        write_file_atomically(target, [](std::ostream& out) {
            out << "half a file" << std::flush;
            ::raise(SIGTERM);
        });
        ::_exit(0);
    }
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == SIGTERM);
    CHECK(temporaries().empty());
    CHECK_FALSE(fs::exists(target));

    // SIGKILL cannot be caught: the next write of the same target removes what a dead process left,
    // and leaves a live process's temporary alone.
    const pid_t dead = ::fork();
    REQUIRE(dead >= 0);
    if (dead == 0) ::_exit(0);
    REQUIRE(::waitpid(dead, &status, 0) == dead);
    write_text(tmp.path / ("out.csv.tmp-" + std::to_string(dead) + "-1"), "left by a killed run");
    write_text(tmp.path / ("out.csv.tmp-" + std::to_string(::getppid()) + "-1"), "a live writer's");
    write_file_atomically(target, [](std::ostream& out) { out << "whole\n"; });
    CHECK(temporaries() == std::vector<std::string>{"out.csv.tmp-" + std::to_string(::getppid()) + "-1"});
    std::ifstream in(target);
    std::string text;
    std::getline(in, text);
    CHECK(text == "whole");

    CHECK_THROWS_AS(check_output_path(tmp.path / "missing" / "x.csv"), DataError);
    CHECK_THROWS_AS(check_output_path(tmp.path), DataError);
    CHECK_NOTHROW(check_output_path(target));
}

TEST_CASE("outputs: a device or a pipe is written through, never replaced by a file", "[hardening]") {
    // `--out /dev/null` once replaced /dev/null with a regular file (the rename of the temporary);
    // a FIFO stands in for the device here (a regression must not replace the machine's /dev/null).
    TempDir tmp("atomic_fifo");
    const fs::path fifo = tmp.path / "pipe";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const pid_t reader = ::fork();
    REQUIRE(reader >= 0);
    if (reader == 0) {
        ::alarm(20);  // a writer that never comes (the pipe replaced by a file) fails the test, not hangs it
        std::ifstream in(fifo);
        std::string line;
        std::getline(in, line);
        ::_exit(line == "through the pipe" ? 0 : 1);
    }
    write_file_atomically(fifo, [](std::ostream& out) { out << "through the pipe\n"; });
    int status = 0;
    REQUIRE(::waitpid(reader, &status, 0) == reader);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    CHECK(fs::is_fifo(fifo));
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(tmp.path)) left.push_back(e.path().filename().string());
    CHECK(left == std::vector<std::string>{"pipe"});
    CHECK_NOTHROW(check_output_path(fifo));  // only the pipe itself must be writable
}
