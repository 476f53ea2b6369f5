// Stereo ORB frontend: synthetic stereo pairs with known disparity and known image shift, and the
// first frame of the shared KITTI raw drive.

#include <catch2/catch.hpp>

#include "shared_data.hpp"

#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/statistics.hpp>

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using mlpslam::opencv::OrbFrontendConfig;
using mlpslam::opencv::StereoFrame;
using mlpslam::opencv::StereoOrbFrontend;

namespace {

/// A textured canvas: many random filled rectangles and discs, lightly blurred.
cv::Mat textured_canvas(int width, int height, std::uint64_t seed) {
    mlpslam::Rng rng(seed);
    cv::Mat c(height, width, CV_8UC1, cv::Scalar(128));
    const int shapes = width * height / 300;
    for (int i = 0; i < shapes; ++i) {
        const int x = static_cast<int>(rng.uniform_index(static_cast<std::uint64_t>(width)));
        const int y = static_cast<int>(rng.uniform_index(static_cast<std::uint64_t>(height)));
        const int r = 2 + static_cast<int>(rng.uniform_index(10));
        const cv::Scalar gray(static_cast<double>(rng.uniform_index(256)));
        if (rng.uniform() < 0.5)
            cv::rectangle(c, cv::Rect(x, y, r + 2, r), gray, cv::FILLED);
        else
            cv::circle(c, cv::Point(x, y), r, gray, cv::FILLED);
    }
    cv::GaussianBlur(c, c, cv::Size(0, 0), 0.8);
    return c;
}

/// The image `src` moved by (dx, dy) pixels: dst(x, y) = src(x + dx, y + dy), bilinear.
cv::Mat sample_shifted(const cv::Mat& src, double dx, double dy, cv::Size size) {
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
    cv::Mat dst;
    cv::warpAffine(src, dst, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT_101);
    return dst;
}

mlpslam::StereoCamera synthetic_camera(int width, int height) {
    mlpslam::StereoCamera cam;
    cam.fx = cam.fy = 700.0;
    cam.cx = width / 2.0;
    cam.cy = height / 2.0;
    cam.baseline_m = 0.5;
    cam.width_px = width;
    cam.height_px = height;
    return cam;
}

double median(std::vector<double> v) {
    REQUIRE_FALSE(v.empty());
    return mlpslam::upper_median_in_place(std::span<double>(v));
}

}  // namespace

TEST_CASE("quadtree distribution keeps the strongest point per node and respects the target", "[frontend]") {
    std::vector<cv::KeyPoint> kps;
    // 400 points clustered in one corner plus 40 spread points.
    mlpslam::Rng rng(3);
    for (int i = 0; i < 400; ++i)
        kps.emplace_back(cv::Point2f(static_cast<float>(rng.uniform(0, 20)), static_cast<float>(rng.uniform(0, 20))), 7.0f,
                         -1.0f, static_cast<float>(rng.uniform(0, 10)));
    for (int i = 0; i < 40; ++i)
        kps.emplace_back(cv::Point2f(static_cast<float>(rng.uniform(20, 400)), static_cast<float>(rng.uniform(20, 100))), 7.0f,
                         -1.0f, 1.0f);
    mlpslam::opencv::detail::distribute_quadtree(kps, 60, 0, 0, 400, 100);
    REQUIRE(kps.size() <= 60);
    REQUIRE(kps.size() >= 55);
    int spread = 0;
    for (const auto& k : kps) spread += k.pt.x >= 20 || k.pt.y >= 20;
    CHECK(spread >= 30);  // the weak spread points survive against the strong cluster
    const auto per_level = mlpslam::opencv::detail::features_per_level(2000, 8, 1.2f);
    int sum = 0;
    for (int n : per_level) sum += n;
    CHECK(sum == 2000);
    CHECK(per_level[0] == Approx(2000 * (1 - 1 / 1.2) / (1 - std::pow(1 / 1.2, 8))).margin(1));
}

TEST_CASE("stereo depth on a synthetic pair with a known sub-pixel disparity", "[frontend]") {
    const int w = 640, h = 400;
    const double disparity_px = 12.4;
    const cv::Mat canvas = textured_canvas(w + 40, h, 11);
    const cv::Mat left = canvas(cv::Rect(0, 0, w, h)).clone();
    const cv::Mat right = sample_shifted(canvas, disparity_px, 0, cv::Size(w, h));
    const auto cam = synthetic_camera(w, h);
    StereoOrbFrontend frontend(cam);
    const StereoFrame f = frontend.process(left, right);
    REQUIRE(f.keypoints.size() >= 1500);
    REQUIRE(f.keypoints.size() <= 2000);
    REQUIRE(f.descriptors.rows == static_cast<int>(f.keypoints.size()));
    REQUIRE(f.descriptors.cols == 32);
    REQUIRE(f.right_u.size() == f.keypoints.size());
    REQUIRE(f.depth_m.size() == f.keypoints.size());
    std::vector<double> disparity_error, depth_error;
    std::size_t within_1px = 0, within_half_level_px = 0;
    const double true_depth_m = cam.bf() / disparity_px;
    for (std::size_t i = 0; i < f.size(); ++i) {
        if (!(f.depth_m[i] > 0)) {
            CHECK(std::isnan(f.right_u[i]));
            continue;
        }
        const double d = f.keypoints[i].pt.x - f.right_u[i];
        CHECK(f.depth_m[i] == Approx(cam.bf() / d).epsilon(1e-5));
        const double e = std::abs(d - disparity_px);
        disparity_error.push_back(e);
        depth_error.push_back(std::abs(f.depth_m[i] - true_depth_m) / true_depth_m);
        within_1px += e < 1.0;
        // SAD and the parabola work at the keypoint's level: half a pixel there.
        within_half_level_px += e < 0.5 * std::pow(1.2, f.keypoints[i].octave);
    }
    INFO("stereo matches " << disparity_error.size() << " of " << f.size() << ", median disparity error "
                           << median(disparity_error) << " px");
    CHECK(disparity_error.size() >= f.size() * 55 / 100);
    CHECK(median(disparity_error) < 0.5);
    CHECK(median(depth_error) < 0.04);
    CHECK(within_1px >= disparity_error.size() * 95 / 100);
    CHECK(within_half_level_px >= disparity_error.size() * 85 / 100);
    const auto& t = frontend.last_timings();
    CHECK(t.extraction_ms > 0);
    CHECK(t.stereo_ms > 0);
}

TEST_CASE("keypoints spread over the image and over the pyramid levels", "[frontend]") {
    const int w = 640, h = 400;
    const cv::Mat canvas = textured_canvas(w, h, 5);
    // Strong corners only in the left quarter, weak texture elsewhere: cv::ORB's global response
    // ranking would put nearly every feature there.
    cv::Mat img = canvas.clone();
    cv::Mat weak;
    canvas.convertTo(weak, CV_8U, 0.15, 110);
    weak(cv::Rect(w / 4, 0, w - w / 4, h)).copyTo(img(cv::Rect(w / 4, 0, w - w / 4, h)));
    StereoOrbFrontend frontend(synthetic_camera(w, h));
    const StereoFrame f = frontend.process(img, img);
    constexpr int gx = 8, gy = 5;
    std::array<int, gx * gy> cells{};
    std::array<int, 8> levels{};
    for (const auto& k : f.keypoints) {
        const int cx = std::min(gx - 1, static_cast<int>(k.pt.x * gx / w));
        const int cy = std::min(gy - 1, static_cast<int>(k.pt.y * gy / h));
        ++cells[static_cast<std::size_t>(cy * gx + cx)];
        REQUIRE(k.octave >= 0);
        REQUIRE(k.octave < 8);
        ++levels[static_cast<std::size_t>(k.octave)];
    }
    int occupied = 0, right_part = 0;
    for (int c = 0; c < gx * gy; ++c) {
        occupied += cells[static_cast<std::size_t>(c)] > 0;
        if (c % gx >= gx / 4) right_part += cells[static_cast<std::size_t>(c)];
    }
    CHECK(occupied >= gx * gy * 9 / 10);
    // The weak 3/4 of the image keeps a fair share; cv::ORB's global response ranking does not.
    CHECK(right_part >= static_cast<int>(f.size()) * 4 / 10);
    std::vector<cv::KeyPoint> plain;
    cv::ORB::create(2000)->detect(img, plain);
    int plain_right = 0;
    for (const auto& k : plain) plain_right += k.pt.x >= static_cast<float>(w / 4);
    INFO("cv::ORB puts " << plain_right << " of " << plain.size() << " in the weak part, the frontend " << right_part
                         << " of " << f.size());
    CHECK(right_part * static_cast<int>(plain.size()) > 2 * plain_right * static_cast<int>(f.size()));
    for (int l = 0; l < 8; ++l) CHECK(levels[static_cast<std::size_t>(l)] > 0);
    CHECK(levels[0] > levels[7]);
}

TEST_CASE("temporal matching of a known image shift, with and without prediction", "[frontend]") {
    const int w = 640, h = 400;
    const double disparity_px = 10.0, sx = 7.0, sy = 3.0;
    const cv::Mat canvas = textured_canvas(w + 60, h + 30, 21);
    auto view = [&](double x0, double y0) {
        return std::pair{sample_shifted(canvas, x0, y0, cv::Size(w, h)),
                         sample_shifted(canvas, x0 + disparity_px, y0, cv::Size(w, h))};
    };
    const auto cam = synthetic_camera(w, h);
    StereoOrbFrontend frontend(cam);
    const auto [l1, r1] = view(10, 10);
    const auto [l2, r2] = view(10 + sx, 10 + sy);
    const StereoFrame prev = frontend.process(l1, r1);
    const StereoFrame cur = frontend.process(l2, r2);

    auto check_matches = [&](const std::vector<mlpslam::Correspondence>& m, const std::vector<std::pair<int, int>>& idx,
                             std::size_t min_count) {
        INFO("matches " << m.size() << " of " << prev.size());
        REQUIRE(m.size() == idx.size());
        CHECK(m.size() >= min_count);
        std::size_t good = 0, gross = 0;
        for (std::size_t i = 0; i < m.size(); ++i) {
            const auto [ip, ic] = idx[i];
            // Keypoint positions are integers at their level: allow a pixel at that level.
            const double tol = std::pow(1.2, std::max(m[i].octave, prev.keypoints[static_cast<std::size_t>(ip)].octave));
            const double eu = std::abs(m[i].u2 - (m[i].u1 - sx)), ev = std::abs(m[i].v2 - (m[i].v1 - sy));
            good += eu < tol && ev < tol;
            gross += eu > 10.0 || ev > 10.0;
            CHECK(m[i].u1 == prev.keypoints[static_cast<std::size_t>(ip)].pt.x);
            CHECK(m[i].u2 == cur.keypoints[static_cast<std::size_t>(ic)].pt.x);
            CHECK(m[i].octave == cur.keypoints[static_cast<std::size_t>(ic)].octave);
            CHECK(m[i].depth1_m == prev.depth_m[static_cast<std::size_t>(ip)]);
            if (cur.depth_m[static_cast<std::size_t>(ic)] > 0)
                CHECK(m[i].right_u2 == cur.right_u[static_cast<std::size_t>(ic)]);
            else
                CHECK(std::isnan(m[i].right_u2));
        }
        // The random shapes repeat: a few matches land on a neighbouring corner of the same shape.
        CHECK(good >= m.size() * 90 / 100);
        CHECK(gross <= m.size() * 2 / 100);
    };

    std::vector<mlpslam::Correspondence> matches;
    std::vector<std::pair<int, int>> indices;
    frontend.match(prev, cur, nullptr, matches, &indices);
    check_matches(matches, indices, prev.size() * 4 / 10);
    CHECK(frontend.last_timings().temporal_ms > 0);

    // The same pairs as cv::BFMatcher with the same ratio test and cross-check, and the same
    // result on a second call (no state carried between calls).
    cv::BFMatcher bf(cv::NORM_HAMMING);
    std::vector<std::vector<cv::DMatch>> knn;
    std::vector<cv::DMatch> back;
    bf.knnMatch(prev.descriptors, cur.descriptors, knn, 2);
    bf.match(cur.descriptors, prev.descriptors, back);
    std::vector<std::pair<int, int>> reference;
    for (const auto& k : knn)
        if (k.size() == 2 && k[0].distance <= 100.0f && k[0].distance < 0.8f * k[1].distance &&
            back[static_cast<std::size_t>(k[0].trainIdx)].trainIdx == k[0].queryIdx)
            reference.emplace_back(k[0].queryIdx, k[0].trainIdx);
    CHECK(indices == reference);
    std::vector<std::pair<int, int>> again;
    frontend.match(prev, cur, nullptr, matches, &again);
    CHECK(again == indices);

    // A fronto-parallel plane at z = bf / d: the shift (-sx, -sy) is a translation of (-sx, -sy) z / f.
    // The prediction is off by 2 px to exercise the search window.
    const double z = cam.bf() / disparity_px;
    mlpslam::RigidMotion prediction;
    prediction.translation = {-(sx - 2.0) * z / cam.fx, -sy * z / cam.fy, 0.0};
    frontend.match(prev, cur, &prediction, matches, &indices);
    check_matches(matches, indices, prev.stereo_count() * 6 / 10);
    for (const auto& c : matches) CHECK(c.has_depth1());

    // A prediction far off (60 px) finds almost nothing right.
    prediction.translation = {-(sx + 60.0) * z / cam.fx, 0.0, 0.0};
    frontend.match(prev, cur, &prediction, matches, &indices);
    std::size_t good = 0;
    for (const auto& c : matches) good += std::abs(c.u2 - (c.u1 - sx)) < 1.0 && std::abs(c.v2 - (c.v1 - sy)) < 1.0;
    CHECK(good < prev.size() / 20);
}

TEST_CASE("frontend rejects bad input", "[frontend]") {
    mlpslam::StereoCamera bad;
    CHECK_THROWS_AS(StereoOrbFrontend(bad), mlpslam::InvalidArgument);
    OrbFrontendConfig cfg;
    cfg.scale_factor = 1.0f;
    CHECK_THROWS_AS(StereoOrbFrontend(synthetic_camera(100, 100), cfg), mlpslam::InvalidArgument);
    StereoOrbFrontend f(synthetic_camera(100, 100));
    CHECK_THROWS_AS(f.process(cv::Mat(), cv::Mat()), mlpslam::InvalidArgument);
    CHECK_THROWS_AS(f.process(cv::Mat(100, 100, CV_8UC1), cv::Mat(90, 100, CV_8UC1)), mlpslam::InvalidArgument);
    CHECK_THROWS_AS(f.process(cv::Mat(100, 100, CV_32FC1), cv::Mat(100, 100, CV_32FC1)), mlpslam::InvalidArgument);
    // A blank image gives no features and no error.
    const StereoFrame empty = f.process(cv::Mat(100, 100, CV_8UC1, cv::Scalar(7)), cv::Mat(100, 100, CV_8UC1, cv::Scalar(7)));
    CHECK(empty.keypoints.empty());
    std::vector<mlpslam::Correspondence> m;
    f.match(empty, empty, nullptr, m);
    CHECK(m.empty());
}


TEST_CASE("frontend on the first frame of the shared KITTI raw drive", "[frontend][kitti]") {
    const std::filesystem::path& date = mlpslam::test::kDateDir;
    const auto drive = date / mlpslam::test::kDrive;
    const auto left_path = drive / "image_00" / "data" / "0000000000.png";
    const auto right_path = drive / "image_01" / "data" / "0000000000.png";
    const auto calib = date / "calib_cam_to_cam.txt";
    for (const auto& p : {left_path, right_path, calib})
        if (!std::filesystem::exists(p)) FAIL("missing shared data file " << p.string());
    const cv::Mat left = cv::imread(left_path.string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat right = cv::imread(right_path.string(), cv::IMREAD_GRAYSCALE);
    REQUIRE_FALSE(left.empty());
    REQUIRE_FALSE(right.empty());
    const mlpslam::StereoCamera cam = mlpslam::kitti::read_raw_calibration(date).camera;
    CHECK(cam.baseline_m == Approx(0.537).margin(0.01));
    StereoOrbFrontend frontend(cam);
    const StereoFrame f = frontend.process(left, right);
    const double stereo_fraction = static_cast<double>(f.stereo_count()) / static_cast<double>(f.size());
    std::vector<double> depths;
    for (float z : f.depth_m)
        if (z > 0) depths.push_back(z);
    INFO("features " << f.size() << ", stereo " << f.stereo_count() << " (" << stereo_fraction << "), median depth "
                     << median(depths) << " m");
    CHECK(f.size() >= 1800);
    CHECK(f.size() <= 2000);
    CHECK(stereo_fraction >= 0.4);
    CHECK(median(depths) > 5.0);
    CHECK(median(depths) < 40.0);
    for (float z : depths) CHECK(z >= 0.1f);

    // Frame 0 -> 1: descriptor matching, a motion from its 3-D/3-D matches (Umeyama with median
    // trimming), then matching by projection with that motion, which must agree with it.
    const auto next_left = drive / "image_00" / "data" / "0000000001.png";
    const auto next_right = drive / "image_01" / "data" / "0000000001.png";
    for (const auto& p : {next_left, next_right})
        if (!std::filesystem::exists(p)) FAIL("missing shared data file " << p.string());
    const StereoFrame g = frontend.process(cv::imread(next_left.string(), cv::IMREAD_GRAYSCALE),
                                           cv::imread(next_right.string(), cv::IMREAD_GRAYSCALE));
    std::vector<mlpslam::Correspondence> by_descriptor, by_projection;
    std::vector<std::pair<int, int>> idx_descriptor, idx_projection;
    frontend.match(f, g, nullptr, by_descriptor, &idx_descriptor);
    CHECK(by_descriptor.size() >= 400);
    std::vector<Eigen::Vector3d> src, dst;
    for (std::size_t i = 0; i < by_descriptor.size(); ++i) {
        const auto& c = by_descriptor[i];
        const float z2 = g.depth_m[static_cast<std::size_t>(idx_descriptor[i].second)];
        if (c.depth1_m > 0 && c.depth1_m < 30 && z2 > 0 && z2 < 30) {
            src.push_back(cam.back_project(c.u1, c.v1, c.depth1_m));
            dst.push_back(cam.back_project(c.u2, c.v2, z2));
        }
    }
    REQUIRE(src.size() >= 30);
    mlpslam::Similarity motion;
    for (int round = 0; round < 4; ++round) {
        std::vector<Eigen::Vector3d> s_in, d_in;
        std::vector<double> r;
        motion = round == 0 ? mlpslam::umeyama_alignment(src, dst, false) : motion;
        for (std::size_t i = 0; i < src.size(); ++i) r.push_back((motion * src[i] - dst[i]).norm());
        const double med = median(r);
        for (std::size_t i = 0; i < src.size(); ++i)
            if (r[i] < 2.0 * med) {
                s_in.push_back(src[i]);
                d_in.push_back(dst[i]);
            }
        motion = mlpslam::umeyama_alignment(s_in, d_in, false);
    }
    INFO("motion t = " << motion.motion.translation.transpose());
    CHECK(motion.motion.translation.z() < -0.5);  // driving forward: points come closer
    CHECK(motion.motion.translation.z() > -2.0);
    frontend.match(f, g, &motion.motion, by_projection, &idx_projection);
    std::map<int, int> descriptor_match(idx_descriptor.begin(), idx_descriptor.end());
    std::size_t common = 0, agree = 0;
    for (const auto& [ip, ic] : idx_projection) {
        const auto it = descriptor_match.find(ip);
        if (it == descriptor_match.end()) continue;
        ++common;
        agree += it->second == ic;
    }
    INFO("projection matches " << by_projection.size() << ", in common with descriptor matching " << common
                               << ", agreeing " << agree);
    CHECK(by_projection.size() >= 400);
    CHECK(common >= 200);
    CHECK(agree >= common * 95 / 100);
}

TEST_CASE("Hamming kernels agree with cv::norm", "[frontend]") {
    cv::Mat a(1, 32, CV_8U), b(300, 32, CV_8U);
    cv::randu(a, 0, 256);
    cv::randu(b, 0, 256);
    b.row(7).setTo(0);
    a.copyTo(b.row(11));
    std::vector<int> fast(300), portable(300);
    mlpslam::opencv::detail::hamming256_row(a.ptr(0), b.ptr(0), b.step[0], 300, fast.data());
    mlpslam::opencv::detail::hamming256_row_portable(a.ptr(0), b.ptr(0), b.step[0], 300, portable.data());
    for (int j = 0; j < 300; ++j) {
        const int reference = static_cast<int>(cv::norm(a, b.row(j), cv::NORM_HAMMING));
        CHECK(fast[static_cast<std::size_t>(j)] == reference);
        CHECK(portable[static_cast<std::size_t>(j)] == reference);
        CHECK(mlpslam::opencv::detail::hamming256(a.ptr(0), b.ptr(j)) == reference);
    }
    CHECK(fast[11] == 0);
}

TEST_CASE("parallel stereo extraction gives the frame sequential extraction gives, bit for bit", "[frontend][kitti]") {
    const auto drive = mlpslam::test::kDateDir / mlpslam::test::kDrive;
    const mlpslam::StereoCamera cam = mlpslam::kitti::read_raw_calibration(mlpslam::test::kDateDir).camera;
    mlpslam::opencv::OrbFrontendConfig one_thread;
    one_thread.parallel_extraction = false;
    StereoOrbFrontend parallel(cam), sequential(cam, one_thread);
    REQUIRE(parallel.config().parallel_extraction);
    for (const char* name : {"0000000000.png", "0000000001.png"}) {
        const auto left_path = drive / "image_00" / "data" / name, right_path = drive / "image_01" / "data" / name;
        if (!std::filesystem::exists(left_path)) FAIL("missing shared data file " << left_path.string());
        const cv::Mat left = cv::imread(left_path.string(), cv::IMREAD_GRAYSCALE);
        const cv::Mat right = cv::imread(right_path.string(), cv::IMREAD_GRAYSCALE);
        const StereoFrame a = parallel.process(left, right);
        const StereoFrame b = sequential.process(left, right);
        REQUIRE(a.size() == b.size());
        REQUIRE(a.size() > 1000);
        for (std::size_t i = 0; i < a.size(); ++i) {
            REQUIRE(a.keypoints[i].pt == b.keypoints[i].pt);
            REQUIRE(a.keypoints[i].octave == b.keypoints[i].octave);
            REQUIRE(a.keypoints[i].angle == b.keypoints[i].angle);
            REQUIRE(std::memcmp(&a.right_u[i], &b.right_u[i], sizeof(float)) == 0);  // NaN too
            REQUIRE(a.depth_m[i] == b.depth_m[i]);
        }
        CHECK(cv::norm(a.descriptors, b.descriptors, cv::NORM_HAMMING) == 0);
    }
}

TEST_CASE("WorkerThread: runs each job once, rethrows its error on wait, keeps working after one", "[frontend][threads]") {
    mlpslam::opencv::WorkerThread worker;
    int runs = 0;
    for (int i = 0; i < 100; ++i) {
        worker.start([](void* p) { ++*static_cast<int*>(p); }, &runs);
        worker.wait();
    }
    CHECK(runs == 100);
    worker.start([](void*) { throw mlpslam::InvalidArgument("right image: bad"); }, nullptr);
    CHECK_THROWS_WITH(worker.wait(), "right image: bad");
    worker.start([](void* p) { ++*static_cast<int*>(p); }, &runs);
    CHECK_NOTHROW(worker.wait());
    CHECK(runs == 101);
    { mlpslam::opencv::WorkerThread idle; }  // destroyed without a job: joins, no hang
}
