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

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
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

/// Result of a pose solve.
struct PoseEstimate {
    RigidMotion motion;          ///< the estimate T_{t<-t-1}
    bool ok = false;             ///< false: fewer than 3 usable correspondences, or the solve diverged
    std::size_t inliers = 0;     ///< correspondences below the chi2 threshold in the last round
    double mean_chi2 = 0.0;      ///< mean chi2 of the inliers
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
