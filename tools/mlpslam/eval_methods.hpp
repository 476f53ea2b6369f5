#pragma once
// The classifiers `mlpslam classify-eval` compares, behind one small interface: each method is
// fitted on a training part (tuning on a validation part where it does), then labels and scores
// any part. Adding a method (the MLP, the MLP with box context) is adding one entry to
// eval_methods() in eval_methods.cpp.

#include <mlpslam/box_context.hpp>
#include <mlpslam/dataset.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/normalization.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::cli {

/// One labelled file with everything the methods may read about every row (filters do not
/// remove rows here: the box context of a point is computed from all points of its box, as in a
/// live frame).
struct EvalSource {
    LabelledDataset data;
    std::optional<BoxGroups> groups;  ///< (id2, track) grouping, when the file has `track`
    FeatureBatch errors;              ///< 3 x rows, raw, paper order (e_I, e_D, e_Re)
    FeatureBatch box_context;         ///< kBoxContextFeatureCount x rows, when groups

    /// Reads the file, builds errors, and the grouping and box context when `track` exists.
    /// @throws DataError from the reader, or naming the file when it has no rows.
    static EvalSource load(const std::string& path);
};

/// A subset of a source's rows (a split part), with its raw errors and labels gathered.
struct EvalPart {
    const EvalSource* source = nullptr;
    std::vector<std::size_t> rows;     ///< indices into source->data
    FeatureBatch errors;               ///< 3 x rows.size(), raw
    std::vector<std::uint8_t> labels;  ///< 0 static, 1 dynamic

    [[nodiscard]] std::size_t size() const noexcept { return rows.size(); }
    /// The part's rows of `source`.
    static EvalPart make(const EvalSource& source, std::vector<std::size_t> rows);
    /// errors followed by the chosen box-context rows (for a classifier with D = 3 + extras).
    /// @throws DataError naming the file when it has no `track` column.
    void with_box_context(std::span<const BoxContextFeature> selected, FeatureBatch& out) const;
};

/// Settings every method is built with.
struct MethodSettings {
    FeatureScaling scaling = FeatureScaling::Log1p;  ///< shared transform: raw or log1p (e_I, e_Re)
    std::uint64_t seed = 0;                         ///< the split's seed, for anything random
    std::size_t svm_grid_points = 3000;             ///< grid-search subsample of the SVM (0 = all)
    bool cfp_or = false;                            ///< CfpLike combines its thresholds with "or"
    std::string mlp_model;                          ///< "mlp" loads this weights file instead of training (empty: train)
    std::string mlp_preset = "default";             ///< trainer preset of mlp / mlp+ ("default" or "paper")
    std::vector<std::size_t> mlp_hidden{64, 64};    ///< hidden widths of mlp / mlp+
    /// Box-context rows the "+" methods (mlp+, svm+) append after the three errors.
    /// The default keeps the rows that carry box geometry (the point's depth relative to its box,
    /// its place in the box) and leaves out depth_m and group_size: on the one shipped drive those
    /// two mostly identify the object (the tram is the only far, big box), so they raise scores
    /// without telling static from dynamic (measured in docs/results.md).
    std::vector<BoxContextFeature> context_features{BoxContextFeature::DepthZ, BoxContextFeature::DepthRobustZ,
                                                    BoxContextFeature::BoxU, BoxContextFeature::BoxV};
};

/// The per-row scaling a learned method passes to its normaliser: the shared error scaling
/// (e_I, e_D, e_Re), then Raw for each context row when `with_context` (the z-score follows).
[[nodiscard]] std::vector<FeatureScaling> method_scaling(const MethodSettings& settings, bool with_context);

/// One classifier under evaluation.
class EvalMethod {
public:
    virtual ~EvalMethod() = default;
    /// Fits on `train`; tunes hyper-parameters on `validation` where the method has any.
    virtual void fit(const EvalPart& train, const EvalPart& validation) = 0;
    /// Labels every point of `part` (this call is what us_per_1k times).
    virtual void classify(const EvalPart& part, std::span<std::uint8_t> labels) = 0;
    /// A dynamic score per point for the ROC curve; false when the method has none.
    virtual bool score(const EvalPart& part, std::span<float> scores) {
        (void)part, (void)scores;
        return false;
    }
    /// Points one classify(part) call processes, for the time per 1,000 points (CfpLike
    /// clusters every point of the boxes, not only the part's).
    [[nodiscard]] virtual std::size_t timed_points(const EvalPart& part) const { return part.size(); }
    /// Fitted parameters, for the report.
    [[nodiscard]] virtual nlohmann::json params() const = 0;
};

/// A method the command knows: its name, whether it needs the box grouping (`track` column),
/// the paper's Table 1 figures where the paper has the method, and its factory.
struct MethodEntry {
    std::string name;
    bool needs_box_context = false;
    bool by_default = true;                ///< run when --methods is not given
    std::optional<double> paper_accuracy;  ///< percent
    std::optional<double> paper_f1;        ///< percent
    std::function<std::unique_ptr<EvalMethod>(const MethodSettings&)> make;
};

/// Every method, in the paper's Table 1 order.
[[nodiscard]] std::vector<MethodEntry> eval_methods();

}  // namespace mlpslam::cli
