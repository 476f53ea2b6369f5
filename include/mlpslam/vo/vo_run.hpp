#pragma once
/// @file vo/vo_run.hpp
/// The paper's pipeline over a sequence in one call: builds the classifier of a mode (the MLP
/// from its weights, or a rule fitted on a labelled CSV), the FilterPipeline, the pose solver
/// and the visual odometry, and runs it with run_sequence. `mlpslam run` and `mlpslam demo` are
/// this function and a printout. Part of mlpslam::opencv.

#include <mlpslam/baselines/rules.hpp>
#include <mlpslam/detection/stand_in.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/map/bundle_window.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pose.hpp>
#include <mlpslam/vo/detector.hpp>
#include <mlpslam/vo/local_map_vo.hpp>
#include <mlpslam/vo/run.hpp>
#include <mlpslam/vo/sequence.hpp>
#include <mlpslam/vo/stereo_vo.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace mlpslam::vo {

/// Which tracker a run uses.
enum class TrackerKind : std::uint8_t {
    LocalMap,      ///< vo::LocalMapVo: tracking against a local map, local BA when the build has an adjuster
    FrameToFrame,  ///< vo::StereoVo: frame to frame
};

/// The tracker names, in TrackerKind order (the command line's spelling).
inline constexpr std::array<std::string_view, 2> kTrackerNames{"map", "frame"};

/// Name of a tracker.
[[nodiscard]] constexpr std::string_view to_string(TrackerKind k) noexcept {
    return kTrackerNames[static_cast<std::size_t>(k)];
}

/// Parses a tracker name; nullopt for anything else.
[[nodiscard]] constexpr std::optional<TrackerKind> parse_tracker_kind(std::string_view s) noexcept {
    for (std::size_t k = 0; k < kTrackerNames.size(); ++k)
        if (kTrackerNames[k] == s) return static_cast<TrackerKind>(k);
    return std::nullopt;
}

/// How the local map treats stereo keypoints beyond its close range (35 baselines).
enum class FarObservations {
    /// Mono until the map's own check finds this run's far disparities unbiased, then stereo
    /// (map/far_stereo_check.hpp; back to mono if they stop agreeing).
    Checked,
    Mono,    ///< mono observations all run (LocalMapConfig::far_observations_mono, no check)
    Stereo,  ///< stereo observations all run (ORB-SLAM2's code)
};

/// The FarObservations names, in order (the command line's spelling).
inline constexpr std::array<std::string_view, 3> kFarObservationNames{"auto", "mono", "stereo"};

[[nodiscard]] constexpr std::string_view to_string(FarObservations f) noexcept {
    return kFarObservationNames[static_cast<std::size_t>(f)];
}

/// Parses a FarObservations name; nullopt for anything else.
[[nodiscard]] constexpr std::optional<FarObservations> parse_far_observations(std::string_view s) noexcept {
    for (std::size_t k = 0; k < kFarObservationNames.size(); ++k)
        if (kFarObservationNames[k] == s) return static_cast<FarObservations>(k);
    return std::nullopt;
}

/// What to run over a sequence.
struct VoRunConfig {
    /// The filter mode (pipeline/modes.hpp); a rule mode fits its rule on `fit_on`.
    FilterMode mode = FilterMode::Full;
    std::filesystem::path model;   ///< MLP weights for mlp and full
    std::optional<MlpModel> weights;  ///< MLP weights in memory (an embedded default), used when `model` is empty
    std::filesystem::path fit_on;  ///< labelled CSV whose first training split fits a rule
    int features = 2000;           ///< ORB features per image
    double max_depth_m = 0.0;      ///< farthest stereo depth (0: a disparity of 1 px)
    std::uint64_t seed = 0;        ///< seed of the RANSAC initialiser
    /// Where the boxes come from: the sequence's own (Ideal) or the detector stand-in over them
    /// (Noisy: NoisyDetector + SortTracker, docs/detection.md).
    DetectorStandInConfig detector;
    /// See docs/local_map.md for the numbers behind the default.
    TrackerKind tracker = TrackerKind::LocalMap;
    /// 1: everything on the caller's thread (the two images extracted one after the other, local
    /// BA inline after each keyframe): the same bytes every run. 2: the right image extracted on
    /// a second thread and local BA on a thread of its own (LocalMapVoConfig::
    /// background_bundle_adjustment), so no frame waits for BA; the trajectory then varies a
    /// little from run to run. `mlpslam run` and the demo use 2, tests and the suite 1.
    int threads = 1;
    /// The local map culls redundant keyframes (LocalMapTrackerConfig::culling, ORB-SLAM2's rule).
    bool cull_keyframes = false;
    /// The local map fuses each new keyframe's points with its neighbours' (LocalMapTrackerConfig::
    /// fusion, ORB-SLAM2's SearchInNeighbors): what culling needs to find redundant keyframes.
    bool fuse_points = false;
    /// Far stereo keypoints in the local map's pose and BA (docs/local_map.md "Far points").
    FarObservations far_observations = FarObservations::Checked;
    /// Evidence over time (stages/dynamic_belief.hpp): on in `full` unless belief.enabled says
    /// otherwise, off in the other modes unless it says true.
    DynamicBeliefConfig belief;

    /// @throws InvalidArgument for a rule mode without a CSV to fit on, an MLP mode without a
    /// model, features out of [100, 100000], a negative or non-finite depth, a bad detector or
    /// belief configuration, or the belief in a mode without a classifier.
    void validate() const {
        detector.validate();
        const std::string name(to_string(mode));
        if (rule_of(mode) && fit_on.empty())
            throw InvalidArgument("mode '" + name + "' needs a labelled CSV to fit the rule on (--fit-on: its training split fits it)");
        if (uses_mlp(mode) && model.empty() && !weights)
            throw InvalidArgument("mode '" + name + "' needs MLP weights (--model, see mlpslam train)");
        if (features < 100 || features > 100000)
            throw InvalidArgument("features per image " + std::to_string(features) + " is outside [100, 100000]");
        if (!(max_depth_m >= 0.0) || max_depth_m == std::numeric_limits<double>::infinity())
            throw InvalidArgument("max depth " + std::to_string(max_depth_m) + " m is not finite and >= 0");
        if (threads != 1 && threads != 2) throw InvalidArgument("threads " + std::to_string(threads) + " is not 1 or 2");
        belief.validate();
        check_evidence_setting(mode, belief.enabled);
    }
};

/// A run and how its classifier came to be.
struct VoRun {
    SequenceRun run;
    /// For a rule: its accuracy on the test split of the CSV it was fitted on.
    std::optional<double> rule_test_accuracy;
    DetectorStandInStats detector;  ///< what the detector stand-in did (Ideal: the boxes counted)
};

/// Where the classifier of a mode comes from (the fields of VoRunConfig that say it).
struct ModeClassifierSource {
    FilterMode mode = FilterMode::Full;
    std::filesystem::path model;      ///< MLP weights for mlp and full
    std::optional<MlpModel> weights;  ///< weights in memory, used when `model` is empty
    std::filesystem::path fit_on;     ///< labelled CSV whose first training split fits a rule
};

/// Builds the classifier a mode judges with and hands it to `use`: the MLP from its weights
/// (MlpBatchClassifier), a rule fitted on the first balanced training split of `fit_on`
/// (ambiguous rows and dynamic rows under 1 px of motion left out, as Table 1), or NoClassifier
/// for the modes without one. Every host of the pipeline (run_vo, the ORB-SLAM2 example) builds
/// it here. Returns the rule's accuracy on the test split of its CSV (nullopt for the others).
/// @throws InvalidArgument for an MLP mode without weights or a rule mode without a CSV;
/// DataError from the model or the CSV.
template <class Use>
std::optional<double> with_mode_classifier(const ModeClassifierSource& source, Use&& use) {
    const std::string name(to_string(source.mode));
    if (const std::optional<Rule> rule = rule_of(source.mode)) {
        if (source.fit_on.empty()) throw InvalidArgument("mode '" + name + "' needs a labelled CSV to fit the rule on");
        eval::ProtocolConfig pc;
        pc.filter.drop_ambiguous = true;
        pc.filter.min_motion_px = 1.0;
        pc.first_seed = 1;
        const eval::EvalData data = eval::EvalData::load(source.fit_on);
        const eval::EvalProtocol protocol(data, pc);
        std::optional<double> accuracy;
        std::visit(
            [&](auto classifier) {
                const eval::MethodRun fitted = eval::run_method(classifier, protocol.parts(0), eval::RunOptions{false, false});
                accuracy = fitted.confusion.accuracy();
                use(std::move(classifier));
            },
            make_rule(*rule, error_scaling(FeatureScaling::Log1p)));
        return accuracy;
    }
    if (uses_mlp(source.mode)) {
        if (source.model.empty() && !source.weights) throw InvalidArgument("mode '" + name + "' needs MLP weights");
        use(MlpBatchClassifier(source.model.empty() ? *source.weights : load_mlp(source.model)));
        return std::nullopt;
    }
    use(NoClassifier{});
    return std::nullopt;
}

namespace detail {

template <class Classifier, class Adjuster>
SequenceRun run_vo_with(const StereoSequence& sequence, const VoRunConfig& config, Classifier classifier,
                        const RunOptions& options, Adjuster& adjuster) {
    PipelineConfig pc;
    pc.mode = config.mode;
    RobustPoseSolverConfig solver_config;
    solver_config.ransac.seed = config.seed;
    FilterPipeline pipeline(pc, std::move(classifier), RobustPoseSolver(solver_config), DynamicBelief(config.belief));
    vo::StereoVoConfig vc;
    vc.frontend.features = config.features;
    vc.frontend.max_depth_m = static_cast<float>(config.max_depth_m);
    vc.frontend.parallel_extraction = config.threads > 1;
    if (config.tracker == TrackerKind::FrameToFrame) {
        vo::StereoVo vo(sequence.camera, vc, std::move(pipeline));
        return run_sequence(sequence, vo, options);
    }
    vo::LocalMapVoConfig mc;
    mc.vo = vc;
    mc.background_bundle_adjustment = config.threads > 1;
    // A live feed (frames at the camera's rate) interrupts a BA still running when the next
    // keyframe comes, as ORB-SLAM2; an offline run waits for it and keeps inline BA's map.
    mc.map.interrupt_background_ba = options.rate_hz > 0;
    mc.map.culling.enabled = config.cull_keyframes;
    mc.map.fusion.enabled = config.fuse_points;
    mc.map.map.far_observations_mono = config.far_observations != FarObservations::Stereo;
    mc.map.far_check.enabled = config.far_observations == FarObservations::Checked;
    vo::LocalMapVo vo(sequence.camera, mc, std::move(pipeline), std::move(adjuster));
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
    const FilterMode mode = config.mode;
    if (uses_boxes(mode) && !sequence.has_boxes())
        throw InvalidArgument("mode '" + std::string(to_string(mode)) + "' needs object boxes, and " + sequence.name +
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
    out.rule_test_accuracy = with_mode_classifier(ModeClassifierSource{mode, config.model, config.weights, config.fit_on},
                                                  [&](auto classifier) {
                                                      out.run = detail::run_vo_with(seq, config, std::move(classifier),
                                                                                    options, adjuster);
                                                  });
    return out;
}

}  // namespace mlpslam::vo
