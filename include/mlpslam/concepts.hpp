#pragma once
/// @file concepts.hpp
/// What a stage, a point classifier, a pose solver and a foreign frontend must offer.
/// Checked at compile time; nothing here is virtual.

#include <mlpslam/camera.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/types.hpp>

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

namespace mlpslam {

/// A pipeline stage: reads and writes one frame's FrameData.
template <class S>
concept FrameStage = requires(S& stage, FrameData& frame) { stage.process(frame); };

/// Labels a batch of feature vectors: labels[i] is 0 (static) or 1 (dynamic) for point i.
/// `input_dims()` is the number of feature rows it reads (3 for (e_I, e_D, e_Re)).
template <class C>
concept PointClassifier = requires(C& classifier, const C& const_classifier, FeatureView features,
                                   std::span<std::uint8_t> labels) {
    { const_classifier.input_dims() } -> std::convertible_to<std::size_t>;
    classifier.classify(features, labels);
};

/// A PointClassifier that also gives a dynamic score per point (a probability, or any value
/// monotone in it), for thresholds and ROC curves.
template <class C>
concept ScoringClassifier = PointClassifier<C> && requires(C& classifier, FeatureView features,
                                                           std::span<float> scores) {
    classifier.dynamic_score(features, scores);
};

/// Why a pose solve returned no pose (PoseEstimate::failure).
enum class PoseFailure : std::uint8_t {
    None,            ///< no failure (ok), or a solver that does not say why
    InvalidInput,    ///< span sizes differ, an invalid camera, or a non-finite / non-rigid initial motion
    TooFewPoints,    ///< fewer than 3 usable points (use != 0, finite pixels, positive finite depth1)
    TooFewInliers,   ///< the solve ran but kept fewer inliers than the solver's minimum
    SingularSystem,  ///< the normal equations are singular or ill-conditioned (degenerate geometry)
    NonFinite,       ///< the result or its cost is not finite
    Implausible,     ///< the result moves or turns more than the solver's per-solve bounds
    NoConsensus,     ///< a RANSAC initialiser found no model with enough inliers
    /// the points constrain the translation too weakly to trust it (PoseEstimate::
    /// translation_sigma_m above the solver's bound: too few close points, say)
    TranslationUnobservable,
    /// the only consensus the points gave moves the camera further from the measured motion
    /// model than a vehicle can in one frame (RobustPoseSolverConfig::max_motion_model_deviation_m):
    /// a large mover taken for the world, say, so the caller goes on from its motion model
    ContradictsMotionModel,
};

/// Short lowercase text of a failure reason ("too few points", ...).
[[nodiscard]] constexpr std::string_view to_string(PoseFailure f) noexcept {
    constexpr std::array<std::string_view, 10> names{"none",           "invalid input",   "too few points",
                                                     "too few inliers", "singular system", "non-finite result",
                                                     "implausible motion", "no RANSAC consensus",
                                                     "translation not observable", "contradicts the motion model"};
    return names[static_cast<std::size_t>(f)];
}

/// Where the returned pose was refined from (PoseEstimate::start).
enum class PoseStart : std::uint8_t {
    Prior,   ///< the caller's initial motion
    Ransac,  ///< a minimal-sample RANSAC model (the prior failed or kept too few inliers)
};

/// Short lowercase text ("prior", "ransac").
[[nodiscard]] constexpr std::string_view to_string(PoseStart s) noexcept {
    return s == PoseStart::Prior ? std::string_view{"prior"} : std::string_view{"ransac"};
}

/// Result of a pose solve. When `ok` is false, `motion` is the caller's `initial` unchanged,
/// `inliers` and `mean_chi2` are 0, and `failure` says why: never use it as an estimate.
struct PoseEstimate {
    RigidMotion motion;          ///< the estimate T_{t<-t-1}; the initial motion when !ok
    bool ok = false;             ///< false: no pose (see `failure`)
    std::size_t inliers = 0;     ///< correspondences below the chi2 threshold in the last round
    double mean_chi2 = 0.0;      ///< mean chi2 of the inliers
    PoseFailure failure = PoseFailure::None;  ///< why !ok; None when ok
    PoseStart start = PoseStart::Prior;       ///< what the returned pose was refined from
    /// 1-sigma of the translation along its weakest direction, metres, from the inverse of the
    /// final normal equations (the pose covariance at one pixel of noise at octave 0): how well
    /// the points constrain where the camera went. NaN when the solver does not say.
    double translation_sigma_m = std::numeric_limits<double>::quiet_NaN();
    /// The points' consensus (from the prior or RANSAC) was refused because it moved the camera
    /// further from the measured motion model than a vehicle can in one frame (RobustPoseSolver);
    /// the returned pose, if ok, is the one solved from the points the model explains.
    bool refused_contradicting_consensus = false;

    /// Text of the failure ("none" when ok; "unspecified" for a solver that gave no reason).
    [[nodiscard]] constexpr std::string_view failure_text() const noexcept {
        if (ok) return "none";
        return failure == PoseFailure::None ? std::string_view{"unspecified"} : to_string(failure);
    }
};

/// Estimates T_{t<-t-1} from the correspondences whose mask entry is non-zero, starting at `initial`.
template <class S>
concept PoseSolver = requires(S& solver, const StereoCamera& camera, std::span<const Correspondence> points,
                              std::span<const std::uint8_t> use, const RigidMotion& initial) {
    { solver.solve(camera, points, use, initial) } -> std::same_as<PoseEstimate>;
};

/// Customisation point for a foreign frontend's frame type (ORB-SLAM2's Frame, a VO's keyframe).
/// Specialise it for your type; the primary template is empty. A specialisation provides:
///   static StereoCamera camera(const Frame&);
///   static void correspondences(const Frame&, std::vector<Correspondence>& out);  // out is cleared first
///   static void boxes(const Frame&, std::vector<ObjectBox>& out);                 // out is cleared first
/// and optionally, for e_I:
///   static GrayImageView left_image(const Frame&);
template <class Frame>
struct FrontendTraits {};

/// A frame type with a FrontendTraits specialisation.
template <class F>
concept FrontendFrame = requires(const F& frame, std::vector<Correspondence>& points, std::vector<ObjectBox>& boxes) {
    { FrontendTraits<F>::camera(frame) } -> std::convertible_to<StereoCamera>;
    FrontendTraits<F>::correspondences(frame, points);
    FrontendTraits<F>::boxes(frame, boxes);
};

/// A FrontendFrame that also exposes its left image (needed for e_I).
template <class F>
concept FrontendFrameWithImage = FrontendFrame<F> && requires(const F& frame) {
    { FrontendTraits<F>::left_image(frame) } -> std::convertible_to<GrayImageView>;
};

}  // namespace mlpslam
