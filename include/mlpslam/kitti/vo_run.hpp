#pragma once
/// @file kitti/vo_run.hpp
/// The paper's pipeline over a sequence in one call: builds the classifier of a mode (the MLP
/// from its weights, or a rule fitted on a labelled CSV), the FilterPipeline, the pose solver
/// and the visual odometry, and runs it with run_sequence. `mlpslam run` and `mlpslam demo` are
/// this function and a printout. Part of mlpslam::opencv.

#include <mlpslam/baselines.hpp>
#include <mlpslam/detection/stand_in.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/kitti/detector.hpp>
#include <mlpslam/kitti/run.hpp>
#include <mlpslam/kitti/sequence.hpp>
#include <mlpslam/map/bundle_window.hpp>
#include <mlpslam/mlp_batch.hpp>
#include <mlpslam/mlp_io.hpp>
#include <mlpslam/opencv/local_map_vo.hpp>
#include <mlpslam/opencv/stereo_vo.hpp>
#include <mlpslam/pipeline.hpp>
#include <mlpslam/pose.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace mlpslam::kitti {

/// The rules a run can put in the classifier's place (FilterMode::Full with that rule).
inline constexpr std::array<std::string_view, 3> kRunRules{"epipolar", "pointslot", "cfp"};

/// Every --mode name a run accepts, for messages.
inline constexpr std::string_view kRunModeNames = "none, oracle, boxdrop, boxes, mlp, full, epipolar, pointslot, cfp";

/// What to run over a sequence.
struct VoRunConfig {
    /// A FilterMode name (none, oracle, boxdrop, boxes, mlp, full) or a rule (epipolar,
    /// pointslot, cfp: the full pipeline with that rule as the classifier).
    std::string mode = "full";
    std::filesystem::path model;   ///< MLP weights for mlp and full
    std::optional<MlpModel> weights;  ///< MLP weights in memory (an embedded default), used when `model` is empty
    std::filesystem::path fit_on;  ///< labelled CSV whose first training split fits a rule
    int features = 2000;           ///< ORB features per image
    double max_depth_m = 0.0;      ///< farthest stereo depth (0: a disparity of 1 px)
    std::uint64_t seed = 0;        ///< seed of the RANSAC initialiser
    /// Where the boxes come from: the sequence's own (Ideal) or the detector stand-in over them
    /// (Noisy: NoisyDetector + SortTracker, docs/detection.md).
    DetectorStandInConfig detector;
    /// "map": opencv::LocalMapVo (tracking against a local map, the filters deciding the map
    /// points; local BA when the build has an adjuster); "frame": opencv::StereoVo (frame to
    /// frame). See docs/local_map.md for the numbers behind the default.
    std::string tracker = "map";

    /// The rule named by `mode`, or empty.
    [[nodiscard]] std::string_view rule() const noexcept {
        for (std::string_view r : kRunRules)
            if (mode == r) return r;
        return {};
    }
    /// The pipeline's mode (Full for a rule); nullopt for an unknown name.
    [[nodiscard]] std::optional<FilterMode> filter_mode() const noexcept {
        return rule().empty() ? parse_filter_mode(mode) : std::optional<FilterMode>(FilterMode::Full);
    }

    /// @throws InvalidArgument for an unknown mode, a classifier mode without a model, a rule
    /// without --fit-on, features out of [100, 100000], a negative or non-finite depth, or a bad
    /// detector configuration.
    void validate() const {
        detector.validate();
        const auto m = filter_mode();
        if (!m) throw InvalidArgument("unknown mode '" + mode + "' (" + std::string(kRunModeNames) + ")");
        if (!rule().empty() && fit_on.empty())
            throw InvalidArgument("mode '" + mode +
                                  "' needs a labelled CSV to fit the rule on (--fit-on: its training split fits it)");
        if (rule().empty() && uses_classifier(*m) && model.empty() && !weights)
            throw InvalidArgument("mode '" + mode + "' needs MLP weights (--model, see mlpslam train)");
        if (features < 100 || features > 100000)
            throw InvalidArgument("features per image " + std::to_string(features) + " is outside [100, 100000]");
        if (tracker != "map" && tracker != "frame")
            throw InvalidArgument("unknown tracker '" + tracker + "' (map, frame)");
        if (!(max_depth_m >= 0.0) || max_depth_m == std::numeric_limits<double>::infinity())
            throw InvalidArgument("max depth " + std::to_string(max_depth_m) + " m is not finite and >= 0");
    }
};

/// A run and how its classifier came to be.
struct VoRun {
    SequenceRun run;
    /// For a rule: its accuracy on the test split of the CSV it was fitted on.
    std::optional<double> rule_test_accuracy;
    DetectorStandInStats detector;  ///< what the detector stand-in did (Ideal: the boxes counted)
};

namespace detail {

template <class Classifier, class Adjuster>
SequenceRun run_vo_with(const StereoSequence& sequence, const VoRunConfig& config, FilterMode mode,
                        Classifier classifier, const RunOptions& options, Adjuster& adjuster) {
    PipelineConfig pc;
    pc.mode = mode;
    RobustPoseSolverConfig solver_config;
    solver_config.ransac.seed = config.seed;
    FilterPipeline pipeline(pc, std::move(classifier), RobustPoseSolver(solver_config));
    opencv::StereoVoConfig vc;
    vc.frontend.features = config.features;
    vc.frontend.max_depth_m = static_cast<float>(config.max_depth_m);
    if (config.tracker == "frame") {
        opencv::StereoVo vo(sequence.camera, vc, std::move(pipeline));
        return run_sequence(sequence, vo, options);
    }
    opencv::LocalMapVoConfig mc;
    mc.vo = vc;
    opencv::LocalMapVo vo(sequence.camera, mc, std::move(pipeline), std::move(adjuster));
    return run_sequence(sequence, vo, options);
}

}  // namespace detail

/// Runs `config` over `sequence`: validates the configuration against the sequence first (a
/// mode with boxes needs a sequence with boxes), then loads the model or fits the rule (on the
/// first balanced training split of `fit_on`, ambiguous rows and dynamic rows under 1 px of
/// motion left out, as Table 1), then tracks every frame.
/// The local-map tracker adjusts its windows with `adjuster` (CeresLocalBundleAdjuster from
/// mlpslam/ceres/local_ba.hpp in a build with Ceres; NoBundleAdjustment: no local BA).
/// @throws InvalidArgument for a configuration the sequence cannot serve; DataError from the
/// model, the CSV and the images.
template <LocalBundleAdjuster Adjuster = NoBundleAdjustment>
[[nodiscard]] VoRun run_vo(const StereoSequence& sequence, const VoRunConfig& config, const RunOptions& options = {},
                           Adjuster adjuster = {}) {
    config.validate();
    const FilterMode mode = *config.filter_mode();
    if (uses_boxes(mode) && !sequence.has_boxes())
        throw InvalidArgument("mode '" + config.mode + "' needs object boxes, and " + sequence.name +
                              " has none (modes without boxes: none, mlp)");
    VoRun out;
    // the boxes the run sees: a copy of the sequence with the stand-in's boxes when Noisy
    std::optional<StereoSequence> detected;
    if (config.detector.kind == DetectorKind::Noisy && sequence.has_boxes()) {
        detected = sequence;
        out.detector = apply_detector(*detected, config.detector);
    } else {
        out.detector = apply_detector_counts(sequence);
    }
    const StereoSequence& seq = detected ? *detected : sequence;
    const std::string_view rule = config.rule();
    if (!rule.empty()) {
        eval::ProtocolConfig pc;
        pc.filter.drop_ambiguous = true;
        pc.filter.min_motion_px = 1.0;
        pc.first_seed = 1;
        const eval::EvalData data = eval::EvalData::load(config.fit_on);
        const eval::EvalProtocol protocol(data, pc);
        const ErrorScaling scaling = error_scaling(FeatureScaling::Log1p);
        auto fit_and_run = [&](auto classifier) {
            const eval::MethodRun fitted =
                eval::run_method(classifier, protocol.parts(0), eval::RunOptions{false, false});
            out.rule_test_accuracy = fitted.confusion.accuracy();
            out.run = detail::run_vo_with(seq, config, mode, std::move(classifier), options, adjuster);
        };
        if (rule == "epipolar")
            fit_and_run(EpipolarOnly(scaling));
        else if (rule == "pointslot")
            fit_and_run(PointSlotLike(scaling));
        else
            fit_and_run(CfpLike(scaling));
    } else if (uses_classifier(mode)) {
        out.run = detail::run_vo_with(seq, config, mode,
                                      MlpBatchClassifier(config.model.empty() ? *config.weights : load_mlp(config.model)),
                                      options, adjuster);
    } else {
        out.run = detail::run_vo_with(seq, config, mode, NoClassifier{}, options, adjuster);
    }
    return out;
}

}  // namespace mlpslam::kitti
