#pragma once
/// @file vo/sequence.hpp
/// StereoSequence: what a visual-odometry run iterates, from either KITTI layout: the stereo
/// camera, the image pairs, the ground-truth poses when known, and per-frame object boxes with
/// their ground-truth moving flags when known. Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/kitti/tracking_labels.hpp>
#include <mlpslam/label/sim_labeller.hpp>
#include <mlpslam/label/tracklet_objects.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/types.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace mlpslam::vo {

/// One stereo sequence ready to run.
struct StereoSequence {
    std::string name;                                  ///< drive or sequence name, for reports
    StereoCamera camera;
    std::vector<std::filesystem::path> left_images;    ///< per frame
    std::vector<std::filesystem::path> right_images;   ///< per frame
    std::vector<RigidMotion> ground_truth;             ///< T_{world<-camera} per frame; empty when unknown
    /// A raw drive's ground truth resampled at the image times (RawDrive::poses_at_image_times):
    /// free of the OXTS packet-timing error. Empty for other sequences, whose ground truth is
    /// already at the image times.
    std::vector<RigidMotion> ground_truth_at_image_times;
    /// Per frame, the object boxes in the left image; empty (no frames) when the sequence has none.
    std::vector<std::vector<ObjectBox>> boxes;
    /// Per frame and box, 1 when the object truly moves (ground truth); same shape as `boxes`.
    std::vector<std::vector<std::uint8_t>> box_is_moving;
    /// The raw drive's 3-D objects, when the sequence is a KITTI raw drive with tracklets (used to
    /// score the live labels against the 3-D-box rule).
    std::optional<label::DriveObjects> objects;

    [[nodiscard]] std::size_t size() const noexcept { return left_images.size(); }
    [[nodiscard]] bool has_boxes() const noexcept { return !boxes.empty(); }
    [[nodiscard]] bool has_ground_truth() const noexcept { return !ground_truth.empty(); }
    /// The files of stereo pair `frame` (any size, the two the same).
    /// @throws InvalidArgument for a frame out of range.
    [[nodiscard]] StereoImageFiles image_files(std::size_t frame) const {
        if (frame >= size()) throw InvalidArgument("StereoSequence: frame " + std::to_string(frame) + " out of range");
        return {left_images[frame], right_images[frame]};
    }
    /// Reads stereo pair `frame` (both grey, same size).
    /// @throws DataError naming an image that is missing, undecodable or of another size.
    [[nodiscard]] opencv::StereoImages load_images(std::size_t frame) const {
        return opencv::read_stereo_pair(image_files(frame));
    }
    /// Keeps frames [first, first + count) only (count clipped to what is there).
    /// @throws InvalidArgument when `first` is past the end.
    void restrict_frames(std::size_t first, std::size_t count) {
        if (first >= size())
            throw InvalidArgument("StereoSequence: first frame " + std::to_string(first) + " but the sequence has " +
                                  std::to_string(size()) + " frames");
        const std::size_t end = count == 0 || first + count > size() ? size() : first + count;
        auto cut = [&](auto& v) {
            if (v.empty()) return;
            v.erase(v.begin() + static_cast<std::ptrdiff_t>(end), v.end());
            v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(first));
        };
        cut(left_images), cut(right_images), cut(ground_truth), cut(ground_truth_at_image_times), cut(boxes),
            cut(box_is_moving);
        if (objects) cut(objects->by_frame);
        for (auto* poses : {&ground_truth, &ground_truth_at_image_times}) {
            if (poses->empty()) continue;  // world = the first kept camera
            const RigidMotion first_inv = poses->front().inverse();
            for (auto& p : *poses) p = first_inv * p;
        }
    }
};

/// A KITTI raw drive; with `with_objects`, its tracklets become the boxes (ground truth: ideal
/// detections) and the 3-D objects are kept for scoring.
/// @throws DataError from the loaders.
[[nodiscard]] inline StereoSequence raw_sequence(const std::filesystem::path& date_dir, const std::string& drive,
                                                 bool with_objects = true) {
    const kitti::RawDrive d = kitti::load_raw_drive(date_dir, drive);
    StereoSequence s;
    s.name = d.drive;
    s.camera = d.camera();
    s.left_images = d.left_images;
    s.right_images = d.right_images;
    s.ground_truth = d.poses;
    s.ground_truth_at_image_times = d.poses_at_image_times;
    if (with_objects) {
        s.objects = label::load_drive_objects(d);
        s.boxes.resize(d.size());
        s.box_is_moving.resize(d.size());
        for (std::size_t t = 0; t < d.size(); ++t) label::boxes_from_objects(s.objects->by_frame[t], s.boxes[t], s.box_is_moving[t]);
    }
    return s;
}

/// A sequence in the KITTI odometry layout. Its boxes come from a KITTI tracking label file
/// (tracking_labels.hpp: 2-D boxes, 3-D boxes, the moving flag): `labels` when given, else
/// ROOT/sequences/NAME/labels.txt when it exists (what `mlpslam simulate` writes); without one
/// the sequence has no boxes. With labels and ground-truth poses the 3-D objects are kept for
/// scoring, as for a raw drive.
/// @throws DataError from the loaders (naming the label file and line).
[[nodiscard]] inline StereoSequence odometry_sequence(const std::filesystem::path& root, const std::string& name,
                                                      const std::filesystem::path& labels = {}) {
    const kitti::OdometrySequence o = kitti::load_odometry_sequence(root, name);
    StereoSequence s;
    s.name = name;
    s.camera = o.camera;
    for (std::size_t i = 0; i < o.size(); ++i) {
        s.left_images.push_back(o.left_image_path(i));
        s.right_images.push_back(o.right_image_path(i));
    }
    s.ground_truth = o.poses;
    std::error_code ec;
    const std::filesystem::path label_path =
        !labels.empty() ? labels : (std::filesystem::exists(o.sequence_dir / "labels.txt", ec) ? o.sequence_dir / "labels.txt"
                                                                                              : std::filesystem::path{});
    if (!label_path.empty()) {
        const label::SimulatedObjects objects = label::simulated_objects(kitti::read_tracking_labels(label_path), o);
        s.boxes.resize(o.size());
        s.box_is_moving.resize(o.size());
        for (std::size_t t = 0; t < o.size(); ++t) label::boxes_from_objects(objects.by_frame[t], s.boxes[t], s.box_is_moving[t]);
        if (s.has_ground_truth()) {
            label::DriveObjects d;
            d.by_frame = objects.by_frame;
            s.objects = std::move(d);
        }
    }
    return s;
}

}  // namespace mlpslam::vo
