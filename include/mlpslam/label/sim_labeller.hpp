#pragma once
/// @file label/sim_labeller.hpp
/// Exact labels for simulated sequences (written by kitti/sim_writer.hpp): the object a feature
/// lies on is read from the object-id image of frame t-K at its previous pixel, and whether that
/// object moves, and how far its motion moves the point (motion_px), from the 3-D boxes and
/// moving flags of the tracking labels. The frontend, matching and error loop is the real
/// drive's (build_labelled_pairs), so the CSV has the same columns. Part of mlpslam::opencv.

#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/tracking_labels.hpp>
#include <mlpslam/label/geometry.hpp>
#include <mlpslam/label/labeller.hpp>
#include <mlpslam/label/objects.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace mlpslam::label {

/// The objects of a simulated sequence per frame, as the labelling geometry expects them.
struct SimulatedObjects {
    std::vector<std::vector<FrameObject>> by_frame;
    std::vector<ObjectLabelCounts> tracks;  ///< class, moving (in any frame), median world speed
};

/// Converts `labels` for `seq` (which needs ground-truth poses for the speeds).
/// @throws DataError naming the label file when a label's frame is beyond the sequence.
[[nodiscard]] inline SimulatedObjects simulated_objects(const kitti::TrackingLabels& labels, const kitti::OdometrySequence& seq) {
    SimulatedObjects out;
    out.by_frame.resize(seq.size());
    std::map<int, std::vector<std::pair<int, Eigen::Vector3d>>> world_centres;  // track -> (frame, centre)
    std::map<int, ObjectLabelCounts> tracks;
    for (const kitti::TrackingLabel& l : labels.labels) {
        if (static_cast<std::size_t>(l.frame) >= seq.size())
            throw DataError(labels.path, 0, "label of frame " + std::to_string(l.frame) + " but the sequence has " +
                                                std::to_string(seq.size()) + " frames");
        FrameObject o;
        o.track_id = l.track_id, o.object_class = l.object_class;
        o.length_m = l.length_m, o.width_m = l.width_m, o.height_m = l.height_m;
        o.camera_from_object = o.camera_from_object_smoothed = l.camera_from_object();
        o.box_2d = l.box, o.in_image = true;
        o.occlusion = l.occluded, o.truncation = l.truncated > 0 ? 1 : 0;
        o.moving = l.moving;
        out.by_frame[static_cast<std::size_t>(l.frame)].push_back(o);
        ObjectLabelCounts& t = tracks[l.track_id];
        t.track_id = l.track_id, t.object_class = l.object_class, t.moving |= l.moving;
        if (seq.has_poses())
            world_centres[l.track_id].push_back({l.frame, seq.poses[static_cast<std::size_t>(l.frame)] * (o.camera_from_object * o.centre_object())});
    }
    for (auto& [id, t] : tracks) {
        std::vector<double> speeds;
        const auto& c = world_centres[id];
        for (std::size_t i = 1; i < c.size(); ++i) {
            const double dt = seq.times_s[static_cast<std::size_t>(c[i].first)] - seq.times_s[static_cast<std::size_t>(c[i - 1].first)];
            if (dt > 0) speeds.push_back((c[i].second - c[i - 1].second).norm() / dt);
        }
        t.median_speed_mps = speeds.empty() ? 0.0 : median_of(speeds);
        out.tracks.push_back(t);
    }
    return out;
}

/// The objects of frame t with `moving` set for the pair (t-K, t): moving at either frame, or
/// displaced in the world by more than 1 mm between them (the exact boxes and poses).
[[nodiscard]] inline std::vector<FrameObject> pair_objects(std::span<const FrameObject> previous,
                                                           std::span<const FrameObject> current,
                                                           const RigidMotion& current_from_previous) {
    std::vector<FrameObject> out(current.begin(), current.end());
    for (FrameObject& o : out)
        for (const FrameObject& p : previous)
            if (p.track_id == o.track_id) {
                const RigidMotion moved = o.camera_from_object * (current_from_previous * p.camera_from_object).inverse();
                o.moving = o.moving || p.moving || moved.translation.norm() > 1e-3 || moved.rotation_angle_rad() > 1e-4;
            }
    return out;
}

/// Labels one correspondence from the object ids (CV_16UC1) of frames t-K and t and the pair's
/// objects (`current` from pair_objects). The point is on the object whose id is at the rounded
/// previous pixel; background (id 0) is static and assigned, like label_correspondence, to the
/// nearest 2-D box holding the current pixel; an object is dynamic when it moves over the pair,
/// with motion_px from its two boxes. `ambiguous`: the 3x3 neighbourhood of the previous or the
/// current pixel holds another id (an object edge), or the stereo point lies outside the
/// object's 3-D box grown by the depth margin (a wrong stereo depth).
/// @note Exact labels from the simulator's object-id images (docs/simulator.md).
[[nodiscard]] inline GeometricLabel label_from_object_ids(const StereoCamera& camera, const RigidMotion& current_from_previous,
                                                          std::span<const FrameObject> previous,
                                                          std::span<const FrameObject> current, const cv::Mat& ids_previous,
                                                          const cv::Mat& ids_current, const Correspondence& c,
                                                          const LabelMarginConfig& margin) {
    GeometricLabel out;
    Eigen::Vector3d x1;
    const FrameObject* nearest_2d = begin_label(camera, current, c, margin, out, x1);
    if (!nearest_2d) return out;
    auto id_at = [](const cv::Mat& ids, double u, double v, int dx, int dy) {
        const int x = std::clamp(static_cast<int>(std::lround(u)) + dx, 0, ids.cols - 1);
        const int y = std::clamp(static_cast<int>(std::lround(v)) + dy, 0, ids.rows - 1);
        return static_cast<int>(ids.at<std::uint16_t>(y, x));
    };
    const int id = id_at(ids_previous, c.u1, c.v1, 0, 0);
    bool edge = false;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            edge |= id_at(ids_previous, c.u1, c.v1, dx, dy) != id || id_at(ids_current, c.u2, c.v2, dx, dy) != id;
    out.ambiguous = edge;
    out.outcome = LabelOutcome::Labelled;
    if (id == 0) {
        out.label = kStaticClass;
        out.track_id = nearest_2d->track_id;
        out.object_class = nearest_2d->object_class;
        return out;
    }
    const FrameObject* prev = find_track(previous, id - 1);
    const FrameObject* cur = find_track(current, id - 1);
    const FrameObject* known = prev ? prev : cur;
    if (!known || (!(prev && cur) && (known->moving || (cur && cur->moving)))) {
        out.outcome = LabelOutcome::NoPreviousBox;  // a (possibly) moving object without both boxes
        return out;
    }
    out.track_id = known->track_id;
    out.object_class = known->object_class;
    out.in_object = true;
    if (prev) out.ambiguous |= !box_containment(*prev, x1, out.depth_margin_m, margin.min_margin_m).with_margin;
    if (!(cur && cur->moving)) {
        out.label = kStaticClass;
        return out;
    }
    out.motion_px = object_motion_px(camera, current_from_previous, *prev, *cur, x1);
    if (!std::isfinite(out.motion_px)) {
        out.outcome = LabelOutcome::BehindCamera;
        out.motion_px = 0;
        return out;
    }
    out.label = kDynamicClass;
    return out;
}

/// Reads a 16-bit object-id image (sim_writer's object_id/NNNNNN.png).
/// @throws DataError naming the file when it is missing, undecodable or not 16-bit single-channel.
[[nodiscard]] inline cv::Mat read_object_id_image(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(path.string(), 0, "missing object-id image (no such file)");
    cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    if (m.empty()) throw DataError(path.string(), 0, "cannot decode object-id image");
    if (m.type() != CV_16UC1) throw DataError(path.string(), 0, "object-id image is not 16-bit single-channel");
    return m;
}

/// Builds the labelled dataset of a simulated sequence: `seq` (loaded by
/// load_odometry_sequence, with poses) and its `labels` (SEQ/labels.txt); the object-id images
/// are read from SEQ/object_id/.
/// @throws DataError without poses, for a missing or malformed object-id image or label file;
/// InvalidArgument for a bad configuration.
[[nodiscard]] inline LabelledDrive build_simulated_labelled_dataset(const kitti::OdometrySequence& seq, const kitti::TrackingLabels& labels,
                                                                    const LabelBuildConfig& config,
                                                                    const std::function<void(std::size_t, std::size_t)>& progress = {}) {
    if (!seq.has_poses()) throw DataError(seq.sequence_dir.string(), 0, "simulated labels need the ground-truth poses (poses/NAME.txt)");
    const SimulatedObjects objects = simulated_objects(labels, seq);
    const SequenceDetections detections(objects.by_frame, seq.camera, config.detector);
    std::map<std::size_t, cv::Mat> ids;
    auto ids_of = [&](std::size_t frame) -> const cv::Mat& {
        auto it = ids.find(frame);
        if (it != ids.end()) return it->second;
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.png", frame);
        cv::Mat m = read_object_id_image(seq.sequence_dir / "object_id" / name);
        if (m.cols != seq.camera.width_px || m.rows != seq.camera.height_px)
            throw DataError((seq.sequence_dir / "object_id" / name).string(), 0, "object-id image size differs from the images");
        return ids.emplace(frame, std::move(m)).first->second;
    };
    std::size_t pair_t = static_cast<std::size_t>(-1);
    std::vector<FrameObject> current;
    LabelledDrive out = build_labelled_pairs(
        seq.size(), seq.camera, seq.name, detections.active() ? std::vector<ObjectLabelCounts>{} : objects.tracks, config,
        [&](std::size_t t) { return opencv::read_stereo_pair(seq.image_files(t)); },
        [&](std::size_t a, std::size_t b) { return seq.relative_motion(a, b); },
        [&](std::size_t t0, std::size_t t, const RigidMotion& motion, const Correspondence& c) {
            if (pair_t != t) {
                current = pair_objects(objects.by_frame[t0], objects.by_frame[t], motion), pair_t = t;
                for (auto it = ids.begin(); it != ids.end() && it->first < t0;) it = ids.erase(it);
            }
            const cv::Mat& previous_ids = ids_of(t0);
            const cv::Mat& current_ids = ids_of(t);
            return detections.label(label_from_object_ids(seq.camera, motion, objects.by_frame[t0], current, previous_ids,
                                                          current_ids, c, config.margin),
                                    c, t);
        },
        progress);
    out.summary.detector = detections.stats();
    return out;
}

}  // namespace mlpslam::label
