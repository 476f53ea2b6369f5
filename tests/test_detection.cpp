// The detector stand-in: assignment against brute force, the box Kalman filter, the SORT tracker,
// the noise statistics, determinism, the ideal path, and invalid configs.
#include <catch2/catch.hpp>

#include <mlpslam/mlpslam.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <vector>

using namespace mlpslam;

namespace {

// Smallest total cost over every one-to-one assignment of the smaller side (brute force).
double brute_force_cost(const Eigen::MatrixXd& c) {
    const bool t = c.rows() > c.cols();
    const Eigen::MatrixXd m = t ? Eigen::MatrixXd(c.transpose()) : c;
    std::vector<int> cols(static_cast<std::size_t>(m.cols()));
    std::iota(cols.begin(), cols.end(), 0);
    double best = std::numeric_limits<double>::infinity();
    do {  // every permutation; the first m.rows() entries are the assignment (repeats are harmless)
        double s = 0;
        for (Eigen::Index i = 0; i < m.rows(); ++i) s += m(i, cols[static_cast<std::size_t>(i)]);
        best = std::min(best, s);
    } while (std::next_permutation(cols.begin(), cols.end()));
    return best;
}

DetectorGeometry kitti_geometry() { return DetectorGeometry{1242, 375, 721.5, 172.9, 1.65}; }

BoundingBox centred(double cx, double cy, double w, double h) {
    return {static_cast<float>(cx - w / 2), static_cast<float>(cy - h / 2), static_cast<float>(cx + w / 2),
            static_cast<float>(cy + h / 2)};
}

Detection detection_of(const BoundingBox& b, int truth, std::uint8_t moving = 0) {
    Detection d;
    d.object.object_class = ObjectClass::Car;
    d.object.box = b;
    d.truth_index = truth;
    d.truth_moving = moving;
    return d;
}

}  // namespace

TEST_CASE("assignment: Hungarian equals brute force on small random matrices", "[detection]") {
    AssignmentSolver solver;
    Rng rng(11);
    for (int trial = 0; trial < 400; ++trial) {
        const auto rows = static_cast<Eigen::Index>(1 + rng.uniform_index(6));
        const auto cols = static_cast<Eigen::Index>(1 + rng.uniform_index(6));
        Eigen::MatrixXd c(rows, cols);
        const bool integers = trial % 2 == 0;  // ties on half the trials
        for (Eigen::Index i = 0; i < rows; ++i)
            for (Eigen::Index j = 0; j < cols; ++j)
                c(i, j) = integers ? static_cast<double>(rng.uniform_index(4)) : rng.uniform(-2.0, 5.0);
        const auto match = solver.solve(c);
        REQUIRE(match.size() == static_cast<std::size_t>(rows));
        std::vector<int> used(static_cast<std::size_t>(cols), 0);
        double sum = 0;
        std::size_t assigned = 0;
        for (Eigen::Index i = 0; i < rows; ++i) {
            const int j = match[static_cast<std::size_t>(i)];
            if (j < 0) continue;
            REQUIRE(j < cols);
            REQUIRE(used[static_cast<std::size_t>(j)]++ == 0);
            sum += c(i, j);
            ++assigned;
        }
        CHECK(assigned == static_cast<std::size_t>(std::min(rows, cols)));
        CHECK(sum == Approx(brute_force_cost(c)).margin(1e-9));
        CHECK(solver.total_cost() == Approx(sum).margin(1e-9));
    }
    CHECK(solver.solve(Eigen::MatrixXd(0, 3)).empty());
    CHECK(solver.solve(Eigen::MatrixXd(2, 0)).size() == 2);
    Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 2);
    bad(1, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(solver.solve(bad), InvalidArgument);
}

TEST_CASE("box IoU", "[detection]") {
    const BoundingBox a{0, 0, 10, 10};
    CHECK(box_iou(a, a) == Approx(1.0));
    CHECK(box_iou(a, BoundingBox{5, 0, 15, 10}) == Approx(50.0 / 150.0));
    CHECK(box_iou(a, BoundingBox{20, 20, 30, 30}) == 0.0);
    CHECK(box_iou(a, BoundingBox{5, 5, 5, 9}) == 0.0);  // empty
}

TEST_CASE("box Kalman filter: constant-velocity box", "[detection]") {
    // centre moving (+3, -1) px/frame, area growing 60 px^2/frame, aspect 1.25
    auto truth = [](int t) {
        const double s = 2000 + 60.0 * t, r = 1.25, w = std::sqrt(s * r), h = s / w;
        return centred(300 + 3.0 * t, 150 - 1.0 * t, w, h);
    };
    BoxKalmanFilter kf(truth(0), BoxKalmanConfig{});
    CHECK(kf.state()[4] == 0.0);
    const BoundingBox start = kf.box();
    CHECK(start.x_min == Approx(truth(0).x_min).margin(1e-3));
    CHECK(start.y_max == Approx(truth(0).y_max).margin(1e-3));
    for (int t = 1; t <= 30; ++t) {
        kf.predict();
        kf.update(truth(t));
    }
    CHECK(kf.state()[4] == Approx(3.0).margin(0.05));
    CHECK(kf.state()[5] == Approx(-1.0).margin(0.05));
    CHECK(kf.state()[6] == Approx(60.0).margin(3.0));
    CHECK(kf.state()[3] == Approx(1.25).margin(1e-3));
    kf.predict();  // prediction alone follows the motion
    const BoundingBox p = kf.box(), q = truth(31);
    CHECK(p.x_min == Approx(q.x_min).margin(0.5));
    CHECK(p.y_min == Approx(q.y_min).margin(0.5));
    CHECK(p.x_max == Approx(q.x_max).margin(0.5));
    CHECK(p.y_max == Approx(q.y_max).margin(0.5));
    // the predicted uncertainty grows without updates, shrinks with one
    const double before = kf.covariance()(0, 0);
    kf.predict();
    CHECK(kf.covariance()(0, 0) > before);
    kf.update(truth(32));
    CHECK(kf.covariance()(0, 0) < before);
    CHECK((kf.covariance() - kf.covariance().transpose()).norm() < 1e-9);
}

TEST_CASE("box Kalman filter: a shrinking area stops at zero velocity", "[detection]") {
    BoxKalmanFilter kf(centred(100, 100, 40, 40), BoxKalmanConfig{});
    for (int t = 1; t <= 10; ++t) {
        kf.predict();
        const double side = 40 - 3.5 * t;
        kf.update(centred(100, 100, side, side));
    }
    for (int t = 0; t < 20; ++t) {
        kf.predict();
        CHECK(kf.state()[2] > 0.0);
        CHECK(kf.box().is_valid());
    }
}

TEST_CASE("SORT tracker: ids kept through jitter and misses, tracks start and end", "[detection]") {
    SortConfig two_hits;  // max_age 2 and coasting output as by default; confirmed at the second hit
    two_hits.min_hits = 2;
    SortTracker tracker(two_hits);
    Rng rng(5);
    // object A: frames 0-29, moving right 4 px/frame; missed at 6 and at 13-14. object B: frames
    // 8-19, moving left; missed at 15. A lone false positive at frame 10.
    std::map<int, std::vector<int>> ids;  // truth -> track ids seen
    int b_first_output = -1, a_last_output = -1;
    for (int t = 0; t < 34; ++t) {
        std::vector<Detection> dets;
        auto jitter = [&] { return 2.0 * rng.normal(); };
        if (t < 30 && t != 6 && t != 13 && t != 14)
            dets.push_back(detection_of(centred(200 + 4.0 * t + jitter(), 200 + jitter(), 80, 60), 0, 1));
        if (t >= 8 && t < 20 && t != 15)
            dets.push_back(detection_of(centred(900 - 5.0 * t + jitter(), 220 + jitter(), 50, 100), 1, 0));
        if (t == 10) dets.push_back(detection_of(centred(600, 300, 40, 30), -1));
        const auto out = tracker.update(dets, 1242, 375);
        bool a_seen = false;
        for (const auto& b : out) {
            INFO("frame " << t << " track " << b.object.track_id);
            CHECK(b.object.box.is_valid());
            CHECK(b.object.box.x_max <= 1241.0f);
            const BoundingBox a_truth = centred(200 + 4.0 * t, 200, 80, 60);
            const BoundingBox b_truth = centred(900 - 5.0 * t, 220, 50, 100);
            const int who = box_iou(b.object.box, a_truth) > 0.5 ? 0 : (box_iou(b.object.box, b_truth) > 0.5 ? 1 : -1);
            REQUIRE(who >= 0);  // the false positive never shows
            ids[who].push_back(b.object.track_id);
            if (who == 0) {
                a_seen = true;
                a_last_output = t;
                CHECK(b.moving == 1);
            }
            if (who == 1 && b_first_output < 0) b_first_output = t;
            CHECK(b.coasting == (b.truth_index < 0));
        }
        if (t >= 1 && t < 30) CHECK(a_seen);  // confirmed at frame 1, coasts through its misses
    }
    for (auto& [who, v] : ids) {
        INFO("object " << who);
        CHECK(std::all_of(v.begin(), v.end(), [&](int id) { return id == v.front(); }));
    }
    CHECK(ids[0].front() != ids[1].front());
    CHECK(b_first_output == 9);   // second hit
    CHECK(a_last_output == 31);   // coasts max_age = 2 frames past its last detection (29), then dies
    CHECK(tracker.track_count() == 0);
    CHECK(tracker.tracks_started() == 3);  // A, B, and the false positive (never confirmed)
}

TEST_CASE("SORT tracker: without coasting output a missed box is not shown", "[detection]") {
    SortConfig c;
    c.output_coasting = false;
    SortTracker tracker(c);
    for (int t = 0; t < 6; ++t) {
        std::vector<Detection> dets;
        if (t != 3) dets.push_back(detection_of(centred(300 + 2.0 * t, 200, 60, 40), 0));
        const auto out = tracker.update(dets, 1242, 375);
        CHECK(out.size() == (t == 3 ? 0u : 1u));
    }
}

TEST_CASE("SORT tracker by default masks a new object from its first detection", "[detection]") {
    // a SLAM system's map takes in whatever is unmasked, in the first frames most of all: a truck
    // ahead detected at frame 0 is output at frame 0, and missed at frame 1 it coasts; a lone
    // false positive shows for its frame and coasts max_age frames (a few static points refused)
    SortTracker tracker;
    REQUIRE(SortConfig{}.min_hits == 1);
    for (int t = 0; t < 10; ++t) {
        std::vector<Detection> dets;
        if (t != 1) dets.push_back(detection_of(centred(600 + 1.0 * t, 200, 300, 160), 0, 1));
        if (t == 4) dets.push_back(detection_of(centred(150, 300, 40, 30), -1));
        const auto out = tracker.update(dets, 1242, 375);
        INFO("frame " << t);
        REQUIRE_FALSE(out.empty());
        CHECK(box_iou(out.front().object.box, centred(600 + 1.0 * t, 200, 300, 160)) > 0.8);
        CHECK(out.front().coasting == (t == 1));
        CHECK(out.size() == (t >= 4 && t <= 6 ? 2u : 1u));  // the false positive: its frame, then max_age 2
    }
}

TEST_CASE("noisy detector: miss rate, jitter, scale, false positives, confusion within sampling error",
          "[detection]") {
    DetectorNoiseConfig noise;  // defaults: 10 % misses, 5 px, 5 %, 0.05 per box, 2 % confusion
    NoisyDetector detector(noise, kitti_geometry(), 3);
    // four large boxes well inside the image, so clipping never touches the statistics
    const std::vector<ObjectBox> truth{{ObjectClass::Car, 1, 1, centred(300, 190, 120, 80)},
                                       {ObjectClass::Cyclist, 2, 1, centred(600, 190, 60, 100)},
                                       {ObjectClass::Tram, 3, 1, centred(850, 180, 200, 120)},
                                       {ObjectClass::Van, 4, 1, centred(1050, 200, 100, 90)}};
    const std::vector<std::uint8_t> moving{0, 1, 1, 0};
    const std::size_t frames = 5000, n = frames * truth.size();
    std::size_t detected = 0, false_positives = 0, confused = 0;
    double sum_dx2 = 0, sum_dy = 0, sum_sw2 = 0;
    for (std::size_t t = 0; t < frames; ++t) {
        for (const auto& d : detector.detect(t, truth, moving)) {
            if (d.truth_index < 0) {
                ++false_positives;
                CHECK(is_potentially_dynamic(d.object.object_class));
                CHECK(d.truth_moving == 0);
                CHECK(d.object.box.is_valid());
                CHECK(d.object.box.x_min >= 0.0f);
                CHECK(d.object.box.y_max <= 374.0f);
                CHECK(d.object.box.y_max > 172.9f);  // feet below the horizon: on the road
                CHECK(d.object.score < 1.0f);
                continue;
            }
            ++detected;
            const auto& g = truth[static_cast<std::size_t>(d.truth_index)];
            CHECK(d.truth_moving == moving[static_cast<std::size_t>(d.truth_index)]);
            const double dx = 0.5 * (d.object.box.x_min + d.object.box.x_max) - 0.5 * (g.box.x_min + g.box.x_max);
            const double dy = 0.5 * (d.object.box.y_min + d.object.box.y_max) - 0.5 * (g.box.y_min + g.box.y_max);
            const double sw = d.object.box.width() / g.box.width() - 1.0;
            sum_dx2 += dx * dx, sum_dy += dy, sum_sw2 += sw * sw;
            confused += d.object.object_class != g.object_class;
            CHECK(is_potentially_dynamic(d.object.object_class));
            CHECK(d.object.track_id == -1);
        }
    }
    const double miss = 1.0 - static_cast<double>(detected) / static_cast<double>(n);
    const double miss_se = std::sqrt(0.1 * 0.9 / static_cast<double>(n));
    CHECK(std::abs(miss - 0.10) < 4 * miss_se);
    const double d = static_cast<double>(detected);
    // sd of a sample sd ~ sigma / sqrt(2 N): 4 of them is about 1.6 % here
    CHECK(std::sqrt(sum_dx2 / d) == Approx(5.0).epsilon(0.03));
    CHECK(std::abs(sum_dy / d) < 4 * 5.0 / std::sqrt(d));
    CHECK(std::sqrt(sum_sw2 / d) == Approx(0.05).epsilon(0.03));
    const double fp_per_box = static_cast<double>(false_positives) / static_cast<double>(n);
    CHECK(std::abs(fp_per_box - 0.05) < 4 * std::sqrt(0.05 / static_cast<double>(n)));
    const double confusion = static_cast<double>(confused) / d;
    CHECK(std::abs(confusion - 0.02) < 4 * std::sqrt(0.02 * 0.98 / d));
}

TEST_CASE("noisy detector: seeded per frame, independent of call order and of other boxes", "[detection]") {
    const std::vector<ObjectBox> truth{{ObjectClass::Car, 1, 1, centred(300, 190, 120, 80)},
                                       {ObjectClass::Pedestrian, 2, 1, centred(700, 200, 30, 80)}};
    auto same = [](std::span<const Detection> a, std::span<const Detection> b) {
        if (a.size() != b.size()) return false;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const auto &x = a[i].object, &y = b[i].object;
            if (x.box.x_min != y.box.x_min || x.box.y_min != y.box.y_min || x.box.x_max != y.box.x_max ||
                x.box.y_max != y.box.y_max || x.object_class != y.object_class || x.score != y.score ||
                a[i].truth_index != b[i].truth_index)
                return false;
        }
        return true;
    };
    NoisyDetector forward(DetectorNoiseConfig{}, kitti_geometry(), 42), backward(DetectorNoiseConfig{}, kitti_geometry(), 42),
        other(DetectorNoiseConfig{}, kitti_geometry(), 43);
    std::vector<std::vector<Detection>> f(50), b(50);
    for (std::size_t t = 0; t < 50; ++t) {
        const auto d = forward.detect(t, truth);
        f[t].assign(d.begin(), d.end());
    }
    for (std::size_t t = 50; t-- > 0;) {
        const auto d = backward.detect(t, truth);
        b[t].assign(d.begin(), d.end());
    }
    std::size_t differing = 0;
    for (std::size_t t = 0; t < 50; ++t) {
        CHECK(same(f[t], b[t]));
        differing += !same(f[t], other.detect(t, truth));
    }
    CHECK(differing > 40);
    // box 1's noise does not depend on box 0 being there
    NoisyDetector alone(DetectorNoiseConfig{}, kitti_geometry(), 42);
    const std::vector<ObjectBox> both_but_first_invalid{{ObjectClass::Car, 1, 1, BoundingBox{}}, truth[1]};
    for (std::size_t t = 0; t < 50; ++t) {
        const auto d = alone.detect(t, both_but_first_invalid);
        for (const auto& x : d) {
            if (x.truth_index != 1) continue;
            const auto it = std::find_if(f[t].begin(), f[t].end(), [](const Detection& y) { return y.truth_index == 1; });
            REQUIRE(it != f[t].end());
            CHECK(x.object.box.x_min == it->object.box.x_min);
        }
    }
}

TEST_CASE("detect_sequence: deterministic in the seed, ideal unchanged, flags follow the detections",
          "[detection]") {
    // three objects crossing the image over 40 frames, one of them moving
    std::vector<std::vector<ObjectBox>> truth(40);
    std::vector<std::vector<std::uint8_t>> moving(40);
    for (std::size_t t = 0; t < 40; ++t) {
        const double s = static_cast<double>(t);
        truth[t] = {{ObjectClass::Car, 0, 1, centred(100 + 8 * s, 200, 120, 80)},
                    {ObjectClass::Cyclist, 1, 1, centred(1100 - 5 * s, 210, 40, 90)},
                    {ObjectClass::Car, 2, 1, centred(600, 230, 150 + 2 * s, 100 + s)}};
        moving[t] = {0, 1, 0};
    }
    DetectorStandInConfig ideal;
    const DetectedSequence i = detect_sequence(truth, moving, kitti_geometry(), ideal);
    REQUIRE(i.boxes.size() == truth.size());
    for (std::size_t t = 0; t < truth.size(); ++t) {
        REQUIRE(i.boxes[t].size() == truth[t].size());
        for (std::size_t k = 0; k < truth[t].size(); ++k) {
            CHECK(i.boxes[t][k].track_id == truth[t][k].track_id);
            CHECK(i.boxes[t][k].box.x_min == truth[t][k].box.x_min);
            CHECK(i.boxes[t][k].box.y_max == truth[t][k].box.y_max);
        }
        CHECK(i.box_is_moving[t] == moving[t]);
    }
    CHECK(i.stats.truth_boxes == 120);
    CHECK(i.stats.false_positives == 0);

    DetectorStandInConfig noisy;
    noisy.kind = DetectorKind::Noisy;
    noisy.seed = 7;
    const DetectedSequence a = detect_sequence(truth, moving, kitti_geometry(), noisy);
    const DetectedSequence b = detect_sequence(truth, moving, kitti_geometry(), noisy);
    noisy.seed = 8;
    const DetectedSequence c = detect_sequence(truth, moving, kitti_geometry(), noisy);
    std::size_t differ = 0;
    for (std::size_t t = 0; t < truth.size(); ++t) {
        REQUIRE(a.boxes[t].size() == b.boxes[t].size());
        REQUIRE(a.box_is_moving[t].size() == a.boxes[t].size());
        for (std::size_t k = 0; k < a.boxes[t].size(); ++k) {
            CHECK(a.boxes[t][k].box.x_min == b.boxes[t][k].box.x_min);
            CHECK(a.boxes[t][k].track_id == b.boxes[t][k].track_id);
            // the moving box is the cyclist's, wherever the tracker put it in the list
            const bool on_cyclist = box_iou(a.boxes[t][k].box, truth[t][1].box) > 0.5;
            if (on_cyclist) CHECK(a.box_is_moving[t][k] == 1);
            if (a.box_is_moving[t][k]) CHECK(on_cyclist);
        }
        differ += a.boxes[t].size() != c.boxes[t].size() ||
                  (!a.boxes[t].empty() && a.boxes[t][0].box.x_min != c.boxes[t][0].box.x_min);
    }
    CHECK(differ > 30);
    CHECK(a.stats.truth_boxes == 120);
    CHECK(a.stats.missed > 0);
    CHECK(a.stats.output_boxes > 100);  // three tracks output from frame 0 (min_hits 1), coasting over misses
    CHECK(a.stats.tracks >= 3);
    CHECK_THROWS_AS(detect_sequence(truth, std::vector<std::vector<std::uint8_t>>(3), kitti_geometry(), noisy),
                    InvalidArgument);
}

TEST_CASE("detector configs: invalid values refused, naming the field", "[detection]") {
    auto refuses = [](auto config, const char* field) {
        INFO(field);
        try {
            config.validate();
            FAIL("accepted");
        } catch (const InvalidArgument& e) {
            CHECK(std::string(e.what()).find(field) != std::string::npos);
        }
    };
    DetectorNoiseConfig n;
    n.validate();
    {
        auto c = n; c.miss_rate = 1.5; refuses(c, "miss_rate");
    }
    {
        auto c = n; c.jitter_px = -1; refuses(c, "jitter_px");
    }
    {
        auto c = n; c.jitter_px = std::numeric_limits<double>::quiet_NaN(); refuses(c, "jitter_px");
    }
    {
        auto c = n; c.scale_jitter = 0.7; refuses(c, "scale_jitter");
    }
    {
        auto c = n; c.false_positive_rate = -0.1; refuses(c, "false_positive_rate");
    }
    {
        auto c = n; c.class_confusion = 2; refuses(c, "class_confusion");
    }
    {
        auto c = n; c.false_positive_min_depth_m = 60; refuses(c, "false_positive_min_depth_m");
    }
    SortConfig s;
    s.validate();
    {
        auto c = s; c.iou_threshold = 1.0; refuses(c, "iou_threshold");
    }
    {
        auto c = s; c.min_hits = 0; refuses(c, "min_hits");
    }
    {
        auto c = s; c.max_age = -1; refuses(c, "max_age");
    }
    {
        auto c = s; c.kalman.process_sd_velocity_px = 0; refuses(c, "process_sd_velocity_px");
    }
    DetectorGeometry g = kitti_geometry();
    g.validate();
    {
        auto c = g; c.width_px = 0; refuses(c, "width_px");
    }
    CHECK_THROWS_AS(NoisyDetector(DetectorNoiseConfig{.miss_rate = -1}, kitti_geometry(), 1), InvalidArgument);
    CHECK_THROWS_AS(DetectorGeometry::from_camera(StereoCamera{}), InvalidArgument);
    CHECK(parse_detector_kind("noisy") == DetectorKind::Noisy);
    CHECK(parse_detector_kind("ideal") == DetectorKind::Ideal);
    CHECK_FALSE(parse_detector_kind("yolo").has_value());
    NoisyDetector d(DetectorNoiseConfig{}, kitti_geometry(), 1);
    const std::vector<ObjectBox> one{{ObjectClass::Car, 1, 1, centred(300, 190, 120, 80)}};
    const std::vector<std::uint8_t> two{0, 1};
    CHECK_THROWS_AS(d.detect(0, one, two), InvalidArgument);
}
