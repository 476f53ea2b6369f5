#pragma once
/// @file kitti/odometry.hpp
/// KITTI odometry layout: ROOT/sequences/NAME/{image_0,image_1}/NNNNNN.png, calib.txt (P0, P1),
/// times.txt, and ROOT/poses/NAME.txt when present. Part of mlpslam::opencv.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/text.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace mlpslam::kitti {

/// A rectified grey stereo pair.
struct StereoImages {
    cv::Mat left;   ///< CV_8UC1
    cv::Mat right;  ///< CV_8UC1, same size as left
};

/// Reads an 8-bit grey image.
/// @throws DataError naming the file when it is missing or not decodable.
[[nodiscard]] inline cv::Mat read_gray_image(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(path.string(), 0, "missing image (no such file)");
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw DataError(path.string(), 0, "cannot decode image");
    return image;
}

namespace detail {
/// Reads both images of a pair and checks they have the same size.
inline StereoImages read_pair(const std::filesystem::path& left, const std::filesystem::path& right) {
    StereoImages p{read_gray_image(left), read_gray_image(right)};
    if (p.left.size() != p.right.size())
        throw DataError(right.string(), 0, "right image size differs from the left image " + left.string());
    return p;
}
}  // namespace detail

/// One sequence in the KITTI odometry layout.
struct OdometrySequence {
    std::filesystem::path sequence_dir;  ///< ROOT/sequences/NAME
    std::string name;                    ///< NAME ("00", "my_drive", ...)
    StereoCamera camera;                 ///< from P0 and P1, image size from the first left image
    std::vector<double> times_s;         ///< times.txt, one per frame
    std::vector<RigidMotion> poses;      ///< T_{world<-camera} per frame; empty without ROOT/poses/NAME.txt

    /// Number of frames (lines of times.txt).
    [[nodiscard]] std::size_t size() const noexcept { return times_s.size(); }
    /// True when ground-truth poses were found.
    [[nodiscard]] bool has_poses() const noexcept { return !poses.empty(); }
    /// Path of left (camera 0) image `frame`.
    [[nodiscard]] std::filesystem::path left_image_path(std::size_t frame) const {
        return sequence_dir / "image_0" / image_name(frame);
    }
    /// Path of right (camera 1) image `frame`.
    [[nodiscard]] std::filesystem::path right_image_path(std::size_t frame) const {
        return sequence_dir / "image_1" / image_name(frame);
    }
    /// Reads stereo pair `frame`.
    /// @throws DataError naming the image that is missing or undecodable.
    [[nodiscard]] StereoImages load_images(std::size_t frame) const {
        return detail::read_pair(left_image_path(frame), right_image_path(frame));
    }
    /// Ground-truth T_{to<-from} between two frames (camera `from` to camera `to`).
    /// @throws InvalidArgument without poses or for a frame out of range.
    [[nodiscard]] RigidMotion relative_motion(std::size_t from, std::size_t to) const {
        if (from >= poses.size() || to >= poses.size())
            throw InvalidArgument("OdometrySequence::relative_motion: frame out of range or no poses");
        return poses[to].inverse() * poses[from];
    }

private:
    static std::string image_name(std::size_t frame) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%06zu.png", frame);
        return buf;
    }
};

/// Loads sequence `name` under `root` (the folder holding sequences/ and optionally poses/).
/// Checks that every frame's two images exist (does not decode them, except the first left
/// image for the size) and that a pose file, when there is one, has one pose per frame.
/// @throws DataError naming the missing or malformed file (and line).
[[nodiscard]] inline OdometrySequence load_odometry_sequence(const std::filesystem::path& root, const std::string& name) {
    namespace fs = std::filesystem;
    OdometrySequence seq;
    seq.name = name;
    seq.sequence_dir = root / "sequences" / name;
    std::error_code ec;
    if (!fs::is_directory(seq.sequence_dir, ec))
        throw DataError(seq.sequence_dir.string(), 0, "missing odometry sequence folder");
    const fs::path calib_path = seq.sequence_dir / "calib.txt";
    const KeyValueFile calib = read_key_value_file(calib_path);
    seq.times_s.clear();
    const fs::path times_path = seq.sequence_dir / "times.txt";
    for (const auto& row : read_number_rows(times_path, 1, "times file")) seq.times_s.push_back(row[0]);
    if (seq.times_s.empty()) throw DataError(times_path.string(), 0, "no frames");
    for (std::size_t i = 0; i < seq.size(); ++i) {
        for (const fs::path& p : {seq.left_image_path(i), seq.right_image_path(i)})
            if (!fs::is_regular_file(p, ec))
                throw DataError(p.string(), 0, "missing image of frame " + std::to_string(i) + " (times.txt has " +
                                                   std::to_string(seq.size()) + " frames)");
    }
    const cv::Mat first = read_gray_image(seq.left_image_path(0));
    try {
        seq.camera = StereoCamera::from_projection_matrices(calib.matrix<3, 4>("P0"), calib.matrix<3, 4>("P1"), first.cols,
                                                            first.rows);
    } catch (const InvalidArgument& e) {
        throw DataError(calib_path.string(), calib.entries.at("P1").line, e.what());
    }
    const fs::path poses_path = root / "poses" / (name + ".txt");
    if (fs::exists(poses_path, ec)) {
        seq.poses = read_kitti_poses(poses_path);
        if (seq.poses.size() != seq.size())
            throw DataError(poses_path.string(), 0, "has " + std::to_string(seq.poses.size()) + " poses for " +
                                                        std::to_string(seq.size()) + " frames");
    }
    return seq;
}

}  // namespace mlpslam::kitti
