#pragma once
/// @file eval/protocol.hpp
/// The evaluation protocol of the paper's Table 1: per seed a balanced 70/20/10 split of the
/// filtered rows (or, in generalisation mode, train and validation from one file and all of
/// another, balanced, as test); every method fitted on the training part (tuned on validation
/// where it has hyper-parameters, with Rng(seed + 1) for anything random), timed and scored on
/// the test part; the scores aggregated as mean and sample standard deviation over the seeds.
/// Nothing here is virtual: a method is any FittableClassifier (classifier.hpp).

#include <mlpslam/classifier.hpp>
#include <mlpslam/dataset.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/eval/filters.hpp>
#include <mlpslam/metrics.hpp>
#include <mlpslam/point_batch.hpp>
#include <mlpslam/random.hpp>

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

/// One labelled file with everything the methods read about every row. Filters do not remove
/// rows here: the box context of a point is computed from all points of its box, as in a live frame.
struct EvalData {
    LabelledDataset data;
    PointBatch points;                 ///< every row (source_index = row)
    std::vector<std::uint8_t> labels;  ///< every row's class

    /// @throws DataError naming the file when it has no rows.
    [[nodiscard]] static EvalData from(LabelledDataset ds) {
        if (ds.empty()) throw DataError(ds.source, 0, "no data rows");
        EvalData d;
        d.points = make_point_batch(ds);
        d.labels = ds.labels();
        d.data = std::move(ds);
        return d;
    }
    /// Reads a labelled CSV. @throws DataError from the reader, or when it has no rows.
    [[nodiscard]] static EvalData load(const std::filesystem::path& path) { return from(read_labelled_csv(path)); }

    /// Whether the file has the `track` column (box grouping and box context).
    [[nodiscard]] bool has_box_context() const noexcept { return points.has_box_context; }
};

/// A subset of a file's rows as a batch (clustering depths of the whole file kept) with its labels.
struct EvalPart {
    PointBatch points;
    std::vector<std::uint8_t> labels;
    std::vector<std::size_t> rows;  ///< 0-based data rows of the file

    [[nodiscard]] std::size_t size() const noexcept { return rows.size(); }
};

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

/// The splits of an evaluation, seed by seed.
class EvalProtocol {
public:
    /// Fit and test on one file: per seed a balanced 70/20/10 split of its filtered rows.
    /// @throws InvalidArgument for 0 seeds; as filter_rows.
    EvalProtocol(const EvalData& data, ProtocolConfig config) : EvalProtocol(data, data, config, false) {}
    /// Generalisation: train and validation from `fit`'s split, test on all of `test` (balanced).
    /// @throws as above.
    EvalProtocol(const EvalData& fit, const EvalData& test, ProtocolConfig config) : EvalProtocol(fit, test, config, true) {}

    [[nodiscard]] std::size_t seeds() const noexcept { return config_.seeds; }
    [[nodiscard]] std::uint64_t seed(std::size_t s) const noexcept { return config_.first_seed + s; }
    [[nodiscard]] bool generalisation() const noexcept { return generalise_; }
    [[nodiscard]] const EvalData& fit_data() const noexcept { return *fit_; }
    [[nodiscard]] const EvalData& test_data() const noexcept { return *test_; }
    [[nodiscard]] const ProtocolConfig& config() const noexcept { return config_; }

    /// The parts of seed number s (seed(s)).
    /// @throws DataError naming the file when a part would be empty.
    [[nodiscard]] EvalParts parts(std::size_t s) const {
        EvalParts p;
        p.seed = seed(s);
        const DatasetSplit split = balanced_split(fit_labels_, p.seed);
        std::vector<std::size_t> test_rows;
        if (generalise_) test_rows = map_rows(balanced_split(test_labels_, p.seed, {0.0, 1.0, 0.0}).test, test_kept_);
        else test_rows = map_rows(split.test, fit_kept_);
        make_part(*fit_, map_rows(split.train, fit_kept_), p.train);
        make_part(*fit_, map_rows(split.validation, fit_kept_), p.validation);
        make_part(*test_, std::move(test_rows), p.test);
        if (p.train.size() == 0 || p.validation.size() == 0 || p.test.size() == 0)
            throw DataError(fit_->data.source, 0, "too few rows for a 70/20/10 balanced split (train " +
                                                      std::to_string(p.train.size()) + ", validation " +
                                                      std::to_string(p.validation.size()) + ", test " +
                                                      std::to_string(p.test.size()) + ")");
        return p;
    }

private:
    EvalProtocol(const EvalData& fit, const EvalData& test, ProtocolConfig config, bool generalise)
        : fit_(&fit), test_(&test), config_(std::move(config)), generalise_(generalise) {
        if (config_.seeds == 0) throw InvalidArgument("the protocol needs at least one seed");
        fit_kept_ = filter_rows(fit.data, config_.filter);
        fit_labels_ = labels_of(fit, fit_kept_);
        if (generalise_) {
            test_kept_ = filter_rows(test.data, config_.filter);
            test_labels_ = labels_of(test, test_kept_);
        }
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

    const EvalData* fit_;
    const EvalData* test_;
    ProtocolConfig config_;
    bool generalise_;
    std::vector<std::size_t> fit_kept_, test_kept_;
    std::vector<std::uint8_t> fit_labels_, test_labels_;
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
