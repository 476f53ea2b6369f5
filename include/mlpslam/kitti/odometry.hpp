#pragma once
/// @file kitti/odometry.hpp
/// KITTI odometry layout: ROOT/sequences/NAME/{image_0,image_1}/NNNNNN.png, calib.txt (P0, P1),
/// times.txt, and ROOT/poses/NAME.txt when present. Eigen only: the images are read by
/// opencv::read_stereo_pair from image_files().

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/io/png_size.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/limits.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace mlpslam::kitti {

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
    /// The files of stereo pair `frame` and the size they must have (the first left image's);
    /// opencv::read_stereo_pair reads them.
    [[nodiscard]] StereoImageFiles image_files(std::size_t frame) const {
        return {left_image_path(frame), right_image_path(frame), camera.width_px, camera.height_px};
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
    const ImageSize first = read_png_size(seq.left_image_path(0));
    try {
        seq.camera = StereoCamera::from_projection_matrices(calib.matrix<3, 4>("P0"), calib.matrix<3, 4>("P1"), first.width_px,
                                                            first.height_px);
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
