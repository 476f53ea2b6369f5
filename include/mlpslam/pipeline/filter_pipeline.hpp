#pragma once
/// @file pipeline/filter_pipeline.hpp
/// Over 300 lines: the one stage order of every mode, with the hand-over between its stages.
/// FilterPipeline: the one place the stage order of MLP-SLAM lives. Per frame it runs
///   DepthFilter -> coarse pose (Outside + Background) -> ErrorFeatureGenerator with the coarse
///   pose -> classifier on the Candidates -> evidence over time (an EvidenceStage, off by
///   default) -> fine pose from every static point,
/// or the reduced order of a simpler mode (FilterMode), and writes the labels, both motions,
/// inlier counts and per-stage timings.
/// @note The paper's Figure 2 and Eq. (1)-(2) for both poses; docs/architecture.md for the data flow.

#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/pipeline/box_verdicts.hpp>
#include <mlpslam/pipeline/modes.hpp>
#include <mlpslam/stages/box_context.hpp>
#include <mlpslam/stages/depth_filter.hpp>
#include <mlpslam/stages/dynamic_belief.hpp>
#include <mlpslam/stages/error_features.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <chrono>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam {

/// What one FilterPipeline::process call did.
struct FrameReport {
    PoseEstimate coarse;            ///< the coarse pose; equal to `fine` in the one-pose modes
    PoseEstimate fine;              ///< the frame's result: check fine.ok
    StageTimings timings;
    std::size_t points = 0;         ///< correspondences of the frame
    std::size_t coarse_points = 0;  ///< points handed to the coarse pose
    std::size_t fine_points = 0;    ///< points handed to the fine (or only) pose
    std::size_t candidates = 0;     ///< points the classifier judged
    std::size_t dynamic = 0;        ///< points labelled Dynamic (by the classifier or by the mode)
    std::size_t belief_overruled = 0;  ///< candidates whose label the evidence stage changed from the classifier's
    bool errors_from_prior = false; ///< the coarse pose failed, so the errors used the motion prior
};

/// The classifier type of a pipeline whose mode uses none (none, oracle, boxdrop, boxes).
/// FilterPipeline refuses a classifier mode with it.
struct NoClassifier {
    void classify(const PointBatch&, std::span<std::uint8_t>) noexcept {}
};

/// The coarse-to-fine pipeline over one frame at a time. `Classifier` is any BatchClassifier
/// (classify/concepts.hpp: MlpBatchClassifier, EpipolarOnly, PointSlotLike, CfpLike, or yours): it gets
/// the candidates as a PointBatch (raw errors, box context computed over every point of each box,
/// box groups and depths). `Solver` is any PoseSolver (the bundled RobustPoseSolver, or the
/// frontend's own g2o/Ceres one). `Belief` is the EvidenceStage between the classifier and the
/// fine pose (stages/dynamic_belief.hpp): the bundled DynamicBelief acts in `full` and passes the
/// verdicts through in the other modes, unless its config says otherwise. Not thread-safe; a warmed-up pipeline allocates nothing per
/// frame (its buffers only grow).
template <BatchClassifier Classifier, PoseSolver Solver, EvidenceStage Belief = DynamicBelief>
class FilterPipeline {
public:
    /// @throws InvalidArgument for a classifier mode with NoClassifier.
    FilterPipeline(PipelineConfig config, Classifier classifier, Solver solver, Belief belief = Belief{})
        : config_(config), depth_filter_(config.depth_filter), errors_(config.error_features),
          classifier_(std::move(classifier)), solver_(std::move(solver)), belief_(std::move(belief)) {
        if (uses_classifier(config_.mode) && std::same_as<Classifier, NoClassifier>)
            throw InvalidArgument("FilterPipeline: mode '" + std::string(to_string(config_.mode)) +
                                  "' needs a classifier");
    }

    /// Runs the mode's stages on `frame` and writes frame.labels, frame.box_of_point,
    /// frame.errors (in-box points only), frame.coarse_motion and frame.fine_motion. In the
    /// classifier modes each call is one frame of the evidence stage (frame.point_ids,
    /// frame.repeat_of_last_frame). When a pose
    /// fails, its motion in `frame` is the motion prior and the report says so (fine.ok false).
    /// @throws InvalidArgument for Oracle without one ground-truth flag per box.
    const FrameReport& process(FrameData& frame) {
        const auto start = Clock::now();
        frame.prepare();
        const std::size_t n = frame.correspondences.size();
        report_ = FrameReport{};
        report_.points = n;
        use_.assign(n, 0);
        box_verdicts_.clear();
        const FilterMode mode = stage_order(config_.mode);
        const bool boxes = uses_boxes(mode) && !frame.boxes.empty();
        if (!frame.point_ids.empty() && frame.point_ids.size() != n)
            throw InvalidArgument("FilterPipeline: " + std::to_string(frame.point_ids.size()) + " point ids for " +
                                  std::to_string(n) + " correspondences (give one per correspondence, or none)");
        if (mode == FilterMode::Oracle && frame.box_is_moving.size() != frame.boxes.size())
            throw InvalidArgument("FilterPipeline: oracle mode needs a ground-truth moving flag for each of the " +
                                  std::to_string(frame.boxes.size()) + " boxes, got " +
                                  std::to_string(frame.box_is_moving.size()));

        // 1. Which box each point is in, and the DepthFilter labels.
        if (boxes) {
            const auto t = Clock::now();
            depth_filter_.apply(frame.correspondences, frame.boxes, frame.labels, frame.box_of_point);
            report_.timings.depth_filter_ms = ms_since(t);
        } else {
            for (std::size_t i = 0; i < n; ++i) frame.labels[i] = PointLabel::Outside, frame.box_of_point[i] = -1;
        }

        // 2. The mode's labels before any pose.
        switch (mode) {
            case FilterMode::None: break;
            case FilterMode::Oracle:
            case FilterMode::BoxDrop:
                for (std::size_t i = 0; i < n; ++i)
                    frame.labels[i] = in_dropped_box(frame, i) ? PointLabel::Dynamic : PointLabel::Outside;
                break;
            case FilterMode::Boxes:
                for (auto& l : frame.labels)
                    if (l == PointLabel::Candidate) l = PointLabel::Dynamic;
                break;
            case FilterMode::ClassifierOnly:
                for (auto& l : frame.labels) l = PointLabel::Candidate;
                break;
            case FilterMode::Full:
            case FilterMode::Epipolar:
            case FilterMode::PointSlot:
            case FilterMode::Cfp: break;  // stage_order maps the rule modes to Full
        }

        // 3. Coarse pose (classifier modes) or the only pose.
        if (!coarse_to_fine(mode)) {
            for (auto& e : frame.errors) e = ErrorFeature{};  // no errors in these modes (the generator zeroes them otherwise)
            for (std::size_t i = 0; i < n; ++i) use_[i] = is_static(frame.labels[i]) ? 1 : 0;
            report_.fine_points = count(use_);
            if (config_.final_pose == FinalPose::Solve) {
                const auto t = Clock::now();
                report_.fine = solve_pose(frame, frame.motion_prior);
                report_.timings.fine_pose_ms = ms_since(t);
            } else {
                report_.fine.motion = frame.motion_prior;  // the host solves it: not ok, no failure
            }
            report_.coarse = report_.fine;
            report_.coarse_points = report_.fine_points;
            frame.coarse_motion = frame.fine_motion = report_.fine.ok ? report_.fine.motion : frame.motion_prior;
            finish(frame, start);
            return report_;
        }
        for (std::size_t i = 0; i < n; ++i)
            use_[i] = (mode == FilterMode::ClassifierOnly || frame.labels[i] != PointLabel::Candidate) ? 1 : 0;
        report_.coarse_points = count(use_);
        {
            const auto t = Clock::now();
            report_.coarse = solve_pose(frame, frame.motion_prior);
            report_.timings.coarse_pose_ms = ms_since(t);
        }
        report_.errors_from_prior = !report_.coarse.ok;
        frame.coarse_motion = report_.coarse.ok ? report_.coarse.motion : frame.motion_prior;

        // 4. Error features of the candidates with the coarse motion.
        {
            const auto t = Clock::now();
            errors_.process(frame);
            report_.timings.error_features_ms = ms_since(t);
        }

        // 5. Classifier on the candidates, and each box's verdict from its candidates' labels.
        classify_candidates(frame);
        box_verdicts_.tally(frame, batch_.source_index);

        // 6. Fine pose from every static point, from the coarse pose.
        for (std::size_t i = 0; i < n; ++i) use_[i] = is_static(frame.labels[i]) ? 1 : 0;
        report_.fine_points = count(use_);
        if (config_.final_pose == FinalPose::Solve) {
            const auto t = Clock::now();
            report_.fine = solve_pose(frame, frame.coarse_motion);
            report_.timings.fine_pose_ms = ms_since(t);
        } else {
            report_.fine = report_.coarse;  // the host solves the final pose
        }
        frame.fine_motion = report_.fine.ok ? report_.fine.motion : frame.coarse_motion;
        finish(frame, start);
        return report_;
    }

    /// Whether a point the pipeline labelled `label` must stay out of the pose and the map (a
    /// tracker asks this instead of reading the labels itself): everything but the static labels.
    [[nodiscard]] static constexpr bool refuses(PointLabel label) noexcept { return !is_static(label); }

    /// Whether a keypoint at (u, v) that no correspondence of the frame judged (a new keypoint, a
    /// map point's match) must stay out of the pose and the map: in the modes with boxes, when it
    /// lies in a box the mode refuses. Oracle: a truly moving object's box; boxdrop and boxes: any
    /// potentially dynamic class's; the classifier modes: a potentially dynamic class's box whose
    /// candidates of the last process() call were mostly labelled Dynamic, or of which none was
    /// judged (box_verdicts()), so a parked car's new keypoints become map points as its judged
    /// ones do, and a mover's stay out. Given boxes other than those process() last judged (another
    /// frame's, or before the first), the classifier modes refuse every potentially dynamic class's box.
    [[nodiscard]] bool refuses_unjudged(float u, float v, std::span<const ObjectBox> boxes,
                                        std::span<const std::uint8_t> box_is_moving) const noexcept {
        if (!uses_boxes(config_.mode)) return false;
        const bool by_verdict = uses_classifier(config_.mode) && box_verdicts_.tallied(boxes);
        for (std::size_t b = 0; b < boxes.size(); ++b)
            if (boxes[b].box.is_valid() && boxes[b].box.contains(u, v) && refuses_box(boxes[b], b, box_is_moving) &&
                (!by_verdict || box_verdicts_.verdicts()[b].refused()))
                return true;
        return false;
    }

    /// Per box of the last frame, its candidates judged and labelled Dynamic (the classifier
    /// modes; empty in the others and before the first frame).
    [[nodiscard]] std::span<const BoxVerdict> box_verdicts() const noexcept { return box_verdicts_.verdicts(); }

    /// The report of the last process() call.
    [[nodiscard]] const FrameReport& last_report() const noexcept { return report_; }
    [[nodiscard]] const PipelineConfig& config() const noexcept { return config_; }
    [[nodiscard]] Classifier& classifier() noexcept { return classifier_; }
    [[nodiscard]] Solver& solver() noexcept { return solver_; }
    [[nodiscard]] Belief& belief() noexcept { return belief_; }
    /// Whether the evidence stage acts on this pipeline's frames: never in a mode without a
    /// classifier; a stage with enabled(bool) (DynamicBelief) is told the mode's default
    /// (evidence_by_default: on in full), one with enabled() decides alone, one without always
    /// acts. Ask this, not belief().enabled(), which is the stage's own view (alone it acts).
    [[nodiscard]] bool belief_active() const noexcept {
        if (!uses_classifier(config_.mode)) return false;
        if constexpr (requires { belief_.enabled(true); })
            return belief_.enabled(evidence_by_default(config_.mode));
        else if constexpr (requires { belief_.enabled(); })
            return belief_.enabled();
        else
            return true;
    }
    /// DepthFilter's per-box statistics of the last frame (empty in the modes without boxes).
    [[nodiscard]] std::span<const BoxDepthStats> box_stats() const noexcept { return depth_filter_.box_stats(); }

private:
    using Clock = std::chrono::steady_clock;
    [[nodiscard]] static double ms_since(Clock::time_point t) noexcept {
        return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
    }

    // The pose of the points in use_ from `initial`; a solver that can check its result against
    // the measured motion model (RobustPoseSolver) is given it when the frame has one.
    PoseEstimate solve_pose(const FrameData& frame, const RigidMotion& initial) {
        const std::span<const std::uint8_t> use(use_);
        if constexpr (requires { solver_.solve(frame.camera, frame.correspondences, use, initial, &frame.motion_prior); })
            return solver_.solve(frame.camera, frame.correspondences, use, initial,
                                 frame.motion_prior_measured ? &frame.motion_prior : nullptr);
        else
            return solver_.solve(frame.camera, frame.correspondences, use, initial);
    }
    [[nodiscard]] static std::size_t count(const std::vector<std::uint8_t>& mask) noexcept {
        std::size_t c = 0;
        for (auto m : mask) c += m != 0;
        return c;
    }

    // The boxes a mode refuses: Oracle a truly moving object's (box b's ground-truth flag), the
    // others a potentially dynamic class's.
    [[nodiscard]] bool refuses_box(const ObjectBox& box, std::size_t b, std::span<const std::uint8_t> box_is_moving) const noexcept {
        return config_.mode == FilterMode::Oracle ? b < box_is_moving.size() && box_is_moving[b] != 0
                                                  : is_potentially_dynamic(box.object_class);
    }

    // Oracle and BoxDrop: in a box the mode refuses. Any containing box counts, not only the one
    // DepthFilter assigned.
    [[nodiscard]] bool in_dropped_box(const FrameData& frame, std::size_t i) const noexcept {
        const Correspondence& c = frame.correspondences[i];
        for (std::size_t b = 0; b < frame.boxes.size(); ++b) {
            const ObjectBox& box = frame.boxes[b];
            if (box.box.is_valid() && box.box.contains(c.u2, c.v2) && refuses_box(box, b, frame.box_is_moving)) return true;
        }
        return false;
    }

    // The candidates as a PointBatch; in ClassifierOnly mode there are no boxes, so the batch has
    // no box context (a model that reads some refuses it, naming the input). The classifier's
    // verdicts go through the evidence stage when it is active (classifier_ms counts both).
    void classify_candidates(FrameData& frame) {
        const auto t = Clock::now();
        builder_.build(frame, depth_filter_.box_stats(), batch_, FramePoints::Candidates);
        if (config_.mode == FilterMode::ClassifierOnly) batch_.has_box_context = false;
        const std::size_t m = batch_.size();
        report_.candidates = m;
        verdict_.assign(m, kStaticClass);
        report_.timings.box_context_ms = ms_since(t);
        const auto tc = Clock::now();
        const bool belief = belief_active();
        // the evidence stage reads probabilities where the classifier gives them (the MLP)
        constexpr bool kGivesProbabilities = requires(std::span<std::uint8_t> l, std::span<float> p) {
            classifier_.classify_and_score(batch_, l, p);
        };
        p_dynamic_.resize(belief && kGivesProbabilities ? m : 0);
        if (m > 0) {
            if constexpr (kGivesProbabilities)
                classifier_.classify_and_score(batch_, verdict_, p_dynamic_);  // an empty score span: labels only
            else
                classifier_.classify(batch_, verdict_);
        }
        std::span<const std::uint8_t> labels = verdict_;
        if (belief) {
            point_id_.resize(m);
            track_id_.resize(m);
            for (std::size_t k = 0; k < m; ++k) {
                const std::size_t i = batch_.source_index[k];
                point_id_[k] = frame.point_ids.empty() ? kNoPointId : frame.point_ids[i];  // one per point (process checks)
                const int b = frame.box_of_point[i];
                track_id_[k] = b >= 0 && static_cast<std::size_t>(b) < frame.boxes.size() ? frame.boxes[static_cast<std::size_t>(b)].track_id : -1;
            }
            belief_labels_.resize(m);
            CandidateEvidence evidence{p_dynamic_, verdict_, point_id_, track_id_, frame.repeat_of_last_frame};
            if constexpr (requires { classifier_.model().decision_threshold(); })
                evidence.verdict_threshold = classifier_.model().decision_threshold();
            report_.belief_overruled = belief_.update(evidence, belief_labels_);
            labels = belief_labels_;
        }
        report_.timings.classifier_ms = ms_since(tc);
        for (std::size_t k = 0; k < m; ++k)
            frame.labels[batch_.source_index[k]] = labels[k] == kDynamicClass ? PointLabel::Dynamic : PointLabel::Static;
    }

    void finish(const FrameData& frame, Clock::time_point start) noexcept {
        for (auto l : frame.labels) report_.dynamic += l == PointLabel::Dynamic;
        report_.timings.total_ms = ms_since(start);
    }

    PipelineConfig config_;
    DepthFilter depth_filter_;
    ErrorFeatureGenerator errors_;
    Classifier classifier_;
    Solver solver_;
    FrameReport report_;
    std::vector<std::uint8_t> use_;
    PointBatchBuilder builder_;
    PointBatch batch_;
    std::vector<std::uint8_t> verdict_;
    Belief belief_;
    std::vector<float> p_dynamic_;
    std::vector<std::uint64_t> point_id_;
    std::vector<int> track_id_;
    std::vector<std::uint8_t> belief_labels_;
    BoxVerdicts box_verdicts_;
};

}  // namespace mlpslam
