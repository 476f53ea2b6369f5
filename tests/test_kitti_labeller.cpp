// The labelling geometry against a second, simpler implementation (corner half-spaces, a sampled
// depth interval, object motion from the corner pairs by Umeyama), and the committed K = 1 CSV
// against the count targets and a re-derivation of a sample of its labels from the 3-D boxes.

#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/label/geometry.hpp>
#include <mlpslam/label/labeller.hpp>
#include <mlpslam/label/tracklet_objects.hpp>
#include <mlpslam/random.hpp>

#include <Eigen/Geometry>

#include "mlpslam/cli.hpp"

#include <array>
#include <limits>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;

namespace {

const fs::path kCsvK1 = fs::path(MLPSLAM_SOURCE_DIR) / "data" / "kitti_raw_2011_09_26_0001_k1.csv";
const fs::path kCsvK5 = fs::path(MLPSLAM_SOURCE_DIR) / "data" / "kitti_raw_2011_09_26_0001_k5.csv";

// ---- the second implementation ---------------------------------------------------------------

/// The 8 corners of a box of size (l, w, h) grown by `g` on every face, in the camera frame.
std::array<Eigen::Vector3d, 8> corners_camera(const label::FrameObject& o, double g) {
    std::array<Eigen::Vector3d, 8> c;
    int i = 0;
    for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0})
            for (double z : {-g, o.height_m + g})
                c[static_cast<std::size_t>(i++)] =
                    o.camera_from_object * Eigen::Vector3d(sx * (0.5 * o.length_m + g), sy * (0.5 * o.width_m + g), z);
    return c;
}

/// Point in the convex hull of the box corners: on the inner side of all 6 face planes.
/// Faces are found from the corner index bits (bit 2: x, bit 1: y, bit 0: z), normals point away
/// from the centroid.
bool inside_half_spaces(const std::array<Eigen::Vector3d, 8>& c, const Eigen::Vector3d& p, double tol = 1e-9) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& q : c) centroid += q / 8.0;
    for (int bit = 0; bit < 3; ++bit)
        for (int value = 0; value < 2; ++value) {
            std::array<Eigen::Vector3d, 4> f;
            int n = 0;
            for (int k = 0; k < 8; ++k)
                if (((k >> (2 - bit)) & 1) == value) f[static_cast<std::size_t>(n++)] = c[static_cast<std::size_t>(k)];
            Eigen::Vector3d normal = (f[1] - f[0]).cross(f[2] - f[0]).normalized();
            if (normal.dot(f[0] - centroid) < 0) normal = -normal;
            if (normal.dot(p - f[0]) > tol) return false;
        }
    return true;
}

/// Any of 4001 samples of the depth interval X (z +- m) / z inside the grown box.
bool interval_meets(const label::FrameObject& o, const Eigen::Vector3d& x, double m, double g) {
    const auto c = corners_camera(o, g);
    for (int i = 0; i <= 4000; ++i) {
        const double s = (x.z() - m + 2.0 * m * i / 4000.0) / x.z();
        if (inside_half_spaces(c, x * s, 1e-6)) return true;
    }
    return false;
}

/// The object's motion between two boxes from their 8 corner pairs (Umeyama, no scale), applied
/// to x, projected, compared with the static prediction.
/// motion_px is measured with the jitter-smoothed poses, so the corners are taken from those.
double motion_px_from_corners(const StereoCamera& cam, const RigidMotion& t_rel, label::FrameObject a,
                              label::FrameObject b, const Eigen::Vector3d& x) {
    a.camera_from_object = a.camera_from_object_smoothed;
    b.camera_from_object = b.camera_from_object_smoothed;
    const auto ca = corners_camera(a, 0.0), cb = corners_camera(b, 0.0);
    Eigen::Matrix<double, 3, 8> src, dst;
    for (int i = 0; i < 8; ++i) src.col(i) = ca[static_cast<std::size_t>(i)], dst.col(i) = cb[static_cast<std::size_t>(i)];
    const Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
    const Eigen::Vector3d moved = m.topLeftCorner<3, 3>() * x + m.topRightCorner<3, 1>();
    const Eigen::Vector3d still = t_rel * x;
    auto proj = [&](const Eigen::Vector3d& p) {
        return Eigen::Vector2d(cam.fx * p.x() / p.z() + cam.cx, cam.fy * p.y() / p.z() + cam.cy);
    };
    return (proj(moved) - proj(still)).norm();
}

label::FrameObject random_box(Rng& rng) {
    label::FrameObject o;
    o.length_m = rng.uniform(0.4, 6.0), o.width_m = rng.uniform(0.3, 2.5), o.height_m = rng.uniform(0.5, 3.5);
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(rng.uniform(-3.14, 3.14), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.5 * 3.14159265358979, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();  // object z -> camera -y (up), yaw about camera y
    o.camera_from_object = {r, Eigen::Vector3d(rng.uniform(-8, 8), rng.uniform(0.5, 2.0), rng.uniform(4, 60))};
    o.track_id = 0;
    o.in_image = true;
    return o;
}


}  // namespace

TEST_CASE("box_containment agrees with corner half-spaces and a sampled depth interval") {
    Rng rng(20261213);
    const label::LabelMarginConfig margin;
    const double bf = 387.57;
    int inside = 0, shell = 0, outside = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const label::FrameObject o = random_box(rng);
        const auto nominal = corners_camera(o, 0.0);
        for (int k = 0; k < 10; ++k) {
            // Points near the box: its centre plus an offset of up to 1.5 box sizes.
            const Eigen::Vector3d centre = o.camera_from_object * o.centre_object();
            const double size = std::max({o.length_m, o.width_m, o.height_m});
            const Eigen::Vector3d x =
                centre + Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 0.75 * size;
            if (x.z() < 1.0) continue;
            const double m = margin.depth_margin_m(x.z(), bf);
            const auto b = label::box_containment(o, x, m, margin.min_margin_m);
            const bool ref_inside = inside_half_spaces(nominal, x);
            const bool ref_margin = interval_meets(o, x, m, margin.min_margin_m);
            INFO("trial " << trial << " point " << x.transpose() << " margin " << m);
            CHECK(b.inside == ref_inside);
            CHECK(b.with_margin == ref_margin);
            inside += ref_inside, shell += ref_margin && !ref_inside, outside += !ref_margin;
        }
    }
    // The sample exercises all three cases.
    CHECK(inside > 100);
    CHECK(shell > 100);
    CHECK(outside > 100);
}

TEST_CASE("depth margin grows like the stereo depth error") {
    const label::LabelMarginConfig m;  // m0 0.15 m, k 2, sigma_d 0.5 px
    const double bf = 387.57;
    CHECK(m.depth_margin_m(2.0, bf) == Approx(0.15));
    CHECK(m.depth_margin_m(20.0, bf) == Approx(2.0 * 400.0 / bf * 0.5));
    CHECK(m.depth_margin_m(80.0, bf) == Approx(2.0 * 6400.0 / bf * 0.5));
    label::LabelMarginConfig bad;
    bad.sigma_disparity_px = -1;
    CHECK_THROWS_AS(bad.validate(), InvalidArgument);
}

TEST_CASE("label_correspondence: moving, parked, shell, background, motion_px") {
    StereoCamera cam;
    cam.fx = cam.fy = 720, cam.cx = 620, cam.cy = 187, cam.baseline_m = 0.54, cam.width_px = 1242, cam.height_px = 375;
    Eigen::Matrix3d r;  // object x -> camera z, y -> camera -x... any rotation: x fwd, y left, z up
    r << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    auto make = [&](int id, bool moving, Eigen::Vector3d bottom_centre) {
        label::FrameObject o;
        o.track_id = id;
        o.object_class = moving ? ObjectClass::Cyclist : ObjectClass::Car;
        o.length_m = 2, o.width_m = 1, o.height_m = 2;
        o.camera_from_object = {r, bottom_centre};
        o.camera_from_object_smoothed = o.camera_from_object;
        o.box_2d = label::project_box(cam, o.camera_from_object, o.corners_object());
        o.in_image = o.box_2d.is_valid();
        o.moving = moving;
        return o;
    };
    // Ego static; the mover advances 0.5 m along camera x between the frames.
    const RigidMotion ego = RigidMotion::identity();
    std::vector<label::FrameObject> prev{make(1, true, {0, 1, 10}), make(2, false, {3, 1, 10})};
    std::vector<label::FrameObject> cur{make(1, true, {0.5, 1, 10}), make(2, false, {3, 1, 10})};
    const label::LabelMarginConfig margin;
    auto corr = [&](Eigen::Vector3d x_prev, Eigen::Vector3d x_cur) {
        Correspondence c;
        const auto p = cam.project(x_prev), q = cam.project(x_cur);
        c.u1 = static_cast<float>(p.x()), c.v1 = static_cast<float>(p.y()), c.depth1_m = static_cast<float>(x_prev.z());
        c.u2 = static_cast<float>(q.x()), c.v2 = static_cast<float>(q.y());
        return c;
    };
    SECTION("inside the mover: dynamic, motion_px = fx * 0.5 / z") {
        const auto g = label::label_correspondence(cam, ego, prev, cur, corr({0, 0, 9.5}, {0.5, 0, 9.5}), margin);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == kDynamicClass);
        CHECK(g.track_id == 1);
        CHECK_FALSE(g.ambiguous);
        CHECK(g.motion_px == Approx(720 * 0.5 / 9.5).epsilon(1e-5));
    }
    SECTION("just in front of the mover, within the depth margin: dynamic and ambiguous") {
        const auto g = label::label_correspondence(cam, ego, prev, cur, corr({0, 0, 8.9}, {0.5, 0, 8.9}), margin);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == kDynamicClass);
        CHECK(g.ambiguous);
    }
    SECTION("far behind the mover: static background of its box") {
        const auto g = label::label_correspondence(cam, ego, prev, cur, corr({0.5, 0, 30}, {0.5, 0, 30}), margin);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == kStaticClass);
        CHECK_FALSE(g.in_object);
        CHECK(g.track_id == 1);
        CHECK(g.motion_px == 0.0);
    }
    SECTION("inside the parked car: static, in_object, motion 0") {
        const auto g = label::label_correspondence(cam, ego, prev, cur, corr({3, 0, 9.5}, {3, 0, 9.5}), margin);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == kStaticClass);
        CHECK(g.in_object);
        CHECK(g.track_id == 2);
        CHECK(g.motion_px == 0.0);
    }
    SECTION("no depth, outside every box, mover without a previous box") {
        auto c = corr({0, 0, 9.5}, {0.5, 0, 9.5});
        c.depth1_m = 0;
        CHECK(label::label_correspondence(cam, ego, prev, cur, c, margin).outcome == label::LabelOutcome::NoDepth);
        CHECK(label::label_correspondence(cam, ego, prev, cur, corr({-6, -3, 9.5}, {-6, -3, 9.5}), margin).outcome ==
              label::LabelOutcome::OutsideBoxes);
        const std::vector<label::FrameObject> none;
        CHECK(label::label_correspondence(cam, ego, none, cur, corr({0, 0, 9.5}, {0.5, 0, 9.5}), margin).outcome ==
              label::LabelOutcome::NoPreviousBox);
    }
}

namespace {

struct CsvCounts {
    std::size_t dynamic = 0, statics = 0, observable = 0;
};

CsvCounts count_csv(const LabelledDataset& ds) {
    CsvCounts c;
    const auto amb = ds.extra_numbers("ambiguous");
    const auto motion = ds.extra_numbers("motion_px");
    for (std::size_t i = 0; i < ds.size(); ++i) {
        if (ds.rows[i].label == kDynamicClass) {
            ++c.dynamic;
            c.observable += motion[i] >= 1.0 && amb[i] == 0.0;
        } else {
            ++c.statics;
        }
    }
    return c;
}

}  // namespace

TEST_CASE("label_in_detections: the detector's boxes decide the rows and their groups, the truth the labels") {
    auto box = [](int track, ObjectClass c, float x0, float y0, float x1, float y1) {
        return ObjectBox{c, track, 0.9f, BoundingBox{x0, y0, x1, y1}};
    };
    // a big box holding a small one, and an invalid box over everything
    const std::vector<ObjectBox> detections{box(7, ObjectClass::Car, 100, 100, 300, 200), box(8, ObjectClass::Pedestrian, 150, 120, 180, 190),
                                            box(9, ObjectClass::Truck, 0, 0, std::numeric_limits<float>::quiet_NaN(), 375)};
    Correspondence c;
    c.u1 = 120, c.v1 = 150, c.depth1_m = 12.0f;
    c.u2 = 121, c.v2 = 150;
    label::GeometricLabel dynamic;
    dynamic.outcome = label::LabelOutcome::Labelled, dynamic.label = kDynamicClass, dynamic.track_id = 3;
    dynamic.object_class = ObjectClass::Cyclist, dynamic.in_object = true, dynamic.ambiguous = true, dynamic.motion_px = 4.5;
    SECTION("in a detection: the truth's label, the detection's track and class") {
        const auto g = label::label_in_detections(dynamic, c, detections);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == kDynamicClass);
        CHECK(g.track_id == 7);
        CHECK(g.object_class == ObjectClass::Car);
        CHECK(g.in_object);
        CHECK(g.ambiguous);
        CHECK(g.motion_px == 4.5);
    }
    SECTION("inside two detections: the smaller one, as the depth filter assigns it") {
        c.u2 = 160;
        CHECK(label::label_in_detections(dynamic, c, detections).track_id == 8);
        CHECK(box_at(c.u2, c.v2, detections) == 1);
    }
    SECTION("in no detection (a missed object, or outside a jittered box): no row, whatever the truth") {
        c.u2 = 400;
        CHECK(label::label_in_detections(dynamic, c, detections).outcome == label::LabelOutcome::OutsideBoxes);
        CHECK(box_at(c.u2, c.v2, detections) == -1);  // the invalid box holds nothing
    }
    SECTION("in a detection but in no true box (a false positive): a static background row") {
        const label::GeometricLabel outside;  // OutsideBoxes
        const auto g = label::label_in_detections(outside, c, detections);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == kStaticClass);
        CHECK(g.track_id == 7);
        CHECK_FALSE(g.in_object);
        CHECK_FALSE(g.ambiguous);
        CHECK(g.motion_px == 0);
        c.depth1_m = 0.0f;  // no stereo depth: skipped as the truth's labeller skips it
        CHECK(label::label_in_detections(outside, c, detections).outcome == label::LabelOutcome::NoDepth);
    }
    SECTION("the truth's skips pass through") {
        label::GeometricLabel undecided;
        undecided.outcome = label::LabelOutcome::NoPreviousBox;
        CHECK(label::label_in_detections(undecided, c, detections).outcome == label::LabelOutcome::NoPreviousBox);
    }
}

TEST_CASE("committed K = 1 CSV meets the count targets and has no duplicate point", "[slow]") {
    INFO("committed dataset missing: " << kCsvK1.string());
    REQUIRE(fs::is_regular_file(kCsvK1));
    const LabelledDataset ds = read_labelled_csv(kCsvK1);
    const CsvCounts c = count_csv(ds);
    INFO("dynamic " << c.dynamic << " static " << c.statics << " observable " << c.observable);
    CHECK(c.dynamic >= 4000);
    CHECK(c.statics >= 4000);
    CHECK(c.observable >= 1200);
    std::map<std::tuple<int, float, float>, int> seen;
    for (const auto& r : ds.rows) {
        CHECK(r.id2 - r.id1 == 1);
        CHECK(++seen[{r.id2, r.u2, r.v2}] == 1);
    }
    for (const char* col : {"track", "object", "ambiguous", "motion_px", "in_object"}) CHECK(ds.extra_index(col));
}

TEST_CASE("committed K = 5 CSV: gap 5, the tram's motion becomes visible", "[slow]") {
    INFO("committed dataset missing: " << kCsvK5.string());
    REQUIRE(fs::is_regular_file(kCsvK5));
    const LabelledDataset ds = read_labelled_csv(kCsvK5);
    const auto motion = ds.extra_numbers("motion_px");
    const auto object = *ds.extra_index("object");
    std::vector<double> tram;
    for (std::size_t i = 0; i < ds.size(); ++i) {
        CHECK(ds.rows[i].id2 - ds.rows[i].id1 == 5);
        if (ds.extra(i, object) == "Tram" && ds.rows[i].label == kDynamicClass) tram.push_back(motion[i]);
    }
    REQUIRE(tram.size() > 100);
    std::sort(tram.begin(), tram.end());
    CHECK(tram[tram.size() / 2] > 1.0);
}

TEST_CASE("a sample of the committed K = 1 labels re-derived from the 3-D boxes", "[slow]") {
    require_drive();
    INFO("committed dataset missing: " << kCsvK1.string());
    REQUIRE(fs::is_regular_file(kCsvK1));
    const auto drive = kitti::load_raw_drive(kDateDir, kDrive);
    const auto objects = label::load_drive_objects(drive);
    const LabelledDataset ds = read_labelled_csv(kCsvK1);
    const auto track = ds.extra_numbers("track");
    const auto amb = ds.extra_numbers("ambiguous");
    const auto motion = ds.extra_numbers("motion_px");
    const auto in_object = ds.extra_numbers("in_object");
    const label::LabelMarginConfig margin;  // the committed files use the defaults (data/README.md)
    const StereoCamera& cam = drive.camera();
    std::size_t checked = 0, dynamic_checked = 0, ambiguous_checked = 0, parked_checked = 0;
    for (std::size_t i = 0; i < ds.size(); i += 23) {
        const auto& r = ds.rows[i];
        const Eigen::Vector3d x((r.u1 - cam.cx) / cam.fx * r.z1, (r.v1 - cam.cy) / cam.fy * r.z1, r.z1);
        const double m = std::max(margin.min_margin_m, margin.sigma_count * margin.sigma_disparity_px * x.z() * x.z() / cam.bf());
        // Candidates: every object whose projected corners' rectangle holds (u2, v2) at id2.
        int moving_in = -1, parked_in = -1, moving_shell = -1, any = 0;
        bool skip = false;
        double d_in = 1e30, d_shell = 1e30;
        for (const auto& o : objects.by_frame[static_cast<std::size_t>(r.id2)]) {
            const auto c = corners_camera(o, 0.0);
            double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
            for (const auto& p : c) {
                if (p.z() < 0.1) skip = true;
                x0 = std::min(x0, cam.fx * p.x() / p.z() + cam.cx), x1 = std::max(x1, cam.fx * p.x() / p.z() + cam.cx);
                y0 = std::min(y0, cam.fy * p.y() / p.z() + cam.cy), y1 = std::max(y1, cam.fy * p.y() / p.z() + cam.cy);
            }
            x0 = std::max(x0, 0.0), y0 = std::max(y0, 0.0), x1 = std::min(x1, 1241.0), y1 = std::min(y1, 374.0);
            if (!(r.u2 >= x0 && r.u2 <= x1 && r.v2 >= y0 && r.v2 <= y1)) continue;
            ++any;
            const auto* prev = objects.find(static_cast<std::size_t>(r.id1), o.track_id);
            if (!prev) {  // a mover without a box at t-K makes the point undecidable: no row
                CHECK_FALSE(o.moving);
                continue;
            }
            const bool in = inside_half_spaces(corners_camera(*prev, 0.0), x);
            const double dist = (prev->camera_from_object * prev->centre_object() - x).norm();
            if (o.moving && in && dist < d_in) moving_in = o.track_id, d_in = dist;
            if (!o.moving && in && parked_in < 0) parked_in = o.track_id;
            if (o.moving && !in && dist < d_shell && interval_meets(*prev, x, m, margin.min_margin_m))
                moving_shell = o.track_id, d_shell = dist;
        }
        if (skip) continue;  // a box reaching behind the camera: the loader clips, this check does not
        REQUIRE(any > 0);
        INFO("row " << i << " (line " << ds.source_lines[i] << ")");
        ++checked;
        if (moving_in >= 0 || (parked_in < 0 && moving_shell >= 0)) {
            const int id = moving_in >= 0 ? moving_in : moving_shell;
            CHECK(r.label == kDynamicClass);
            CHECK(track[i] == id);
            CHECK(amb[i] == (moving_in >= 0 ? 0.0 : 1.0));
            CHECK(in_object[i] == 1.0);
            const auto* a = objects.find(static_cast<std::size_t>(r.id1), id);
            const auto* b = objects.find(static_cast<std::size_t>(r.id2), id);
            const double ref = motion_px_from_corners(cam, drive.relative_motion(static_cast<std::size_t>(r.id1),
                                                                                 static_cast<std::size_t>(r.id2)),
                                                      *a, *b, x);
            CHECK(motion[i] == Approx(ref).margin(2e-3));
            ++dynamic_checked;
            ambiguous_checked += moving_in < 0;
        } else if (parked_in >= 0) {
            CHECK(r.label == kStaticClass);
            CHECK(track[i] == parked_in);
            CHECK(in_object[i] == 1.0);
            CHECK(motion[i] == 0.0);
            ++parked_checked;
        } else {
            CHECK(r.label == kStaticClass);
            CHECK(in_object[i] == 0.0);
            CHECK(amb[i] == 0.0);
        }
    }
    INFO("checked " << checked << " dynamic " << dynamic_checked << " ambiguous " << ambiguous_checked << " parked "
                    << parked_checked);
    CHECK(checked > 300);
    CHECK(dynamic_checked > 100);
    CHECK(ambiguous_checked > 5);
    CHECK(parked_checked > 10);
}

TEST_CASE("build_labelled_dataset end to end on the first 8 frames of the shared drive", "[slow]") {
    require_drive();
    auto drive = kitti::load_raw_drive(kDateDir, kDrive);
    auto objects = label::load_drive_objects(drive);
    for (auto* v : {&drive.left_images, &drive.right_images}) v->resize(8);
    drive.times_s.resize(8), drive.oxts.resize(8), drive.poses.resize(8), objects.by_frame.resize(8);
    label::LabelBuildConfig config;
    config.gap = 2;
    const auto result = label::build_labelled_dataset(drive, objects, config);
    const auto& s = result.summary;
    CHECK(s.frame_pairs == 6);
    REQUIRE(s.rows == result.dataset.size());
    CHECK(s.rows > 50);
    CHECK(s.rows == s.dynamic + s.statics);
    CHECK(s.statics == s.background + s.static_object);
    CHECK(s.correspondences ==
          s.rows + s.outside_boxes + s.no_depth + s.no_previous_box + s.behind_camera + s.duplicate_matches);
    // Every row agrees with label_correspondence on its own values, and is in a box of frame id2.
    const auto track = result.dataset.extra_numbers("track");
    const auto motion = result.dataset.extra_numbers("motion_px");
    for (std::size_t i = 0; i < result.dataset.size(); ++i) {
        const auto& r = result.dataset.rows[i];
        CHECK(r.id2 - r.id1 == 2);
        Correspondence c;
        c.u1 = r.u1, c.v1 = r.v1, c.depth1_m = r.z1, c.u2 = r.u2, c.v2 = r.v2;
        const auto g = label::label_correspondence(
            drive.camera(), drive.relative_motion(static_cast<std::size_t>(r.id1), static_cast<std::size_t>(r.id2)),
            objects.by_frame[static_cast<std::size_t>(r.id1)], objects.by_frame[static_cast<std::size_t>(r.id2)], c,
            config.margin);
        REQUIRE(g.outcome == label::LabelOutcome::Labelled);
        CHECK(g.label == r.label);
        CHECK(g.track_id == track[i]);
        CHECK(g.motion_px == Approx(motion[i]).margin(1e-4));
        CHECK(r.z1 > 0);
    }
    // The written CSV reads back with the same rows.
    std::ostringstream out;
    write_labelled_csv(out, result.dataset);
    std::istringstream in(out.str());
    const auto back = parse_labelled_csv(in, "memory");
    CHECK(back.size() == result.dataset.size());
    CHECK(back.extra_columns == result.dataset.extra_columns);
}

TEST_CASE("mlpslam label names a missing date folder and exits with status 2") {
    std::ostringstream out, err;
    const int status = cli::run({"mlpslam", "label", "--kitti-raw", "/nonexistent/kitti_date", "--drive", "0001", "--out",
                                 (fs::temp_directory_path() / "mlpslam_label_never.csv").string()},
                                out, err);
    CHECK(status == cli::kExitBadInput);
    CHECK(err.str().find("/nonexistent/kitti_date") != std::string::npos);
    CHECK_FALSE(fs::exists(fs::temp_directory_path() / "mlpslam_label_never.csv"));
}

TEST_CASE("smooth_world_track: a straight track stays, jitter shrinks, short tracks pass through") {
    std::vector<RigidMotion> line, noisy;
    std::vector<double> times;
    Rng rng(11);
    for (int k = 0; k < 30; ++k) {
        const double t = 0.1 * k;
        times.push_back(t);
        RigidMotion m;
        m.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        m.translation = Eigen::Vector3d(5.0 + 9.0 * t, 2.0 - 1.0 * t, 0.5);
        line.push_back(m);
        RigidMotion j = m;
        j.translation += Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()) * 0.2;
        j.rotation = Eigen::AngleAxisd(0.3 + 0.02 * rng.normal(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
        noisy.push_back(j);
    }
    const auto same = label::smooth_world_track(line, times, 5);
    for (std::size_t k = 0; k < line.size(); ++k) {
        CHECK((same[k].translation - line[k].translation).norm() < 1e-9);
        CHECK((same[k].rotation - line[k].rotation).norm() < 1e-9);
    }
    const auto smooth = label::smooth_world_track(noisy, times, 5);
    double raw_err = 0, smooth_err = 0;
    for (std::size_t k = 0; k < line.size(); ++k) {
        raw_err += (noisy[k].translation - line[k].translation).squaredNorm();
        smooth_err += (smooth[k].translation - line[k].translation).squaredNorm();
        CHECK(smooth[k].is_valid(1e-9));
    }
    CHECK(smooth_err < 0.4 * raw_err);
    const auto one = label::smooth_world_track(std::span<const RigidMotion>(noisy.data(), 1), std::span<const double>(times.data(), 1), 5);
    CHECK((one[0].translation - noisy[0].translation).norm() == 0.0);
}
