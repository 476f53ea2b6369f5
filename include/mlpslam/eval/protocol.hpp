#pragma once
/// @file eval/protocol.hpp
/// The evaluation protocol of the paper's Table 1: per seed a balanced 70/20/10 split of the
/// filtered rows (or, in generalisation mode, train and validation from the splits of one or
/// more sources, and as test all of another source, balanced, or the test part of its own split);
/// every method fitted on the training part (tuned on validation
/// where it has hyper-parameters, with Rng(seed + 1) for anything random), timed and scored on
/// the test part; the scores aggregated as mean and sample standard deviation over the seeds.
/// Nothing here is virtual: a method is any FittableClassifier (classify/concepts.hpp).

#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/data.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/eval/filters.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam::eval {

/// The three parts of one seed.
struct EvalParts {
    std::uint64_t seed = 0;
    EvalPart train, validation, test;
};

/// Settings of the protocol.
struct ProtocolConfig {
    RowFilter filter;
    std::uint64_t first_seed = 0;  ///< seeds first_seed, first_seed + 1, ...
    std::size_t seeds = 1;
};

/// Which rows of the test source a generalisation run scores.
enum class TestPart : std::uint8_t {
    All,      ///< all of its filtered rows, balanced (a source never fitted on)
    Split,    ///< the test part of its own balanced 70/20/10 split at the seed: the rows the
              ///< single-source protocol scores, never in any training part (also when it is a fit source)
    HeldOut,  ///< no separate test source: the test parts of every fit source's split, pooled
};

/// The splits of an evaluation, seed by seed.
class EvalProtocol {
public:
    /// Fit and test on one file: per seed a balanced 70/20/10 split of its filtered rows.
    /// @throws InvalidArgument for 0 seeds; as filter_rows.
    EvalProtocol(const EvalData& data, ProtocolConfig config) : EvalProtocol({&data}, nullptr, TestPart::HeldOut, config) {}
    /// Generalisation: train and validation from `fit`'s split, test on all of `test` (balanced).
    /// @throws as above.
    EvalProtocol(const EvalData& fit, const EvalData& test, ProtocolConfig config)
        : EvalProtocol({&fit}, &test, TestPart::All, config) {}
    /// Several fit sources: each is split on its own (balanced 70/20/10 of its filtered rows at
    /// the seed) and the training and validation parts are the sources' parts one after the other,
    /// so a source's test part never enters training. The test part is `test`'s rows chosen by
    /// `part` (`test` null with TestPart::HeldOut: the fit sources' own test parts). A test source
    /// that is also a fit source (the same object) may only be scored on its Split part.
    /// @throws InvalidArgument for 0 seeds, no fit source, a null fit source, a test source
    /// missing or given against `part`, or a fit source scored on All; as filter_rows.
    EvalProtocol(std::vector<const EvalData*> fit, const EvalData* test, TestPart part, ProtocolConfig config)
        : fit_(std::move(fit)), test_(test), part_(part), config_(std::move(config)) {
        if (config_.seeds == 0) throw InvalidArgument("the protocol needs at least one seed");
        if (fit_.empty()) throw InvalidArgument("the protocol needs at least one fit source");
        for (const auto* f : fit_) {
            if (!f) throw InvalidArgument("the protocol: a fit source is null");
            if (f == test_ && part_ == TestPart::All)
                throw InvalidArgument("the protocol: " + f->data.source +
                                      " is fitted on and would be scored on all its rows (use its test split)");
        }
        if ((test_ == nullptr) != (part_ == TestPart::HeldOut))
            throw InvalidArgument("the protocol: a test source goes with TestPart::All or Split, none with HeldOut");
        for (const auto* f : fit_) {
            fit_kept_.push_back(filter_rows(f->data, config_.filter));
            fit_labels_.push_back(labels_of(*f, fit_kept_.back()));
        }
        if (test_) {
            test_kept_ = filter_rows(test_->data, config_.filter);
            test_labels_ = labels_of(*test_, test_kept_);
        }
    }

    [[nodiscard]] std::size_t seeds() const noexcept { return config_.seeds; }
    [[nodiscard]] std::uint64_t seed(std::size_t s) const noexcept { return config_.first_seed + s; }
    /// Whether the test rows come from a separate source.
    [[nodiscard]] bool generalisation() const noexcept { return test_ != nullptr; }
    /// The fit sources.
    [[nodiscard]] std::size_t fit_sources() const noexcept { return fit_.size(); }
    [[nodiscard]] const EvalData& fit_data(std::size_t k = 0) const noexcept { return *fit_[k]; }
    /// The test source (the first fit source with TestPart::HeldOut).
    [[nodiscard]] const EvalData& test_data() const noexcept { return test_ ? *test_ : *fit_.front(); }
    [[nodiscard]] TestPart test_part() const noexcept { return part_; }
    [[nodiscard]] const ProtocolConfig& config() const noexcept { return config_; }

    /// The parts of seed number s (seed(s)).
    /// @throws DataError naming the source when a part would be empty.
    [[nodiscard]] EvalParts parts(std::size_t s) const {
        EvalParts p;
        p.seed = seed(s);
        for (std::size_t k = 0; k < fit_.size(); ++k) {
            const DatasetSplit split = balanced_split(fit_labels_[k], p.seed);
            EvalPart train, validation;
            make_part(*fit_[k], map_rows(split.train, fit_kept_[k]), train);
            make_part(*fit_[k], map_rows(split.validation, fit_kept_[k]), validation);
            if (train.size() == 0 || validation.size() == 0) throw too_few(*fit_[k], train.size(), validation.size(), split.test.size());
            p.train.append(train);
            p.validation.append(validation);
            if (part_ == TestPart::HeldOut) {
                EvalPart test;
                make_part(*fit_[k], map_rows(split.test, fit_kept_[k]), test);
                p.test.append(test);
            }
        }
        if (test_) {
            const DatasetSplit split = part_ == TestPart::All ? balanced_split(test_labels_, p.seed, {0.0, 1.0, 0.0})
                                                              : balanced_split(test_labels_, p.seed);
            make_part(*test_, map_rows(split.test, test_kept_), p.test);
        }
        if (p.test.size() == 0) throw too_few(test_data(), p.train.size(), p.validation.size(), 0);
        return p;
    }

private:
    static DataError too_few(const EvalData& d, std::size_t train, std::size_t validation, std::size_t test) {
        return DataError(d.data.source, 0,
                         "too few rows for a 70/20/10 balanced split (train " + std::to_string(train) + ", validation " +
                             std::to_string(validation) + ", test " + std::to_string(test) + ")");
    }
    static std::vector<std::size_t> map_rows(std::span<const std::size_t> idx, std::span<const std::size_t> kept) {
        std::vector<std::size_t> out(idx.size());
        for (std::size_t k = 0; k < idx.size(); ++k) out[k] = kept[idx[k]];
        return out;
    }
    static std::vector<std::uint8_t> labels_of(const EvalData& d, std::span<const std::size_t> rows) {
        std::vector<std::uint8_t> l(rows.size());
        for (std::size_t k = 0; k < rows.size(); ++k) l[k] = d.labels[rows[k]];
        return l;
    }
    static void make_part(const EvalData& d, std::vector<std::size_t> rows, EvalPart& out) {
        PointBatchBuilder{}.select(d.points, rows, out.points);
        out.labels = labels_of(d, rows);
        out.rows = std::move(rows);
    }

    std::vector<const EvalData*> fit_;
    const EvalData* test_ = nullptr;
    TestPart part_ = TestPart::HeldOut;
    ProtocolConfig config_;
    std::vector<std::vector<std::size_t>> fit_kept_;
    std::vector<std::vector<std::uint8_t>> fit_labels_;
    std::vector<std::size_t> test_kept_;
    std::vector<std::uint8_t> test_labels_;
};

/// What run_method measures.
struct RunOptions {
    bool timings = true;  ///< time fit and classify (false: one classify call, times 0; outputs compare byte for byte)
    bool scores = false;  ///< keep the test part's dynamic scores (for ROC curves)
};

/// One method on one seed.
struct MethodRun {
    ConfusionMatrix confusion;      ///< on the test part
    double fit_s = 0.0;             ///< fit time, seconds (0 without timings)
    double us_per_1k = 0.0;         ///< best classify time per 1,000 points, microseconds (0 without timings)
    FittedParams params;            ///< what the method fitted
    std::vector<float> test_scores; ///< dynamic scores on the test part (RunOptions::scores and a scoring method)
};

/// Points one classify() call of `c` processes, for times per point: the batch, or what the
/// classifier says (CfpLike clusters every point of the batch's boxes).
template <class C>
[[nodiscard]] std::size_t work_points(C& c, const PointBatch& batch) {
    if constexpr (requires { { c.work_points(batch) } -> std::convertible_to<std::size_t>; }) return c.work_points(batch);
    else return batch.size();
}

/// Fits `c` on parts.train (validation: parts.validation, generator Rng(parts.seed + 1)),
/// classifies parts.test (timed: best of repeated calls, at least 3 and until 0.05 s, at most
/// 200) and scores it.
template <FittableClassifier C>
[[nodiscard]] MethodRun run_method(C& c, const EvalParts& parts, const RunOptions& options = {}) {
    using clock = std::chrono::steady_clock;
    MethodRun run;
    Rng rng(parts.seed + 1);
    const auto t0 = clock::now();
    c.fit(parts.train.points, parts.train.labels, parts.validation.points, parts.validation.labels, rng);
    if (options.timings) run.fit_s = std::chrono::duration<double>(clock::now() - t0).count();
    std::vector<std::uint8_t> predicted(parts.test.size());
    if (options.timings) {
        double best = std::numeric_limits<double>::infinity(), total = 0.0;
        for (int k = 0; k < 200 && (k < 3 || total < 0.05); ++k) {
            const auto s0 = clock::now();
            c.classify(parts.test.points, predicted);
            const double s = std::chrono::duration<double>(clock::now() - s0).count();
            best = std::min(best, s);
            total += s;
        }
        const std::size_t n = std::max<std::size_t>(1, work_points(c, parts.test.points));
        run.us_per_1k = best * 1e6 / static_cast<double>(n) * 1000.0;
    } else {
        c.classify(parts.test.points, predicted);
    }
    run.confusion = confusion_matrix(parts.test.labels, predicted);
    run.params = c.params();
    if constexpr (ScoringBatchClassifier<C>) {
        if (options.scores) {
            run.test_scores.resize(parts.test.size());
            c.dynamic_score(parts.test.points, run.test_scores);
        }
    }
    return run;
}

/// Mean and sample standard deviation (0 for one value).
struct MeanStd {
    double mean = 0.0;
    double std = 0.0;
};

/// Mean and sample standard deviation of `values` (empty: zeros).
[[nodiscard]] inline MeanStd mean_std(std::span<const double> values) noexcept {
    MeanStd r;
    if (values.empty()) return r;
    double sum = 0.0;
    for (double v : values) sum += v;
    r.mean = sum / static_cast<double>(values.size());
    double ss = 0.0;
    for (double v : values) ss += (v - r.mean) * (v - r.mean);
    r.std = values.size() > 1 ? std::sqrt(ss / static_cast<double>(values.size() - 1)) : 0.0;
    return r;
}

/// A method's scores over the seeds.
struct MethodSummary {
    MeanStd accuracy, precision, recall, f1, us_per_1k;
};

/// Aggregates the runs of one method over the seeds.
[[nodiscard]] inline MethodSummary summarise(std::span<const MethodRun> runs) {
    auto over = [&](auto metric) {
        std::vector<double> v;
        for (const auto& r : runs) v.push_back(metric(r));
        return mean_std(v);
    };
    MethodSummary s;
    s.accuracy = over([](const MethodRun& r) { return r.confusion.accuracy(); });
    s.precision = over([](const MethodRun& r) { return r.confusion.precision(); });
    s.recall = over([](const MethodRun& r) { return r.confusion.recall(); });
    s.f1 = over([](const MethodRun& r) { return r.confusion.f1(); });
    s.us_per_1k = over([](const MethodRun& r) { return r.us_per_1k; });
    return s;
}

}  // namespace mlpslam::eval
