// The ORB extractor's stages, made faster, still give the output the extractor gave before: the
// keypoints (x, y, angle, octave, response, size) and the descriptors, bit for bit, on frames of
// the shared KITTI raw drive, against checksums of the output on two frames recorded before any
// change (OpenCV 4.6, Debian 12's); and the two functions made faster (quadtree, orientation)
// against their old versions (orb_extract_reference.hpp, a frozen copy used only here) on ties,
// clusters and every image position, on any OpenCV.

#include <catch2/catch.hpp>

#include "orb_extract_reference.hpp"
#include "shared_data.hpp"

#include <mlpslam/opencv/orb/extractor.hpp>
#include <mlpslam/random.hpp>

#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace {

cv::Mat drive_left(int frame) {
    char name[32];
    std::snprintf(name, sizeof name, "%010d.png", frame);
    const auto path = mlpslam::test::kDateDir / mlpslam::test::kDrive / "image_00" / "data" / name;
    if (!std::filesystem::exists(path)) FAIL("missing shared data file " << path.string());
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) FAIL("cannot read " << path.string());
    return image;
}

std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

/// FNV-1a 64 over the bytes of x, y, angle, octave, response, size of every keypoint, in order.
std::uint64_t keypoint_checksum(const std::vector<cv::KeyPoint>& kps) {
    std::uint64_t h = 1469598103934665603ull;
    for (const auto& k : kps) {
        h = fnv1a(h, &k.pt.x, sizeof k.pt.x);
        h = fnv1a(h, &k.pt.y, sizeof k.pt.y);
        h = fnv1a(h, &k.angle, sizeof k.angle);
        h = fnv1a(h, &k.octave, sizeof k.octave);
        h = fnv1a(h, &k.response, sizeof k.response);
        h = fnv1a(h, &k.size, sizeof k.size);
    }
    return h;
}

/// FNV-1a 64 over the descriptor bytes, row after row.
std::uint64_t descriptor_checksum(const cv::Mat& d) {
    std::uint64_t h = 1469598103934665603ull;
    for (int r = 0; r < d.rows; ++r) h = fnv1a(h, d.ptr(r), static_cast<std::size_t>(d.cols) * d.elemSize());
    return h;
}

void require_same_bits(const std::vector<cv::KeyPoint>& a, const cv::Mat& da, const std::vector<cv::KeyPoint>& b,
                       const cv::Mat& db) {
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        INFO("keypoint " << i);
        REQUIRE(std::memcmp(&a[i].pt, &b[i].pt, sizeof a[i].pt) == 0);
        REQUIRE(std::memcmp(&a[i].angle, &b[i].angle, sizeof a[i].angle) == 0);
        REQUIRE(a[i].octave == b[i].octave);
        REQUIRE(std::memcmp(&a[i].response, &b[i].response, sizeof a[i].response) == 0);
        REQUIRE(std::memcmp(&a[i].size, &b[i].size, sizeof a[i].size) == 0);
    }
    REQUIRE(da.type() == db.type());
    REQUIRE(da.size() == db.size());
    for (int r = 0; r < da.rows; ++r) REQUIRE(std::memcmp(da.ptr(r), db.ptr(r), static_cast<std::size_t>(da.cols)) == 0);
}

}  // namespace

TEST_CASE("ORB extractor output matches the checksums recorded before the stages were optimised", "[frontend][real]") {
    mlpslam::test::require_drive();
    // Recorded with OpenCV 4.6.0 (cv::resize, cv::FAST and cv::ORB's descriptors take part): another
    // OpenCV may round its resize differently, so the check holds for that version only; the test
    // case above compares with the reference extractor on any version.
    if (std::string(CV_VERSION) != "4.6.0") {
        WARN("checksums recorded with OpenCV 4.6.0, this is " CV_VERSION ": not compared");
        return;
    }
    struct Expected {
        int frame;
        std::uint64_t keypoints, descriptors;
    };
    const mlpslam::opencv::OrbFrontendConfig config;
    mlpslam::opencv::OrbExtractor extractor(config);
    std::vector<cv::Mat> pyramid;
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    for (const Expected& e : {Expected{0, 0x1c6e6edf16944edaull, 0xcf0b90e69ec453d9ull},
                              Expected{60, 0x1f23c4ff34e8d73eull, 0x0a5e5938600049f0ull}}) {
        INFO("frame " << e.frame);
        extractor.extract(drive_left(e.frame), pyramid, kps, desc);
        REQUIRE(kps.size() == 2000);
        CHECK(keypoint_checksum(kps) == e.keypoints);
        CHECK(descriptor_checksum(desc) == e.descriptors);
    }
}

TEST_CASE("quadtree and orientation give the unoptimised ones' results on ties and clusters", "[frontend][orb]") {
    namespace now = mlpslam::opencv::detail;
    namespace before = mlpslam::test::orb_reference::detail;
    mlpslam::Rng rng(21);
    now::QuadtreeScratch scratch;  // reused across the cases, as the extractor reuses it
    for (int trial = 0; trial < 200; ++trial) {
        INFO("trial " << trial);
        // Clusters, repeated positions (whole pixels) and few distinct responses: many ties.
        std::vector<cv::KeyPoint> kps;
        const int n = 1 + static_cast<int>(rng.uniform_index(600));
        for (int i = 0; i < n; ++i) {
            const bool clustered = rng.uniform() < 0.5;
            const float x = clustered ? static_cast<float>(rng.uniform_index(8)) : static_cast<float>(rng.uniform(0, 640));
            const float y = clustered ? static_cast<float>(rng.uniform_index(8)) : static_cast<float>(rng.uniform(0, 200));
            kps.emplace_back(cv::Point2f(x, y), 7.0f, -1.0f, static_cast<float>(rng.uniform_index(4)));
        }
        const int target = static_cast<int>(rng.uniform_index(static_cast<std::uint64_t>(n) + 20));
        std::vector<cv::KeyPoint> a = kps, b = kps;
        now::distribute_quadtree(a, target, 0, 0, 640, 200, scratch);
        before::distribute_quadtree(b, target, 0, 0, 640, 200);
        require_same_bits(a, cv::Mat(), b, cv::Mat());
    }
    // Orientation on a random image, at every position a keypoint of the drive's size can take.
    cv::Mat image(80, 90, CV_8UC1);
    cv::randu(image, 0, 256);
    std::array<int, now::kOrbHalfPatch + 1> half{};
    for (int v = 0; v <= now::kOrbHalfPatch; ++v)
        half[static_cast<std::size_t>(v)] = static_cast<int>(std::floor(
            std::sqrt(static_cast<double>(now::kOrbHalfPatch * now::kOrbHalfPatch - v * v)) + 0.5));
    for (int y = now::kOrbHalfPatch; y < image.rows - now::kOrbHalfPatch; ++y)
        for (int x = now::kOrbHalfPatch; x < image.cols - now::kOrbHalfPatch; ++x) {
            const cv::Point2f p(static_cast<float>(x) + 0.25f, static_cast<float>(y) - 0.25f);
            const float a = now::intensity_centroid_angle_deg(image, p, half);
            const float b = before::intensity_centroid_angle_deg(image, p, half);
            REQUIRE(std::memcmp(&a, &b, sizeof a) == 0);
        }
}
