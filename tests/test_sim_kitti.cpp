// Simulated sequences on disk: the KITTI odometry tree loads through the odometry loader and the
// tracking-label reader, exact labels agree with the 3-D-box rule, and the simulate / label
// commands work end to end.

#include <catch2/catch.hpp>

#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/sim_writer.hpp>
#include <mlpslam/kitti/tracking_labels.hpp>
#include <mlpslam/label/sim_labeller.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/sim/sequence.hpp>

#include <nlohmann/json.hpp>

#include "mlpslam/cli.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace mlpslam;
using Catch::Matchers::Contains;

namespace {

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("mlpslam_sim_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

struct Result {
    int status;
    std::string out, err;
};
Result run(std::vector<std::string> args) {
    args.insert(args.begin(), "mlpslam");
    std::ostringstream out, err;
    const int status = cli::run(args, out, err);
    return {status, out.str(), err.str()};
}

}  // namespace

TEST_CASE("a written simulated tree loads through the odometry loader and the tracking-label reader", "[sim]") {
    const fs::path root = fresh_dir("tree");
    sim::SimConfig config;
    config.scenario = sim::Scenario::Junction, config.seed = 9, config.frames = 3;
    sim::StereoSimulator simulator(config);
    const auto summary = kitti::write_simulated_sequence(simulator, root, "04");
    CHECK(summary.frames == 3);
    CHECK(summary.labels > 0);
    // stamped with the simulator's version; a folder without a stamp or with a foreign one reads 0
    CHECK(kitti::simulated_version(root / "sequences" / "04") == sim::simulator_version(sim::Scenario::Junction));
    CHECK(kitti::simulated_version(root / "sequences" / "no such") == 0);
    {
        const fs::path odd = fresh_dir("stamp");
        std::ofstream(odd / "simulator.txt") << "someone else's 7\n";
        CHECK(kitti::simulated_version(odd) == 0);
        fs::remove_all(odd);
    }

    const kitti::OdometrySequence seq = kitti::load_odometry_sequence(root, "04");
    REQUIRE(seq.size() == 3);
    REQUIRE(seq.has_poses());
    CHECK(seq.camera.fx == Approx(718.856));
    CHECK(seq.camera.cx == Approx(607.1928));
    CHECK(seq.camera.baseline_m == Approx(0.54).epsilon(1e-12));
    CHECK(seq.camera.width_px == 1241);
    CHECK(seq.camera.height_px == 376);
    CHECK(seq.times_s[1] == Approx(0.1));
    CHECK((seq.poses[0].translation).norm() == 0.0);
    const kitti::TrackingLabels labels = kitti::read_tracking_labels(seq.sequence_dir / "labels.txt");
    CHECK(labels.labels.size() == summary.labels);
    sim::SimFrame f;
    for (std::size_t t = 0; t < 3; ++t) {
        simulator.render(t, f);
        CHECK((seq.poses[t].translation - f.pose.translation).norm() < 1e-9);
        CHECK((seq.poses[t].rotation - f.pose.rotation).norm() < 1e-9);
        const opencv::StereoImages images = opencv::read_stereo_pair(seq.image_files(t));
        CHECK(std::equal(f.left.begin(), f.left.end(), images.left.ptr<std::uint8_t>(0)));
        CHECK(std::equal(f.right.begin(), f.right.end(), images.right.ptr<std::uint8_t>(0)));
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.png", t);
        const cv::Mat ids = label::read_object_id_image(seq.sequence_dir / "object_id" / name);
        CHECK(std::equal(f.object_id.begin(), f.object_id.end(), ids.ptr<std::uint16_t>(0)));
        const auto of_frame = labels.of_frame(static_cast<int>(t));
        REQUIRE(of_frame.size() == f.objects.size());
        const auto boxes = labels.boxes_of_frame(static_cast<int>(t));
        REQUIRE(boxes.size() == f.objects.size());
        for (std::size_t i = 0; i < of_frame.size(); ++i) {
            const auto& l = of_frame[i];
            const auto& o = f.objects[i];
            CHECK(l.track_id == o.track_id);
            CHECK(boxes[i].track_id == o.track_id);
            CHECK(boxes[i].object_class == o.object_class);
            CHECK(l.moving == o.moving);
            CHECK(std::abs(l.box.x_min - o.box_2d.x_min) < 1e-3);
            CHECK(std::abs(l.box.y_max - o.box_2d.y_max) < 1e-3);
            const RigidMotion c = l.camera_from_object();
            CHECK((c.translation - o.camera_from_object.translation).norm() < 1e-5);
            CHECK((c.rotation - o.camera_from_object.rotation).norm() < 1e-5);
        }
    }
    fs::remove_all(root);
}

TEST_CASE("tracking labels: round trip of the pose columns, errors name file and line", "[sim]") {
    kitti::TrackingLabel l;
    l.frame = 4, l.track_id = 17, l.object_class = ObjectClass::Cyclist, l.box = {10, 20, 30, 60};
    l.height_m = 1.8, l.width_m = 0.6, l.length_m = 1.8, l.moving = true;
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix() *
                              kitti::TrackingLabel::kitti_from_object_axes();
    l.set_pose({r, Eigen::Vector3d(2, 1.6, 15)});
    CHECK(l.rotation_y_rad == Approx(0.7));
    CHECK(l.rotation_x_rad == Approx(0.01));
    CHECK(l.rotation_z_rad == Approx(-0.02));
    CHECK(l.alpha_rad == Approx(0.7 - std::atan2(2.0, 15.0)));
    CHECK((l.camera_from_object().rotation - r).norm() < 1e-12);
    const fs::path dir = fresh_dir("labels");
    const fs::path good = dir / "labels.txt";
    std::ofstream(good) << kitti::format_tracking_label(l) << "\n\n"
                        << "5 3 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n";
    const auto read = kitti::read_tracking_labels(good);
    REQUIRE(read.labels.size() == 2);
    CHECK(read.labels[0].track_id == 17);
    CHECK(read.labels[0].moving);
    CHECK(read.labels[0].rotation_x_rad == Approx(0.01).margin(1e-6));
    CHECK(read.labels[1].rotation_x_rad == 0.0);
    CHECK(read.boxes_of_frame(5).size() == 1);
    CHECK(read.boxes_of_frame(6).empty());
    auto fails_at = [&](const std::string& text, const std::string& where) {
        const fs::path p = dir / "bad.txt";
        std::ofstream(p) << text;
        try {
            (void)kitti::read_tracking_labels(p);
            FAIL("no error for " << text);
        } catch (const DataError& e) {
            CHECK_THAT(std::string(e.what()), Contains(p.string() + ":" + where));
        }
    };
    fails_at("0 1 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1\n", "1");           // 17 columns
    fails_at("0 1 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n0 1 Boat 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n", "2");
    fails_at("0 1 Car 0 0 0 1 2 3 4 1.5 -1 4.2 0 1.6 10 0.1 0\n", "1");          // negative size
    fails_at("0 1 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 2\n", "1");          // moving flag 2
    fails_at("3 1 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n2 1 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n", "2");
    fails_at("0 1 Car 0 0 0 5 2 3 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n", "1");          // x1 > x2
    // Finite but beyond what a float box or a position can hold: refused, not cast (UB).
    fails_at("0 1 Car 0 0 0 1 2 1e300 4 1.5 1.8 4.2 0 1.6 10 0.1 0\n", "1");
    fails_at("0 1 Car 0 0 0 1 2 3 4 1.5 1.8 4.2 0 1.6 1e200 0.1 0\n", "1");
    fs::remove_all(dir);
}

TEST_CASE("exact simulated labels agree with the 3-D-box rule", "[sim]") {
    const fs::path root = fresh_dir("labels_rule");
    sim::SimConfig config;
    config.scenario = sim::Scenario::Junction, config.seed = 21, config.frames = 6;
    sim::StereoSimulator simulator(config);
    (void)kitti::write_simulated_sequence(simulator, root, "00");
    const kitti::OdometrySequence seq = kitti::load_odometry_sequence(root, "00");
    const kitti::TrackingLabels labels = kitti::read_tracking_labels(seq.sequence_dir / "labels.txt");
    label::LabelBuildConfig lc;
    lc.frontend.features = 3000;
    const label::LabelledDrive result = label::build_simulated_labelled_dataset(seq, labels, lc);
    const auto& ds = result.dataset;
    REQUIRE(ds.extra_columns.size() == label::kLabelExtraColumns.size());
    const auto objects = label::simulated_objects(labels, seq);
    const auto amb = ds.extra_numbers("ambiguous");
    const auto track = ds.extra_numbers("track");
    const auto motion = ds.extra_numbers("motion_px");
    std::size_t compared = 0, agree = 0, dynamic = 0;
    for (std::size_t i = 0; i < ds.size(); ++i) {
        const auto& r = ds.rows[i];
        if (r.label == kDynamicClass) {
            ++dynamic;
            CHECK(motion[i] > 0);
        } else {
            CHECK(motion[i] == 0);
        }
        if (amb[i] != 0) continue;
        const auto t0 = static_cast<std::size_t>(r.id1), t = static_cast<std::size_t>(r.id2);
        const RigidMotion rel = seq.relative_motion(t0, t);
        const auto current = label::pair_objects(objects.by_frame[t0], objects.by_frame[t], rel);
        Correspondence c;
        c.u1 = r.u1, c.v1 = r.v1, c.depth1_m = r.z1, c.u2 = r.u2, c.v2 = r.v2;
        const label::GeometricLabel g = label::label_correspondence(seq.camera, rel, objects.by_frame[t0], current, c, lc.margin);
        if (g.outcome != label::LabelOutcome::Labelled || g.ambiguous) continue;
        ++compared;
        const bool same = g.label == r.label && (r.label == kStaticClass || g.track_id == track[i]);
        agree += same;
    }
    INFO("rows " << ds.size() << ", dynamic " << dynamic << ", compared " << compared << ", agree " << agree);
    CHECK(dynamic > 30);
    CHECK(compared > 200);
    CHECK(static_cast<double>(agree) >= 0.97 * static_cast<double>(compared));
    fs::remove_all(root);
}

TEST_CASE("mlpslam simulate and label --kitti-odom end to end, bad values exit 2", "[sim]") {
    const fs::path root = fresh_dir("cli");
    auto r = run({"simulate", "--out", root.string(), "--seq", "07", "--scenario", "static", "--frames", "3", "--seed", "5", "--json"});
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["frames"] == 3);
    CHECK(j["moving_labels"] == 0);
    CHECK(fs::is_regular_file(root / "sequences" / "07" / "image_1" / "000002.png"));
    CHECK(fs::is_regular_file(root / "poses" / "07.txt"));
    const fs::path csv = root / "labels.csv";
    r = run({"label", "--kitti-odom", root.string(), "--seq", "07", "--out", csv.string(), "--features", "1500", "--json"});
    REQUIRE(r.status == 0);
    const auto lj = nlohmann::json::parse(r.out);
    CHECK(lj["frame_pairs"] == 2);
    CHECK(lj["dynamic"] == 0);
    const LabelledDataset ds = read_labelled_csv(csv);
    CHECK(ds.size() == lj["rows"].get<std::size_t>());
    CHECK(ds.extra_index("motion_px"));
    CHECK(ds.extra_index("ambiguous"));
    CHECK(run({"simulate", "--out", root.string(), "--scenario", "city", "--frames", "3"}).status == 2);
    CHECK(run({"simulate", "--out", root.string(), "--frames", "0"}).status == 2);
    CHECK(run({"simulate", "--out", root.string(), "--frames", "-4"}).status == 2);
    CHECK(run({"simulate", "--out", root.string(), "--frames", "2000000"}).status == 2);
    const auto both = run({"label", "--kitti-odom", root.string(), "--seq", "07", "--kitti-raw", "x", "--drive", "1", "--out", csv.string()});
    CHECK(both.status == 2);
    CHECK_THAT(both.err, Contains("either"));
    const auto missing = run({"label", "--kitti-odom", root.string(), "--seq", "99", "--out", csv.string()});
    CHECK(missing.status == 2);
    CHECK_THAT(missing.err, Contains("99"));
    fs::remove_all(root);
}

TEST_CASE("mlpslam label --detector noisy: seeded rows grouped by the stand-in's boxes, reported", "[sim][detection]") {
    const fs::path root = fresh_dir("noisy");
    REQUIRE(run({"simulate", "--out", root.string(), "--seq", "00", "--scenario", "junction", "--frames", "8", "--seed", "3"}).status == 0);
    auto label = [&](const std::string& name, std::vector<std::string> extra) {
        std::vector<std::string> args{"label", "--kitti-odom", root.string(), "--seq", "00", "--out", (root / name).string(), "--json"};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto r = run(args);
        REQUIRE(r.status == 0);
        return nlohmann::json::parse(r.out);
    };
    const auto ideal = label("ideal.csv", {});
    const auto noisy = label("noisy.csv", {"--detector", "noisy", "--detector-seed", "4"});
    const auto again = label("again.csv", {"--detector", "noisy", "--detector-seed", "4"});
    const auto other = label("other.csv", {"--detector", "noisy", "--detector-seed", "5"});
    CHECK(ideal["detector"] == nlohmann::json{{"kind", "ideal"}});
    CHECK(noisy["detector"]["kind"] == "noisy");
    CHECK(noisy["detector"]["seed"] == 4);
    CHECK(noisy["detector"]["truth_boxes"].get<int>() > 0);
    CHECK(noisy["detector"]["output_boxes"].get<int>() > 0);
    auto bytes = [&](const std::string& name) {
        std::ifstream in(root / name, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    CHECK(bytes("noisy.csv") == bytes("again.csv"));  // deterministic in the seed
    CHECK(bytes("noisy.csv") != bytes("other.csv"));
    CHECK(bytes("noisy.csv") != bytes("ideal.csv"));
    // the truth is the same: a point both keep has the same label in both
    const LabelledDataset a = read_labelled_csv(root / "ideal.csv"), b = read_labelled_csv(root / "noisy.csv");
    REQUIRE(a.size() > 0);
    REQUIRE(b.size() > 0);
    std::map<std::tuple<int, float, float>, std::uint8_t> truth;
    for (const LabelledPoint& p : a.rows) truth[{p.id2, p.u2, p.v2}] = p.label;
    std::size_t shared = 0, agree = 0;
    for (const LabelledPoint& p : b.rows)
        if (auto it = truth.find({p.id2, p.u2, p.v2}); it != truth.end()) ++shared, agree += it->second == p.label;
    CHECK(shared > b.size() / 2);
    CHECK(agree == shared);
    const auto bad = run({"label", "--kitti-odom", root.string(), "--seq", "00", "--out", (root / "x.csv").string(), "--detector-seed", "4"});
    CHECK(bad.status == 2);
    CHECK_THAT(bad.err, Contains("--detector noisy"));
    fs::remove_all(root);
}
