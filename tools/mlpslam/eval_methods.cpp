// The baselines as classify-eval methods (svm, pointslot, cfp, epipolar).

#include "mlpslam/eval_methods.hpp"

#include <mlpslam/baselines.hpp>
#include <mlpslam/error.hpp>
#ifdef MLPSLAM_HAVE_LIBSVM
#include <mlpslam/mlp.hpp>
#include <mlpslam/mlp_io.hpp>
#include <mlpslam/svm.hpp>
#include <mlpslam/trainer.hpp>
#endif

#include <utility>

namespace mlpslam::cli {

EvalSource EvalSource::load(const std::string& path) {
    EvalSource s;
    s.data = read_labelled_csv(path);
    if (s.data.empty()) throw DataError(path, 0, "no data rows");
    std::vector<std::size_t> all(s.data.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    s.data.error_features(all, s.errors);
    if (s.data.extra_index("track")) {
        s.groups = box_groups(s.data);
        std::vector<float> u2(s.data.size()), v2(s.data.size());
        for (std::size_t r = 0; r < s.data.size(); ++r) u2[r] = s.data.rows[r].u2, v2[r] = s.data.rows[r].v2;
        BoxContextFeatures{}.compute(s.groups->view(), u2, v2, s.box_context);
    }
    return s;
}

EvalPart EvalPart::make(const EvalSource& source, std::vector<std::size_t> rows) {
    EvalPart p;
    p.source = &source;
    p.rows = std::move(rows);
    gather_points(source.errors, p.rows, p.errors);
    p.labels.resize(p.rows.size());
    for (std::size_t k = 0; k < p.rows.size(); ++k) p.labels[k] = source.data.rows[p.rows[k]].label;
    return p;
}

void EvalPart::with_box_context(std::span<const BoxContextFeature> selected, FeatureBatch& out) const {
    if (!source->groups)
        throw DataError(source->data.source, 0, "no column named 'track': box-context features need it");
    FeatureBatch context;
    gather_points(source->box_context, rows, context);
    append_box_context(errors, context, selected, out);
}

std::vector<FeatureScaling> method_scaling(const MethodSettings& settings, bool with_context) {
    const std::size_t extras = with_context ? settings.context_features.size() : 0;
    std::vector<FeatureScaling> s;
    s.reserve(kErrorFeatureCount + extras);
    for (auto f : error_scaling(settings.scaling)) s.push_back(f);
    for (std::size_t k = 0; k < extras; ++k) s.push_back(FeatureScaling::Raw);
    return s;
}

namespace {

/// A one-threshold rule on the errors: e_D only (DS-SLAM's rule, EpipolarOnly) or e_Re per
/// point (PointSLOT-like, PointSlotLike); `report` names its fitted threshold.
template <class Rule>
class ThresholdMethod final : public EvalMethod {
public:
    using Report = nlohmann::json (*)(const Rule&);
    ThresholdMethod(const MethodSettings& s, Report report) : rule_(error_scaling(s.scaling)), report_(report) {}
    void fit(const EvalPart& train, const EvalPart&) override { rule_.fit(train.errors, train.labels); }
    void classify(const EvalPart& part, std::span<std::uint8_t> labels) override { rule_.classify(part.errors, labels); }
    bool score(const EvalPart& part, std::span<float> scores) override {
        rule_.dynamic_score(part.errors, scores);
        return true;
    }
    nlohmann::json params() const override { return report_(rule_); }

private:
    Rule rule_;
    Report report_;
};

/// DBSCAN on box depths, then e_Re and e_D thresholds (CFP-SLAM-like). eps and min_pts come
/// from a small grid, thresholds from the sweep, all by training accuracy.
class CfpMethod final : public EvalMethod {
public:
    explicit CfpMethod(const MethodSettings& s) : rule_(error_scaling(s.scaling)) {
        CfpLikeConfig c;
        c.combine = s.cfp_or ? CfpCombine::Or : CfpCombine::And;
        rule_.set_config(c);
    }
    void fit(const EvalPart& train, const EvalPart&) override {
        const EvalSource& src = *train.source;
        if (!src.groups) throw DataError(src.data.source, 0, "no column named 'track': cfp clusters the depths of each box");
        std::vector<std::uint8_t> all_mask(src.data.size()), mask(train.size());
        bool first = true;
        double best = 0.0;
        CfpLikeConfig best_config = rule_.config();
        double best_re = 0.0, best_d = 0.0;
        for (double eps : {0.25, 0.5, 1.0, 2.0, 4.0}) {
            for (std::size_t min_pts : {std::size_t{3}, std::size_t{5}}) {
                CfpLikeConfig c = rule_.config();
                c.eps_m = eps;
                c.min_pts = min_pts;
                rule_.set_config(c);
                rule_.object_mask(src.groups->view(), all_mask);
                for (std::size_t k = 0; k < train.size(); ++k) mask[k] = all_mask[train.rows[k]];
                const double acc = rule_.fit_thresholds(train.errors, mask, train.labels);
                if (first || acc > best) {
                    first = false;
                    best = acc;
                    best_config = c;
                    best_re = rule_.threshold_re();
                    best_d = rule_.threshold_d();
                }
            }
        }
        rule_.set_config(best_config);
        rule_.set_thresholds(best_re, best_d);
        train_accuracy_ = best;
    }
    void classify(const EvalPart& part, std::span<std::uint8_t> labels) override {
        mask_for(part);
        rule_.classify(part.errors, std::span<const std::uint8_t>(part_mask_), labels);
    }
    bool score(const EvalPart& part, std::span<float> scores) override {
        mask_for(part);
        rule_.dynamic_score(part.errors, std::span<const std::uint8_t>(part_mask_), scores);
        return true;
    }
    std::size_t timed_points(const EvalPart& part) const override { return part.source->data.size(); }
    nlohmann::json params() const override {
        return {{"eps_m", rule_.config().eps_m},
                {"min_pts", rule_.config().min_pts},
                {"object_min_fraction", rule_.config().object_min_fraction},
                {"combine", rule_.config().combine == CfpCombine::And ? "and" : "or"},
                {"tau_Re", rule_.threshold_re()},
                {"tau_Re_px2", rule_.threshold_re_px2()},
                {"tau_D", rule_.threshold_d()},
                {"tau_D_px", rule_.threshold_d_px()},
                {"train_accuracy", train_accuracy_}};
    }

private:
    // Clusters every box of the part's file (all its points, as a live frame would), then picks
    // the part's rows.
    void mask_for(const EvalPart& part) {
        const EvalSource& src = *part.source;
        if (!src.groups) throw DataError(src.data.source, 0, "no column named 'track': cfp clusters the depths of each box");
        all_mask_.resize(src.data.size());
        rule_.object_mask(src.groups->view(), all_mask_);
        part_mask_.resize(part.size());
        for (std::size_t k = 0; k < part.size(); ++k) part_mask_[k] = all_mask_[part.rows[k]];
    }

    CfpLike rule_;
    double train_accuracy_ = 0.0;
    std::vector<std::uint8_t> all_mask_, part_mask_;
};

/// The input rows of a learned method: the three errors, or, for a "+" method, the errors
/// followed by the chosen box-context rows (EvalPart::with_box_context).
class MethodInput {
public:
    MethodInput(const MethodSettings& s, bool with_context) : features_(s.context_features), with_context_(with_context) {}
    /// The rows of `part`; the view stays valid until the next call.
    FeatureView of(const EvalPart& part) {
        if (!with_context_) return part.errors;
        part.with_box_context(features_, joined_);
        return joined_;
    }
    /// Names of the context rows, for the report (empty for a plain method).
    [[nodiscard]] nlohmann::json context_names() const {
        nlohmann::json names = nlohmann::json::array();
        if (with_context_)
            for (auto f : features_) names.push_back(kBoxContextFeatureNames[static_cast<std::size_t>(f)]);
        return names;
    }

private:
    std::vector<BoxContextFeature> features_;
    bool with_context_;
    FeatureBatch joined_;
};

/// The MLP on (e_I, e_D, e_Re) ("mlp"), or on the errors followed by the box-context rows
/// ("mlp+"): trained on the training part with the chosen preset (best epoch on the validation
/// part), or, for "mlp" with --model, loaded from a weights file.
class MlpMethod final : public EvalMethod {
public:
    MlpMethod(const MethodSettings& s, bool with_context)
        : settings_(s), with_context_(with_context), input_(s, with_context) {}
    void fit(const EvalPart& train, const EvalPart& validation) override {
        if (!with_context_ && !settings_.mlp_model.empty()) {
            MlpModel model = load_mlp(settings_.mlp_model);
            if (model.input_dims() != kErrorFeatureCount)
                throw DataError(settings_.mlp_model, 0,
                                "the mlp method needs a model with 3 inputs (e_I, e_D, e_Re), this one has " +
                                    std::to_string(model.input_dims()));
            classifier_.emplace(std::move(model));
            loaded_ = true;
            return;
        }
        TrainerConfig config = TrainerConfig::preset(settings_.mlp_preset);
        config.hidden = settings_.mlp_hidden;
        config.seed = settings_.seed + 1;
        const auto scaling = method_scaling(settings_, with_context_);
        MethodInput train_input(settings_, with_context_), validation_input(settings_, with_context_);
        TrainingResult r = train_mlp(train_input.of(train), train.labels, validation_input.of(validation),
                                     validation.labels, scaling, config);
        best_epoch_ = r.best_epoch;
        best_val_loss_ = r.best_val_loss;
        epochs_ = config.epochs;
        classifier_.emplace(std::move(r.model));
    }
    void classify(const EvalPart& part, std::span<std::uint8_t> labels) override {
        classifier_->classify(input_.of(part), labels);
    }
    bool score(const EvalPart& part, std::span<float> scores) override {
        classifier_->dynamic_score(input_.of(part), scores);
        return true;
    }
    nlohmann::json params() const override {
        std::vector<std::size_t> shape;
        for (const auto& l : classifier_->model().layers) shape.push_back(l.inputs);
        shape.push_back(2);
        nlohmann::json j{{"shape", shape},
                         {"backend", std::string(to_string(classifier_->backend()))},
                         {"context_features", input_.context_names()}};
        if (loaded_) {
            j["model"] = settings_.mlp_model;
        } else {
            j["preset"] = settings_.mlp_preset;
            j["epochs"] = epochs_;
            j["best_epoch"] = best_epoch_;
            j["best_val_loss"] = best_val_loss_;
        }
        return j;
    }

private:
    MethodSettings settings_;
    bool with_context_;
    MethodInput input_;
    bool loaded_ = false;
    std::size_t best_epoch_ = 0, epochs_ = 0;
    double best_val_loss_ = 0.0;
    std::optional<MlpClassifier> classifier_;
};

#ifdef MLPSLAM_HAVE_LIBSVM
/// RBF SVM (libsvm), C and gamma by grid search on the validation part; with `with_context`
/// (svm+) the chosen box-context rows follow the three errors, as mlp+ takes them.
class SvmMethod final : public EvalMethod {
public:
    SvmMethod(const MethodSettings& s, bool with_context)
        : settings_(s), with_context_(with_context), input_(s, with_context) {}
    void fit(const EvalPart& train, const EvalPart& validation) override {
        SvmGrid grid;
        grid.max_points = settings_.svm_grid_points;
        MethodInput train_input(settings_, with_context_), validation_input(settings_, with_context_);
        result_ = svm_.fit_grid_search(train_input.of(train), train.labels, validation_input.of(validation),
                                       validation.labels, method_scaling(settings_, with_context_), grid);
    }
    void classify(const EvalPart& part, std::span<std::uint8_t> labels) override { svm_.classify(input_.of(part), labels); }
    bool score(const EvalPart& part, std::span<float> scores) override {
        svm_.dynamic_score(input_.of(part), scores);
        return true;
    }
    nlohmann::json params() const override {
        return {{"C", svm_.c()},
                {"context_features", input_.context_names()},
                {"gamma", svm_.gamma()},
                {"gamma_choice", result_.gamma_scale ? "scale" : "value"},
                {"validation_accuracy", result_.validation_accuracy},
                {"grid_points", result_.grid_points},
                {"support_vectors", svm_.support_vectors()}};
    }

private:
    MethodSettings settings_;
    bool with_context_;
    MethodInput input_;
    Svm svm_;
    SvmGridResult result_;
};
#endif

}  // namespace

std::vector<MethodEntry> eval_methods() {
    std::vector<MethodEntry> m;
    m.push_back({"mlp", false, true, 87.71, 87.64,
                 [](const MethodSettings& s) { return std::make_unique<MlpMethod>(s, false); }});
    // Not in the paper: the MLP given what the rules know about the point's box.
    m.push_back({"mlp+", true, true, std::nullopt, std::nullopt,
                 [](const MethodSettings& s) { return std::make_unique<MlpMethod>(s, true); }});
#ifdef MLPSLAM_HAVE_LIBSVM
    m.push_back({"svm", false, true, 84.19, 84.58,
                 [](const MethodSettings& s) { return std::make_unique<SvmMethod>(s, false); }});
#endif
    m.push_back({"pointslot", false, true, 81.36, 81.43,
                 [](const MethodSettings& s) {
                     return std::make_unique<ThresholdMethod<PointSlotLike>>(s, [](const PointSlotLike& r) -> nlohmann::json {
                         return {{"tau_Re", r.threshold()}, {"tau_Re_px2", r.threshold_px2()}};
                     });
                 }});
    m.push_back({"cfp", true, true, 73.61, 71.10, [](const MethodSettings& s) { return std::make_unique<CfpMethod>(s); }});
    m.push_back({"epipolar", false, true, 60.10, 61.32,
                 [](const MethodSettings& s) {
                     return std::make_unique<ThresholdMethod<EpipolarOnly>>(s, [](const EpipolarOnly& r) -> nlohmann::json {
                         return {{"tau_D", r.threshold()}, {"tau_D_px", r.threshold_px()}};
                     });
                 }});
#ifdef MLPSLAM_HAVE_LIBSVM
    // Not in the paper: the SVM given the box context, to see what the extras are worth to a
    // learned classifier (run with --methods ...,svm+).
    m.push_back({"svm+", true, false, std::nullopt, std::nullopt,
                 [](const MethodSettings& s) { return std::make_unique<SvmMethod>(s, true); }});
#endif
    return m;
}

}  // namespace mlpslam::cli
