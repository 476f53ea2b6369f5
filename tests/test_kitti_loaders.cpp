// KITTI loaders: odometry layout on a fixture written here, the raw layout on the shared drive
// (poses against the independent reference file, tracks and their motion), malformed files.

#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/label/tracklet_objects.hpp>
#include <mlpslam/opencv/image.hpp>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace mlpslam;
using namespace mlpslam::test;

namespace {

/// A fresh, empty temporary folder removed at the end of the test.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        path = fs::temp_directory_path() / ("mlpslam_test_" + tag + "_" + std::to_string(::getpid()));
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
    std::ofstream(p) << text;
}

/// Copies the calibration files of the shared date folder into `dst` (so one can be broken).
void copy_calibration(const fs::path& dst) {
    fs::create_directories(dst);
    for (const char* f : {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"})
        fs::copy_file(kDateDir / f, dst / f, fs::copy_options::overwrite_existing);
}

/// Expects a DataError whose message contains `file_part`.
template <class Fn>
void require_data_error_naming(Fn&& fn, const std::string& file_part) {
    try {
        fn();
        FAIL("expected a DataError naming " << file_part);
    } catch (const DataError& e) {
        INFO(e.what());
        REQUIRE(std::string(e.what()).find(file_part) != std::string::npos);
    }
}

}  // namespace

TEST_CASE("odometry layout loads a fixture: camera, times, poses, images") {
    TempDir tmp("odom");
    const fs::path seq = tmp.path / "sequences" / "my_seq_7";
    for (int i = 0; i < 3; ++i)
        for (const char* cam : {"image_0", "image_1"}) {
            fs::create_directories(seq / cam);
            // 80x64: the image readers accept sides of limits::kMinImageSidePx = 64 px and more
            cv::Mat img(64, 80, CV_8UC1, cv::Scalar(10 * i + (cam[6] == '1' ? 5 : 0)));
            char name[16];
            std::snprintf(name, sizeof name, "%06d.png", i);
            REQUIRE(cv::imwrite((seq / cam / name).string(), img));
        }
    write_text(seq / "calib.txt",
               "P0: 700 0 15 0 0 700 10 0 0 0 1 0\nP1: 700 0 15 -378 0 700 10 0 0 0 1 0\n"
               "P2: 700 0 15 40 0 700 10 0 0 0 1 0\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
    write_text(seq / "times.txt", "0.000000e+00\n1.036170e-01\n2.072340e-01\n");
    write_text(tmp.path / "poses" / "my_seq_7.txt",
               "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.1 0 1 0 0 0 0 1 1\n1 0 0 0.2 0 1 0 0 0 0 1 2\n");

    const auto s = kitti::load_odometry_sequence(tmp.path, "my_seq_7");
    REQUIRE(s.size() == 3);
    REQUIRE(s.has_poses());
    CHECK(s.camera.fx == Approx(700));
    CHECK(s.camera.cx == Approx(15));
    CHECK(s.camera.baseline_m == Approx(0.54));
    CHECK(s.camera.width_px == 80);
    CHECK(s.camera.height_px == 64);
    CHECK(s.times_s[2] == Approx(0.207234));
    CHECK(s.poses[2].translation.z() == Approx(2.0));
    const auto rel = s.relative_motion(0, 2);  // camera 0 point seen from camera 2: z decreases by 2
    CHECK((rel * Eigen::Vector3d(0, 0, 5)).z() == Approx(3.0));
    const auto images = opencv::read_stereo_pair(s.image_files(2));
    CHECK(images.left.at<std::uint8_t>(3, 4) == 20);
    CHECK(images.right.at<std::uint8_t>(3, 4) == 25);

    SECTION("without a pose file the sequence has no poses") {
        fs::remove(tmp.path / "poses" / "my_seq_7.txt");
        CHECK_FALSE(kitti::load_odometry_sequence(tmp.path, "my_seq_7").has_poses());
    }
    SECTION("a pose line with 11 numbers names the file and line") {
        write_text(tmp.path / "poses" / "my_seq_7.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0.1 0 1 0 0 0 0 1\n");
        require_data_error_naming([&] { (void)kitti::load_odometry_sequence(tmp.path, "my_seq_7"); }, "my_seq_7.txt:2");
    }
    SECTION("a calib.txt without P1 names the file") {
        write_text(seq / "calib.txt", "P0: 700 0 15 0 0 700 10 0 0 0 1 0\n");
        require_data_error_naming([&] { (void)kitti::load_odometry_sequence(tmp.path, "my_seq_7"); }, "calib.txt");
    }
    SECTION("a missing right image names it") {
        fs::remove(seq / "image_1" / "000001.png");
        require_data_error_naming([&] { (void)kitti::load_odometry_sequence(tmp.path, "my_seq_7"); }, "000001.png");
    }
    SECTION("a malformed time names the file and line") {
        write_text(seq / "times.txt", "0\nabc\n0.2\n");
        require_data_error_naming([&] { (void)kitti::load_odometry_sequence(tmp.path, "my_seq_7"); }, "times.txt:2");
    }
}

TEST_CASE("raw drive: 108 frames, poses equal the independent reference, path about 107 m", "[slow]") {
    require_drive();
    const auto d = kitti::load_raw_drive(kDateDir, kDrive);
    REQUIRE(d.size() == 108);
    CHECK(d.camera().width_px == 1242);
    CHECK(d.camera().height_px == 375);
    CHECK(d.camera().baseline_m == Approx(0.5372).epsilon(1e-3));
    CHECK(d.times_s.back() == Approx(11.04).margin(0.1));
    INFO("reference file missing: " << kReferencePoses.string());
    REQUIRE(fs::is_regular_file(kReferencePoses));
    const auto ref = kitti::read_kitti_poses(kReferencePoses);
    REQUIRE(ref.size() == d.size());
    double max_t = 0, max_r = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        max_t = std::max(max_t, (ref[i].translation - d.poses[i].translation).norm());
        max_r = std::max(max_r, (ref[i].rotation - d.poses[i].rotation).cwiseAbs().maxCoeff());
    }
    INFO("max translation difference " << max_t << " m, max rotation entry difference " << max_r);
    CHECK(max_t < 2e-6);
    CHECK(max_r < 1e-7);
    CHECK(d.poses[0].translation.norm() < 1e-12);
    CHECK(d.path_length_m() == Approx(107).margin(2.0));
    // The car drives forward: the rectified camera's z axis.
    CHECK(d.poses.back().translation.z() > 100.0);
}

TEST_CASE("raw drive: the ground truth resampled at the image times removes the OXTS packet-timing error", "[slow]") {
    require_drive();
    const auto d = kitti::load_raw_drive(kDateDir, kDrive);
    REQUIRE(d.oxts_times_s.size() == d.size());
    REQUIRE(d.poses_at_image_times.size() == d.size());
    // The packets are up to 5 ms off the images (about 3.4 ms before the first image here).
    double max_offset = 0;
    for (std::size_t i = 0; i < d.size(); ++i) max_offset = std::max(max_offset, std::abs(d.oxts_times_s[i] - d.times_s[i]));
    CHECK(max_offset > 1e-3);
    CHECK(max_offset < 6e-3);
    // At about 12 m/s that is centimetres of position; the resampled steps follow the image
    // clock, so consecutive steps differ far less than the packet-time steps do.
    double sum2 = 0, jitter_packet = 0, jitter_image = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
        sum2 += (d.poses_at_image_times[i].translation - d.poses[i].translation).squaredNorm();
    const double rms = std::sqrt(sum2 / static_cast<double>(d.size()));
    CHECK(rms > 0.01);
    CHECK(rms < 0.06);
    auto step = [](const std::vector<RigidMotion>& p, std::size_t i) { return (p[i + 1].translation - p[i].translation).norm(); };
    for (std::size_t i = 0; i + 2 < d.size(); ++i) {
        jitter_packet += std::abs(step(d.poses, i + 1) - step(d.poses, i));
        jitter_image += std::abs(step(d.poses_at_image_times, i + 1) - step(d.poses_at_image_times, i));
    }
    INFO("mean step change: packet times " << jitter_packet / 105 << " m, image times " << jitter_image / 105 << " m");
    CHECK(jitter_image < 0.3 * jitter_packet);
}

TEST_CASE("raw drive tracklets: 15 tracks, the tram and both cyclists move, the 12 cars are parked", "[slow]") {
    require_drive();
    const auto d = kitti::load_raw_drive(kDateDir, kDrive);
    const auto objects = label::load_drive_objects(d);
    REQUIRE(objects.tracks.size() == 15);
    std::map<ObjectClass, int> count, moving;
    for (const auto& t : objects.tracks) {
        ++count[t.object_class];
        moving[t.object_class] += t.moving;
        INFO("track " << t.track_id << " " << to_string(t.object_class) << " median " << t.median_speed_mps << " m/s");
        if (t.object_class == ObjectClass::Car) CHECK(t.median_speed_mps < 1.0);
        if (t.object_class == ObjectClass::Tram) CHECK(t.median_speed_mps == Approx(9.0).margin(1.5));
        if (t.object_class == ObjectClass::Cyclist) CHECK(t.median_speed_mps == Approx(5.0).margin(1.5));
    }
    CHECK(count[ObjectClass::Car] == 12);
    CHECK(count[ObjectClass::Tram] == 1);
    CHECK(count[ObjectClass::Cyclist] == 2);
    CHECK(moving[ObjectClass::Car] == 0);
    CHECK(moving[ObjectClass::Tram] == 1);
    CHECK(moving[ObjectClass::Cyclist] == 2);
    // 2-D boxes: inside the image, in front of the camera.
    std::size_t boxes = 0;
    for (const auto& frame : objects.by_frame)
        for (const auto& o : frame) {
            if (!o.in_image) continue;
            ++boxes;
            CHECK(o.box_2d.x_min >= 0);
            CHECK(o.box_2d.x_max <= 1241);
            CHECK(o.box_2d.y_max <= 374);
            CHECK((o.camera_from_object * o.centre_object()).z() > 0);
        }
    CHECK(boxes > 300);
    SECTION("the threshold is settable") {
        const auto strict = label::load_drive_objects(d, 20.0);
        for (const auto& t : strict.tracks) CHECK_FALSE(t.moving);
    }
}

TEST_CASE("projected box corners agree with a hand-computed box") {
    StereoCamera cam;
    cam.fx = cam.fy = 500, cam.cx = 320, cam.cy = 240, cam.baseline_m = 0.5, cam.width_px = 640, cam.height_px = 480;
    label::FrameObject o;
    o.length_m = 2, o.width_m = 1, o.height_m = 1;
    // Object axes: x -> camera z (depth), y -> camera x, z -> camera -y; bottom centre at (0, 1, 10).
    Eigen::Matrix3d r;
    r << 0, 1, 0, 0, 0, -1, 1, 0, 0;
    o.camera_from_object = {r, Eigen::Vector3d(0, 1, 10)};
    const auto b = label::project_box(cam, o.camera_from_object, o.corners_object());
    // Nearest face at z = 9: x in [-0.5, 0.5], y in [0, 1].
    CHECK(b.x_min == Approx(320 - 500 * 0.5 / 9));
    CHECK(b.x_max == Approx(320 + 500 * 0.5 / 9));
    CHECK(b.y_min == Approx(240));
    CHECK(b.y_max == Approx(240 + 500 * 1.0 / 9));
    // Wholly behind the camera: invalid.
    o.camera_from_object.translation = {0, 1, -10};
    CHECK_FALSE(label::project_box(cam, o.camera_from_object, o.corners_object()).is_valid());
}

TEST_CASE("malformed raw files give DataError naming the file") {
    require_drive();
    TempDir tmp("raw");
    const fs::path date = tmp.path / "2011_09_26";
    copy_calibration(date);
    const fs::path drive = date / kDrive;
    // A 3-frame copy of the shared drive.
    for (const char* cam : {"image_00", "image_01"}) {
        fs::create_directories(drive / cam / "data");
        for (int i = 0; i < 3; ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "%010d.png", i);
            fs::copy_file(kDateDir / kDrive / cam / "data" / name, drive / cam / "data" / name);
        }
    }
    fs::create_directories(drive / "oxts" / "data");
    for (int i = 0; i < 3; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%010d.txt", i);
        fs::copy_file(kDateDir / kDrive / "oxts" / "data" / name, drive / "oxts" / "data" / name);
    }
    {
        std::ifstream in(kDateDir / kDrive / "image_00" / "timestamps.txt");
        std::string l1, l2, l3;
        std::getline(in, l1), std::getline(in, l2), std::getline(in, l3);
        write_text(drive / "image_00" / "timestamps.txt", l1 + "\n" + l2 + "\n" + l3 + "\n");
    }
    fs::copy_file(kDateDir / kDrive / "tracklet_labels.xml", drive / "tracklet_labels.xml");
    const auto d = kitti::load_raw_drive(date, "0001");  // the bare drive number is found too
    REQUIRE(d.size() == 3);

    SECTION("oxts packet with 29 values") {
        write_text(drive / "oxts" / "data" / "0000000001.txt", "49.0 8.4 116 0 0 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23\n");
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "0000000001.txt:1");
    }
    SECTION("oxts packet with a word") {
        write_text(drive / "oxts" / "data" / "0000000002.txt", "49.0 8.4 116 0 0 zero 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24\n");
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "0000000002.txt:1");
    }
    SECTION("missing oxts packet") {
        fs::remove(drive / "oxts" / "data" / "0000000002.txt");
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "oxts");
    }
    SECTION("calib_cam_to_cam.txt without P_rect_01") {
        std::ifstream in(kDateDir / "calib_cam_to_cam.txt");
        std::string text, line;
        while (std::getline(in, line))
            if (line.rfind("P_rect_01", 0) != 0) text += line + "\n";
        write_text(date / "calib_cam_to_cam.txt", text);
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "calib_cam_to_cam.txt");
    }
    SECTION("calib_velo_to_cam.txt with a short R names the line") {
        write_text(date / "calib_velo_to_cam.txt", "calib_time: x\nR: 1 0 0 0 1 0 0 0\nT: 0 0 0\n");
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "calib_velo_to_cam.txt:2");
    }
    SECTION("missing calib_imu_to_velo.txt") {
        fs::remove(date / "calib_imu_to_velo.txt");
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "calib_imu_to_velo.txt");
    }
    SECTION("malformed timestamp names the line") {
        write_text(drive / "image_00" / "timestamps.txt", "2011-09-26 13:02:25.9\n2011-09-26 13:xx:26.0\n2011-09-26 13:02:26.1\n");
        require_data_error_naming([&] { (void)kitti::load_raw_drive(date, kDrive); }, "timestamps.txt:2");
    }
    SECTION("tracklets: truncated XML") {
        write_text(drive / "tracklet_labels.xml", "<?xml version=\"1.0\"?><boost_serialization><tracklets><count>1</count><item>");
        require_data_error_naming([&] { (void)label::load_drive_objects(d); }, "tracklet_labels.xml");
    }
    SECTION("tracklets: a pose without tz") {
        write_text(drive / "tracklet_labels.xml",
                   "<boost_serialization><tracklets><count>1</count><item><objectType>Car</objectType><h>1</h><w>1</w>"
                   "<l>1</l><first_frame>0</first_frame><poses><count>1</count><item><tx>1</tx><ty>1</ty><rx>0</rx>"
                   "<ry>0</ry><rz>0</rz><state>1</state><occlusion>0</occlusion><truncation>0</truncation></item>"
                   "</poses></item></tracklets></boost_serialization>");
        require_data_error_naming([&] { (void)label::load_drive_objects(d); }, "tracklet_labels.xml");
    }
    SECTION("tracklets: an unknown class") {
        write_text(drive / "tracklet_labels.xml",
                   "<boost_serialization><tracklets><count>1</count><item><objectType>Spaceship</objectType><h>1</h>"
                   "<w>1</w><l>1</l><first_frame>0</first_frame><poses><count>0</count></poses></item></tracklets>"
                   "</boost_serialization>");
        require_data_error_naming([&] { (void)label::load_drive_objects(d); }, "tracklet_labels.xml");
    }
    SECTION("tracklets: a track past the last frame") {
        // The shared file's tracks reach frame 107; this drive has 3 frames.
        require_data_error_naming([&] { (void)label::load_drive_objects(d); }, "tracklet_labels.xml");
    }
    SECTION("missing tracklet file") {
        fs::remove(drive / "tracklet_labels.xml");
        require_data_error_naming([&] { (void)label::load_drive_objects(d); }, "tracklet_labels.xml");
    }
}
