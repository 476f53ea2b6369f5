// mlpslam label (--kitti-raw DATE_DIR --drive DRIVE | --kitti-odom ROOT --seq NN) --out CSV [--gap K]
//               [--features N] [--moving-speed MPS] [--sigma-disparity PX] [--detector noisy ...] [--json]
// Builds the labelled feature-point CSV of a KITTI raw drive from its 3-D tracklet boxes
// (kitti/labeller.hpp), or of a simulated sequence in the odometry layout from its object-id
// images and tracking labels (kitti/sim_labeller.hpp). With --detector noisy the rows are those
// the detector stand-in's boxes hold, grouped by them (label/detected_labels.hpp).

#include "mlpslam/cli.hpp"
#include "mlpslam/detector_options.hpp"

#include <mlpslam/label/labeller.hpp>
#include <mlpslam/label/sim_labeller.hpp>
#include <mlpslam/label/tracklet_objects.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/statistics.hpp>

#include <iomanip>
#include <memory>
#include <ostream>

namespace mlpslam::cli {
namespace {

struct LabelOptions {
    std::string kitti_raw;
    std::string drive;
    std::string kitti_odom;
    std::string seq;
    std::string out;
    int gap = 1;
    int features = 3000;
    double moving_speed_mps = 2.0;
    double sigma_disparity_px = label::LabelMarginConfig{}.sigma_disparity_px;
    double sigma_count = label::LabelMarginConfig{}.sigma_count;
    double min_margin_m = label::LabelMarginConfig{}.min_margin_m;
    DetectorOptions detector;
    bool json = false;
};

nlohmann::json summary_json(const label::LabelSummary& s, const LabelOptions& o) {
    nlohmann::json objects = nlohmann::json::array();
    std::map<std::string, std::pair<std::size_t, std::size_t>> per_class;  // class -> (static, dynamic)
    for (const auto& [id, c] : s.objects) {
        objects.push_back({{"track", id},
                           {"object", std::string(to_string(c.object_class))},
                           {"moving", c.moving},
                           {"median_speed_mps", c.median_speed_mps},
                           {"dynamic", c.dynamic},
                           {"ambiguous", c.ambiguous},
                           {"static_object", c.static_object},
                           {"background", c.background},
                           {"dynamic_motion_below_1px", c.dynamic_motion_below_1px}});
        auto& pc = per_class[std::string(to_string(c.object_class))];
        pc.first += c.static_object + c.background;
        pc.second += c.dynamic;
    }
    nlohmann::json classes = nlohmann::json::object();
    for (const auto& [name, sd] : per_class) classes[name] = {{"static", sd.first}, {"dynamic", sd.second}};
    return {{"out", o.out},
            {"drive", o.kitti_odom.empty() ? o.drive : o.seq},
            {"gap", s.gap},
            {"features", o.features},
            {"moving_speed_mps", o.moving_speed_mps},
            {"sigma_disparity_px", o.sigma_disparity_px},
            {"frame_pairs", s.frame_pairs},
            {"correspondences", s.correspondences},
            {"outside_boxes", s.outside_boxes},
            {"skipped_no_depth", s.no_depth},
            {"skipped_no_previous_box", s.no_previous_box},
            {"skipped_behind_camera", s.behind_camera},
            {"skipped_duplicates", s.duplicate_matches},
            {"rows", s.rows},
            {"static", s.statics},
            {"dynamic", s.dynamic},
            {"background", s.background},
            {"static_object", s.static_object},
            {"ambiguous", s.ambiguous},
            {"dynamic_motion_below_1px", s.dynamic_motion_below_1px},
            {"dynamic_observable", s.dynamic_observable},
            {"classes", classes},
            {"objects", objects},
            {"median_extraction_ms", median_of(s.extraction_ms)},
            {"median_stereo_ms", median_of(s.stereo_ms)},
            {"median_temporal_ms", median_of(s.temporal_ms)},
            {"detector", o.detector.config.kind == DetectorKind::Noisy ? o.detector.json(s.detector)
                                                                        : nlohmann::json{{"kind", "ideal"}}}};
}

void run_label(Context& context, const LabelOptions& o) {
    const bool raw = !o.kitti_raw.empty() || !o.drive.empty();
    const bool odom = !o.kitti_odom.empty() || !o.seq.empty();
    if (raw == odom || (raw && (o.kitti_raw.empty() || o.drive.empty())) || (odom && (o.kitti_odom.empty() || o.seq.empty())))
        throw InvalidArgument("label: give either --kitti-raw DATE_DIR --drive DRIVE (a KITTI raw drive) or --kitti-odom ROOT "
                              "--seq NN (a simulated sequence)");
    check_output(o.out, "--out");
    label::LabelBuildConfig config;
    config.gap = o.gap;
    config.frontend.features = o.features;
    config.margin.sigma_disparity_px = o.sigma_disparity_px;
    config.margin.sigma_count = o.sigma_count;
    config.margin.min_margin_m = o.min_margin_m;
    config.detector = o.detector.config;
    if (o.features < 1) throw InvalidArgument("--features must be >= 1");
    label::LabelledDrive result;
    if (raw) {
        const kitti::RawDrive drive = kitti::load_raw_drive(o.kitti_raw, o.drive);
        const label::DriveObjects objects = label::load_drive_objects(drive, o.moving_speed_mps);
        Progress progress(context, "label " + drive.drive, drive.size());
        result = label::build_labelled_dataset(drive, objects, config, [&](std::size_t done, std::size_t) { progress.update(done); });
        progress.finish();
    } else {
        const kitti::OdometrySequence seq = kitti::load_odometry_sequence(o.kitti_odom, o.seq);
        const kitti::TrackingLabels labels = kitti::read_tracking_labels(seq.sequence_dir / "labels.txt");
        Progress progress(context, "label " + seq.name, seq.size());
        result = label::build_simulated_labelled_dataset(seq, labels, config,
                                                         [&](std::size_t done, std::size_t) { progress.update(done); });
        progress.finish();
    }
    write_labelled_csv(o.out, result.dataset);
    const label::LabelSummary& s = result.summary;
    if (o.json) {
        print_json(context, summary_json(s, o));
        return;
    }
    auto& out = context.out;
    out << o.out << ": " << s.rows << " in-box points from " << s.frame_pairs << " frame pairs (gap " << s.gap << ", "
        << o.features << " ORB features)\n";
    out << "  dynamic " << s.dynamic << " (ambiguous " << s.ambiguous << ", motion_px < 1: " << s.dynamic_motion_below_1px
        << ", observable = motion_px >= 1 and not ambiguous: " << s.dynamic_observable << ")\n";
    out << "  static  " << s.statics << " (background " << s.background << ", inside parked objects " << s.static_object
        << ")\n";
    out << "  skipped: no depth " << s.no_depth << ", moving object without a box at t-K " << s.no_previous_box
        << ", behind camera " << s.behind_camera << ", duplicate keypoint or pixel " << s.duplicate_matches
        << "; matches outside every box " << s.outside_boxes << " of "
        << s.correspondences << "\n";
    if (o.detector.config.kind == DetectorKind::Noisy) out << "  detector: " << o.detector.json(s.detector).dump() << '\n';
    out << (o.detector.config.kind == DetectorKind::Noisy ? "  per detector track:\n" : "  per object:\n");
    out << "    track  object    moving  speed_mps  dynamic  ambiguous  motion<1px  static_obj  background\n";
    for (const auto& [id, c] : s.objects) {
        out << "    " << std::setw(5) << id << "  " << std::left << std::setw(8) << to_string(c.object_class) << std::right
            << "  " << std::setw(6) << (c.moving ? "yes" : "no") << "  " << std::setw(9) << std::fixed
            << std::setprecision(2) << c.median_speed_mps << "  " << std::setw(7) << c.dynamic << "  " << std::setw(9)
            << c.ambiguous << "  " << std::setw(10) << c.dynamic_motion_below_1px << "  " << std::setw(10)
            << c.static_object << "  " << std::setw(10) << c.background << '\n';
    }
    out << "  frontend median ms: extraction " << std::setprecision(1) << median_of(s.extraction_ms) << ", stereo "
        << median_of(s.stereo_ms) << ", temporal " << median_of(s.temporal_ms) << '\n';
}

const Register label_command{"label", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<LabelOptions>();
    auto* cmd = app.add_subcommand(
        "label", "Build the labelled feature-point CSV of a KITTI raw drive (3-D boxes) or a simulated sequence (object ids)");
    cmd->add_option("--kitti-raw", o->kitti_raw, "KITTI raw date folder (holds calib_*.txt and the drive)");
    cmd->add_option("--drive", o->drive, "Drive folder name or number (2011_09_26_drive_0001_sync or 0001)");
    cmd->add_option("--kitti-odom", o->kitti_odom, "Root of a simulated sequence in the odometry layout (mlpslam simulate --out)");
    cmd->add_option("--seq", o->seq, "Sequence name under ROOT/sequences/ (with labels.txt and object_id/)");
    cmd->add_option("--out", o->out, "Output CSV")->required();
    cmd->add_option("--gap", o->gap, "Frame gap K: pairs (t-K, t)")
        ->capture_default_str()
        ->check(CLI::Range(1, static_cast<int>(limits::kMaxFrames)));
    cmd->add_option("--features", o->features, "ORB features per image")
        ->capture_default_str()
        ->check(CLI::Range(1, static_cast<int>(limits::kMaxPointsPerFrame)));
    cmd->add_option("--moving-speed", o->moving_speed_mps,
                    "KITTI raw: a track moves when its median world speed exceeds this (m/s); simulated: the labels' moving flags")
        ->capture_default_str()
        ->check(finite_non_negative());
    cmd->add_option("--sigma-disparity", o->sigma_disparity_px, "Disparity noise sigma_d of the depth margin (px)")
        ->capture_default_str()
        ->check(finite_non_negative());
    cmd->add_option("--margin-sigmas", o->sigma_count, "k: depth margin = max(m0, k z^2/bf sigma_d)")
        ->capture_default_str()
        ->check(finite_non_negative());
    cmd->add_option("--min-margin", o->min_margin_m, "m0: margin on every box face (m)")
        ->capture_default_str()
        ->check(finite_non_negative());
    o->detector.add(cmd, "the rows the detector stand-in's boxes hold, grouped by them; the labels stay the truth");
    cmd->add_flag("--json", o->json, "Print the counts as one JSON object");
    cmd->callback([&context, o] {
        o->detector.resolve();
        run_label(context, *o);
    });
}};

}  // namespace
}  // namespace mlpslam::cli
