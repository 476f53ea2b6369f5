#pragma once
/// @file eval/methods.hpp
/// The methods of the Table 1 evaluation by name, with the paper's figures, and how each is built
/// from one set of settings. The core methods (mlp, mlp+, pointslot, cfp, epipolar) are made here;
/// svm and svm+ need libsvm (baselines/svm.hpp, make_svm_method) and are listed so that a program built
/// without it can say so.

#include <mlpslam/baselines.hpp>
#include <mlpslam/baselines/rules.hpp>
#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/mlp/trainer.hpp>
#include <mlpslam/stages/box_context_inputs.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace mlpslam::eval {

/// A method the evaluation knows.
struct MethodInfo {
    std::string name;
    bool needs_box_context = false;        ///< reads each row's box (the `track` column)
    bool by_default = true;                ///< run when no method list is given
    bool needs_libsvm = false;             ///< svm, svm+
    std::optional<double> paper_accuracy;  ///< the paper's Table 1, percent
    std::optional<double> paper_f1;        ///< percent
};

/// Every method, in the paper's Table 1 order (mlp+ after mlp; svm+ last, only when named).
[[nodiscard]] inline std::vector<MethodInfo> method_table() {
    return {{"mlp", false, true, false, 87.71, 87.64},
            // Not in the paper: the MLP given what the rules know about the point's box.
            {"mlp+", true, true, false, std::nullopt, std::nullopt},
            {"svm", false, true, true, 84.19, 84.58},
            {"pointslot", false, true, false, 81.36, 81.43},
            {"cfp", true, true, false, 73.61, 71.10},
            {"epipolar", false, true, false, 60.10, 61.32},
            // Not in the paper: the SVM given the box context, to see what the extras are worth.
            {"svm+", true, false, true, std::nullopt, std::nullopt}};
}

/// The method named `name`. @throws InvalidArgument listing the known names.
[[nodiscard]] inline MethodInfo find_method(std::string_view name) {
    std::string known;
    for (const auto& m : method_table()) {
        if (m.name == name) return m;
        known += (known.empty() ? "" : ", ") + m.name;
    }
    throw InvalidArgument("unknown method '" + std::string(name) + "' (known: " + known + ")");
}

/// Settings every method is built with.
struct MethodSettings {
    FeatureScaling scaling = FeatureScaling::Log1p;  ///< shared transform: raw or log1p (e_I, e_Re)
    std::size_t svm_grid_points = 3000;             ///< grid-search subsample of the SVM (0 = all)
    bool cfp_or = false;                            ///< CfpLike combines its thresholds with "or"
    std::string mlp_model;                          ///< mlp: this weights file instead of training (empty: train)
    std::string mlp_preset = "default";             ///< trainer preset of mlp / mlp+ ("default" or "paper")
    std::vector<std::size_t> mlp_hidden{64, 64};    ///< hidden widths of mlp / mlp+
    /// Box-context rows the "+" methods (mlp+, svm+) read after the three errors. The default
    /// keeps the rows that carry box geometry and leaves out depth_m and group_size: on the one
    /// shipped drive those two mostly identify the object (the tram is the only far, big box), so
    /// they raise scores without telling static from dynamic (docs/results.md).
    std::vector<BoxContextFeature> context_features{BoxContextFeature::DepthZ, BoxContextFeature::DepthRobustZ,
                                                    BoxContextFeature::BoxU, BoxContextFeature::BoxV};
};

/// The core classifiers, plus any `Extra` (the SVM where libsvm is linked).
template <class... Extra>
using MethodVariant = std::variant<MlpBatchClassifier, PointSlotLike, CfpLike, EpipolarOnly, Extra...>;

/// Builds the core method `name` into a `Variant` (a MethodVariant<...>); nothing for svm / svm+.
/// mlp with MethodSettings::mlp_model loads that file (it reads the inputs it names).
/// @throws InvalidArgument for an unknown name or preset; DataError from the weights reader.
template <class Variant>
[[nodiscard]] std::optional<Variant> make_core_method(std::string_view name, const MethodSettings& s) {
    const ErrorScaling scaling = error_scaling(s.scaling);
    if (name == "mlp" || name == "mlp+") {
        if (name == "mlp" && !s.mlp_model.empty())
            return Variant(std::in_place_type<MlpBatchClassifier>, load_mlp(s.mlp_model));
        MlpFitConfig c;
        c.trainer = TrainerConfig::preset(s.mlp_preset);
        c.trainer.hidden = s.mlp_hidden;
        c.preset = s.mlp_preset;
        c.scaling = s.scaling;
        if (name == "mlp+") c.context = s.context_features;
        return Variant(std::in_place_type<MlpBatchClassifier>, std::move(c));
    }
    if (const std::optional<Rule> rule = parse_rule(name)) {
        CfpLikeConfig cfp;
        cfp.combine = s.cfp_or ? CfpCombine::Or : CfpCombine::And;
        return std::visit([](auto r) { return Variant(std::move(r)); }, make_rule(*rule, scaling, cfp));
    }
    (void)find_method(name);  // unknown names throw
    return std::nullopt;
}

}  // namespace mlpslam::eval
