// mlpslam eval --gt POSES --est POSES [--format kitti|tum] [--align se3|sim3|none] [--rpe-step N] [--json]:
// trajectory accuracy of an estimate against ground truth (ATE, RPE, KITTI t_err / r_err).

#include "mlpslam/cli.hpp"

#include <mlpslam/error.hpp>
#include <mlpslam/eval/trajectory.hpp>
#include <mlpslam/io/trajectory_files.hpp>
#include <mlpslam/limits.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace mlpslam::cli {
namespace {

struct EvalOptions {
    std::string gt;
    std::string est;
    std::string format = "kitti";
    std::string align = "se3";
    std::size_t rpe_step = 1;
    double max_time_difference_s = 0.02;
    bool json = false;
};

void run_eval(Context& context, const EvalOptions& o) {
    std::vector<RigidMotion> gt, est;
    if (o.format == "kitti") {
        gt = read_kitti_poses(o.gt);
        est = read_kitti_poses(o.est);
        if (gt.size() != est.size())
            throw DataError(o.est, 0,
                            "has " + std::to_string(est.size()) + " poses but the ground truth " + o.gt + " has " +
                                std::to_string(gt.size()) + " (KITTI poses are compared frame by frame)");
    } else {
        const auto tgt = read_tum_trajectory(o.gt);
        const auto test = read_tum_trajectory(o.est);
        const auto pairs = associate_by_timestamp(tgt, test, o.max_time_difference_s);
        if (pairs.size() < 2)
            throw DataError(o.est, 0,
                            "only " + std::to_string(pairs.size()) + " of its " + std::to_string(test.size()) +
                                " timestamps match a ground-truth timestamp of " + o.gt + " within " +
                                std::to_string(o.max_time_difference_s) + " s");
        for (const auto& [g, e] : pairs) {
            gt.push_back(tgt[g].pose);
            est.push_back(test[e].pose);
        }
    }
    TrajectoryEvaluationOptions options;
    options.rpe_step = o.rpe_step;
    options.alignment = o.align == "sim3" ? TrajectoryAlignment::Sim3
                        : o.align == "none" ? TrajectoryAlignment::None
                                            : TrajectoryAlignment::SE3;
    if (options.rpe_step >= gt.size())
        throw DataError(o.est, 0, "--rpe-step " + std::to_string(options.rpe_step) + ": no pair of poses is that many frames apart (" +
                                      std::to_string(gt.size()) + " poses compared)");
    const TrajectoryEvaluation r = evaluate_trajectory(gt, est, options);
    const bool finite = std::isfinite(r.ate_rmse_m) && std::isfinite(r.rpe.translation_rmse_m) &&
                        std::isfinite(r.rpe.rotation_rmse_deg) && std::isfinite(r.alignment.scale) &&
                        (!r.kitti || (std::isfinite(r.kitti->translation_pct) && std::isfinite(r.kitti->rotation_deg_per_100m)));
    if (!finite)
        throw DataError(o.est, 0, "the errors against " + o.gt + " are not finite numbers (ATE " +
                                      detail::number_text(r.ate_rmse_m) + " m): poses too large or degenerate to compare");
    if (o.json) {
        nlohmann::json j{{"gt", o.gt},
                         {"est", o.est},
                         {"format", o.format},
                         {"align", o.align},
                         {"frames", r.frames},
                         {"ate_rmse_m", r.ate_rmse_m},
                         {"rpe_step", o.rpe_step},
                         {"rpe_trans_m", r.rpe.translation_rmse_m},
                         {"rpe_rot_deg", r.rpe.rotation_rmse_deg},
                         {"t_err_pct", nullptr},
                         {"r_err_deg_per_100m", nullptr}};
        if (r.kitti) {
            j["t_err_pct"] = r.kitti->translation_pct;
            j["r_err_deg_per_100m"] = r.kitti->rotation_deg_per_100m;
            j["kitti_segments"] = r.kitti->segments;
        }
        if (options.alignment == TrajectoryAlignment::Sim3) j["scale"] = r.alignment.scale;
        print_json(context, j);
        return;
    }
    auto& out = context.out;
    out << "frames: " << r.frames << '\n';
    out << "ate_rmse_m: " << r.ate_rmse_m << " (alignment " << o.align << ")\n";
    out << "rpe_trans_m: " << r.rpe.translation_rmse_m << " (step " << o.rpe_step << ")\n";
    out << "rpe_rot_deg: " << r.rpe.rotation_rmse_deg << '\n';
    if (r.kitti) {
        out << "t_err_pct: " << r.kitti->translation_pct << '\n';
        out << "r_err_deg_per_100m: " << r.kitti->rotation_deg_per_100m << " (" << r.kitti->segments << " segments)\n";
    } else {
        out << "t_err_pct: n/a (path shorter than 100 m)\n";
        out << "r_err_deg_per_100m: n/a\n";
    }
    if (options.alignment == TrajectoryAlignment::Sim3) out << "scale: " << r.alignment.scale << '\n';
}

const Register eval_command{"eval", [](CLI::App& app, Context& context) {
    auto options = std::make_shared<EvalOptions>();
    auto* eval = app.add_subcommand("eval", "Trajectory accuracy: ATE, RPE and KITTI t_err / r_err of an estimate");
    eval->add_option("--gt", options->gt, "Ground-truth poses (camera-to-world)")->required();
    eval->add_option("--est", options->est, "Estimated poses (camera-to-world)")->required();
    eval->add_option("--format", options->format,
                     "kitti: 12 numbers per line, frame by frame; tum: 'time tx ty tz qx qy qz qw', associated by time")
        ->check(CLI::IsMember({"kitti", "tum"}))
        ->capture_default_str();
    eval->add_option("--align", options->align, "Alignment of the estimate: se3 (rigid), sim3 (with scale) or none")
        ->check(CLI::IsMember({"se3", "sim3", "none"}))
        ->capture_default_str();
    eval->add_option("--rpe-step", options->rpe_step, "Frame step of the relative pose error")
        ->check(CLI::Range(std::size_t{1}, limits::kMaxFrames))
        ->capture_default_str();
    eval->add_option("--max-time-difference", options->max_time_difference_s,
                     "TUM: largest timestamp difference of an associated pair, seconds")
        ->check(finite_positive())
        ->capture_default_str();
    eval->add_flag("--json", options->json, "Print one JSON object");
    eval->callback([&context, options] { run_eval(context, *options); });
}};

}  // namespace
}  // namespace mlpslam::cli
