#pragma once
/// @file kitti/odometry.hpp
/// KITTI odometry layout: ROOT/sequences/NAME/{image_0,image_1}/NNNNNN.png, calib.txt (P0, P1),
/// times.txt, and ROOT/poses/NAME.txt when present. Part of mlpslam::opencv.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/limits.hpp>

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

/// Throws unless both sides of a width x height image lie within limits::kMinImageSidePx and
/// limits::kMaxImageSidePx; `file` names the image in the message.
inline void check_image_side_limits(int width_px, int height_px, const std::string& file) {
    if (width_px < limits::kMinImageSidePx || height_px < limits::kMinImageSidePx || width_px > limits::kMaxImageSidePx ||
        height_px > limits::kMaxImageSidePx)
        throw DataError(file, 0, "image is " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                     " px; each side must be " + std::to_string(limits::kMinImageSidePx) + " to " +
                                     std::to_string(limits::kMaxImageSidePx) +
                                     " px (limits::kMinImageSidePx, kMaxImageSidePx)");
}

/// Reads an 8-bit grey image whose sides lie within the limits of limits.hpp.
/// @throws DataError naming the file when it is missing, not decodable, or too small or too large.
[[nodiscard]] inline cv::Mat read_gray_image(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(path.string(), 0, "missing image (no such file)");
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw DataError(path.string(), 0, "cannot decode image");
    check_image_side_limits(image.cols, image.rows, path.string());
    return image;
}

namespace detail {
/// Reads both images of a pair and checks they have the same size, and the calibration's size
/// when `width_px` and `height_px` are known (> 0).
inline StereoImages read_pair(const std::filesystem::path& left, const std::filesystem::path& right, int width_px = 0,
                              int height_px = 0) {
    StereoImages p{read_gray_image(left), read_gray_image(right)};
    if (width_px > 0 && height_px > 0 && (p.left.cols != width_px || p.left.rows != height_px))
        throw DataError(left.string(), 0, "image is " + std::to_string(p.left.cols) + "x" + std::to_string(p.left.rows) +
                                              " px but the calibration says " + std::to_string(width_px) + "x" +
                                              std::to_string(height_px));
    if (p.left.size() != p.right.size())
        throw DataError(right.string(), 0, "image is " + std::to_string(p.right.cols) + "x" + std::to_string(p.right.rows) +
                                               " px but the left image " + left.string() + " is " +
                                               std::to_string(p.left.cols) + "x" + std::to_string(p.left.rows));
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
    /// @throws DataError naming the image that is missing, undecodable, or of another size than
    /// the first left image (the camera's size).
    [[nodiscard]] StereoImages load_images(std::size_t frame) const {
        return detail::read_pair(left_image_path(frame), right_image_path(frame), camera.width_px, camera.height_px);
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
/// image for the size), that times.txt strictly increases, that the calibration is plausible,
/// and that a pose file, when there is one, has one pose per frame.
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
    seq.times_s = read_odometry_times(seq.sequence_dir / "times.txt");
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
