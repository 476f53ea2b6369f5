#pragma once
/// @file classify/concepts.hpp
/// What a classifier of PointBatches offers: BatchClassifier (labels a batch), ScoringBatchClassifier
/// (also a dynamic score), FittableClassifier (fitted on a training batch with a validation batch
/// and a seeded Rng, and reporting its fitted parameters). The MLP (MlpBatchClassifier), the SVM
/// (SvmBatchClassifier, baselines/svm.hpp) and the three rules (EpipolarOnly, PointSlotLike, CfpLike)
/// satisfy all three; the pipeline and the evaluation protocol (eval/) call nothing else.

#include <mlpslam/random.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <concepts>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace mlpslam {

/// The value of one fitted parameter: an integer, a number, a word, or a list of words.
using FittedValue = std::variant<std::int64_t, double, std::string, std::vector<std::string>>;

/// One fitted parameter, by name (tau_Re_px2, C, best_epoch, ...).
struct FittedParam {
    std::string name;
    FittedValue value;
};

/// What a classifier reports after fit(), in a fixed order.
using FittedParams = std::vector<FittedParam>;

/// Labels a PointBatch: labels[i] is 0 (static) or 1 (dynamic) for point i; labels.size() >= batch.size().
template <class C>
concept BatchClassifier = requires(C& classifier, const PointBatch& batch, std::span<std::uint8_t> labels) {
    classifier.classify(batch, labels);
};

/// A BatchClassifier that also gives a dynamic score per point (a probability, or any value
/// monotone in it), for thresholds and ROC curves.
template <class C>
concept ScoringBatchClassifier = BatchClassifier<C> && requires(C& classifier, const PointBatch& batch,
                                                                std::span<float> scores) {
    classifier.dynamic_score(batch, scores);
};

/// A BatchClassifier fitted on a training batch and its labels, with a validation batch for the
/// hyper-parameters it tunes and a seeded generator for anything random, that reports what it
/// fitted.
template <class C>
concept FittableClassifier = BatchClassifier<C> && requires(C& classifier, const C& fitted, const PointBatch& batch,
                                                            std::span<const std::uint8_t> labels, Rng& rng) {
    classifier.fit(batch, labels, batch, labels, rng);
    { fitted.params() } -> std::convertible_to<FittedParams>;
};

}  // namespace mlpslam
