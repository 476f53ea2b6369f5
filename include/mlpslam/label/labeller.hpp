#pragma once
/// @file label/labeller.hpp
/// The labelled dataset builder: runs the stereo ORB frontend over a sequence, matches frames
/// (t-K, t) by descriptor alone, and writes every in-box correspondence with the paper's eleven
/// columns (errors from the ground-truth relative pose) plus track, object, ambiguous,
/// motion_px and in_object. The loop (build_labelled_pairs) is shared by the KITTI raw drive
/// (3-D tracklet boxes, here) and simulated sequences (object-id images, label/sim_labeller.hpp).
/// Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/label/detected_labels.hpp>
#include <mlpslam/label/geometry.hpp>
#include <mlpslam/label/objects.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/stages/error_features.hpp>
#include <mlpslam/statistics.hpp>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam::label {

/// Settings of build_labelled_dataset.
struct LabelBuildConfig {
    int gap = 1;                          ///< K: pairs (t-K, t), K >= 1 (the paper: 1)
    LabelMarginConfig margin;             ///< the depth-dependent box margin
    opencv::OrbFrontendConfig frontend;   ///< ORB extraction and matching
    ErrorFeatureConfig errors;            ///< e_I, e_D, e_Re settings (default: the core's)
    /// Whose boxes decide which rows exist and how they group: Ideal (default) the ground truth's;
    /// Noisy the detector stand-in's (label/detected_labels.hpp), the labels staying the truth.
    DetectorStandInConfig detector;
};

/// Counts of one object track.
struct ObjectLabelCounts {
    int track_id = -1;
    ObjectClass object_class = ObjectClass::Unknown;
    bool moving = false;
    double median_speed_mps = 0;
    std::size_t dynamic = 0;            ///< dynamic rows (ambiguous included)
    std::size_t ambiguous = 0;          ///< dynamic rows that are ambiguous
    std::size_t static_object = 0;      ///< static rows inside this (parked) object's 3-D box
    std::size_t background = 0;         ///< static rows in its 2-D box but in no 3-D box
    std::size_t dynamic_motion_below_1px = 0;  ///< dynamic rows with motion_px < 1
    [[nodiscard]] std::size_t rows() const noexcept { return dynamic + static_object + background; }
};

/// What the builder did, for the report and the --json output.
struct LabelSummary {
    int gap = 1;
    std::size_t frame_pairs = 0;
    std::size_t correspondences = 0;   ///< matches over all pairs
    std::size_t outside_boxes = 0;     ///< matches whose current pixel is in no 2-D box
    std::size_t no_depth = 0;          ///< in-box matches without a previous stereo depth (skipped)
    std::size_t no_previous_box = 0;   ///< in-box matches a moving object without a t-K box could own (skipped)
    std::size_t behind_camera = 0;     ///< motion_px undefined (skipped)
    /// Matches dropped because their current keypoint (or its pixel) takes part in another match too.
    std::size_t duplicate_matches = 0;
    std::size_t rows = 0, dynamic = 0, statics = 0, background = 0, static_object = 0, ambiguous = 0;
    std::size_t dynamic_motion_below_1px = 0;
    std::size_t dynamic_observable = 0;  ///< dynamic, motion_px >= 1 and not ambiguous
    std::map<int, ObjectLabelCounts> objects;  ///< by track id (tracks with at least one row)
    std::vector<double> extraction_ms, stereo_ms, temporal_ms;  ///< frontend timings per frame / per pair
    DetectorStandInStats detector;  ///< the stand-in's counts (Noisy only)
};

/// The dataset and its summary.
struct LabelledDrive {
    LabelledDataset dataset;
    LabelSummary summary;
};

/// The extra columns the builder writes after the paper's eleven (defined in io/labelled_csv.hpp).
using mlpslam::kLabelExtraColumns;


/// The frame-pair loop every labeller shares: each of `frames` stereo frames (from
/// `load_images(t)`, returning opencv::StereoImages) is processed once by opencv::StereoOrbFrontend
/// (frames kept for K + 1 steps); each pair (t-K, t) is matched with no motion prediction
/// (descriptor ratio + mutual check: a ground-truth-guided match would favour static points),
/// e_I, e_D, e_Re are computed with ErrorFeatureGenerator from the ground-truth
/// `relative_motion(t-K, t)` on the left images, and each correspondence is labelled by
/// `label(t-K, t, motion, correspondence)`, which returns a GeometricLabel. Rows are in
/// (t, match) order; `tracks` seeds the per-object counts. `progress(done, total)` is called
/// after each frame.
/// @throws InvalidArgument for gap < 1, a gap not shorter than the sequence, or a bad margin;
/// whatever the callbacks throw.
template <class LoadImages, class RelativeMotion, class LabelFn>
[[nodiscard]] LabelledDrive build_labelled_pairs(std::size_t frames, const StereoCamera& camera, const std::string& source,
                                                 const std::vector<ObjectLabelCounts>& tracks, const LabelBuildConfig& config,
                                                 LoadImages&& load_images, RelativeMotion&& relative_motion, LabelFn&& label,
                                                 const std::function<void(std::size_t, std::size_t)>& progress = {}) {
    if (config.gap < 1) throw InvalidArgument("label: the frame gap must be >= 1, got " + std::to_string(config.gap));
    if (static_cast<std::size_t>(config.gap) >= frames)
        throw InvalidArgument("label: the frame gap " + std::to_string(config.gap) + " is not shorter than " + source +
                              " (" + std::to_string(frames) + " frames): no frame pair exists");
    config.margin.validate();
    const auto gap = static_cast<std::size_t>(config.gap);
    const ErrorFeatureGenerator generator(config.errors);
    opencv::StereoOrbFrontend frontend(camera, config.frontend);

    LabelledDrive result;
    LabelSummary& s = result.summary;
    s.gap = config.gap;
    LabelledDataset& ds = result.dataset;
    ds.source = source;
    for (auto c : kLabelExtraColumns) ds.extra_columns.emplace_back(c);
    for (const auto& t : tracks) s.objects[t.track_id] = t;

    struct Cached {
        cv::Mat left;
        opencv::StereoFrame frame;
    };
    std::deque<Cached> window;
    std::vector<Correspondence> matches;
    std::vector<std::pair<int, int>> indices;
    std::vector<ErrorFeature> errors;
    std::vector<int> current_uses;
    std::map<std::pair<float, float>, int> pixel_uses;
    std::vector<std::string> extras(kLabelExtraColumns.size());
    char buf[32];
    for (std::size_t t = 0; t < frames; ++t) {
        opencv::StereoImages images = load_images(t);
        Cached cur{images.left, frontend.process(images.left, images.right)};
        s.extraction_ms.push_back(frontend.last_timings().extraction_ms);
        s.stereo_ms.push_back(frontend.last_timings().stereo_ms);
        window.push_back(std::move(cur));
        if (window.size() > gap + 1) window.pop_front();
        if (t >= gap) {
            const Cached& prev = window.front();
            const Cached& now = window.back();
            matches.clear();
            indices.clear();
            frontend.match(prev.frame, now.frame, nullptr, matches, &indices);
            s.temporal_ms.push_back(frontend.last_timings().temporal_ms);
            ++s.frame_pairs;
            s.correspondences += matches.size();
            const std::size_t t0 = t - gap;
            const RigidMotion motion = relative_motion(t0, t);
            errors.assign(matches.size(), ErrorFeature{});
            generator.compute(camera, motion, opencv::gray_view(prev.left), opencv::gray_view(now.left), matches, errors);
            // Never two rows for one point: a current keypoint matched more than once (a frontend
            // without a working mutual check), or two current keypoints at the same pixel (two
            // pyramid levels), drops every match involved (counted in duplicate_matches).
            current_uses.assign(now.frame.keypoints.size(), 0);
            for (std::size_t i = 0; i < indices.size() && i < matches.size(); ++i) {
                const int k = indices[i].second;
                if (k >= 0 && static_cast<std::size_t>(k) < current_uses.size()) ++current_uses[static_cast<std::size_t>(k)];
            }
            pixel_uses.clear();
            for (const auto& c : matches) ++pixel_uses[{c.u2, c.v2}];
            for (std::size_t i = 0; i < matches.size(); ++i) {
                const Correspondence& c = matches[i];
                const int k = i < indices.size() ? indices[i].second : -1;
                const bool repeated_keypoint =
                    k >= 0 && static_cast<std::size_t>(k) < current_uses.size() && current_uses[static_cast<std::size_t>(k)] > 1;
                if (repeated_keypoint || pixel_uses[{c.u2, c.v2}] > 1) {
                    ++s.duplicate_matches;
                    continue;
                }
                const GeometricLabel g = label(t0, t, motion, c);
                switch (g.outcome) {
                    case LabelOutcome::OutsideBoxes: ++s.outside_boxes; continue;
                    case LabelOutcome::NoDepth: ++s.no_depth; continue;
                    case LabelOutcome::NoPreviousBox: ++s.no_previous_box; continue;
                    case LabelOutcome::BehindCamera: ++s.behind_camera; continue;
                    case LabelOutcome::Labelled: break;
                }
                LabelledPoint p;
                p.u1 = c.u1, p.v1 = c.v1, p.z1 = c.depth1_m, p.id1 = static_cast<int>(t0);
                p.u2 = c.u2, p.v2 = c.v2, p.id2 = static_cast<int>(t);
                p.label = g.label;
                p.e_intensity = errors[i].intensity;
                p.e_reprojection_px2 = errors[i].reprojection_px2;
                p.e_epipolar_px = errors[i].epipolar_px;
                extras[0] = std::to_string(g.track_id);
                extras[1] = std::string(to_string(g.object_class));
                extras[2] = g.ambiguous ? "1" : "0";
                std::snprintf(buf, sizeof buf, "%.4f", g.motion_px);
                extras[3] = buf;
                extras[4] = g.in_object ? "1" : "0";
                ds.append(p, extras);
                ObjectLabelCounts& oc = s.objects[g.track_id];
                if (oc.track_id < 0) oc.track_id = g.track_id, oc.object_class = g.object_class;  // a detector's track
                ++s.rows;
                if (g.label == kDynamicClass) {
                    ++s.dynamic, ++oc.dynamic;
                    if (g.ambiguous) ++s.ambiguous, ++oc.ambiguous;
                    if (g.motion_px < 1.0) ++s.dynamic_motion_below_1px, ++oc.dynamic_motion_below_1px;
                    else if (!g.ambiguous) ++s.dynamic_observable;
                } else {
                    ++s.statics;
                    if (g.in_object) ++s.static_object, ++oc.static_object;
                    else ++s.background, ++oc.background;
                }
            }
        }
        if (progress) progress(t + 1, frames);
    }
    for (auto it = s.objects.begin(); it != s.objects.end();) it = it->second.rows() == 0 ? s.objects.erase(it) : std::next(it);
    return result;
}

/// Builds the labelled dataset of `drive` with its `objects` (build_labelled_pairs with
/// label_correspondence on the tracklet boxes).
/// @throws InvalidArgument for gap < 1, a bad margin, or objects of another drive; DataError
/// from the image readers.
[[nodiscard]] inline LabelledDrive build_labelled_dataset(const kitti::RawDrive& drive, const DriveObjects& objects,
                                                          const LabelBuildConfig& config,
                                                          const std::function<void(std::size_t, std::size_t)>& progress = {}) {
    if (config.gap < 1) throw InvalidArgument("label: the frame gap must be >= 1, got " + std::to_string(config.gap));
    config.margin.validate();
    if (objects.by_frame.size() != drive.size())
        throw InvalidArgument("label: the objects were built for another drive (frame counts differ)");
    const SequenceDetections detections(objects.by_frame, drive.camera(), config.detector);
    std::vector<ObjectLabelCounts> tracks;  // none when detected: the per-object counts are by detector track
    if (!detections.active())
        for (const auto& t : objects.tracks) {
            ObjectLabelCounts oc;
            oc.track_id = t.track_id;
            oc.object_class = t.object_class;
            oc.moving = t.moving;
            oc.median_speed_mps = t.median_speed_mps;
            tracks.push_back(oc);
        }
    LabelledDrive out = build_labelled_pairs(
        drive.size(), drive.camera(), drive.drive, tracks, config, [&](std::size_t t) { return opencv::read_stereo_pair(drive.image_files(t)); },
        [&](std::size_t a, std::size_t b) { return drive.relative_motion(a, b); },
        [&](std::size_t t0, std::size_t t, const RigidMotion& motion, const Correspondence& c) {
            return detections.label(
                label_correspondence(drive.camera(), motion, objects.by_frame[t0], objects.by_frame[t], c, config.margin), c, t);
        },
        progress);
    out.summary.detector = detections.stats();
    return out;
}

}  // namespace mlpslam::label
