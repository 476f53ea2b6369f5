// mlpslam classify-eval: the paper's Table 1 on a labelled CSV. Per seed one balanced 70/20/10
// split; every method is fitted on the training part (tuned on validation where it has
// hyper-parameters) and reported on the test part: accuracy, precision, recall, F1, fitted
// parameters and inference time per 1,000 points.

#include "mlpslam/cli.hpp"
#include "mlpslam/eval_methods.hpp"

#include <mlpslam/trainer.hpp>

#include <mlpslam/atomic_file.hpp>
#include <mlpslam/baselines.hpp>
#include <mlpslam/dataset.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/metrics.hpp>
#include <mlpslam/normalization.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace mlpslam::cli {
namespace {

struct ClassifyEvalOptions {
    std::string data, train, test;
    std::uint64_t seed = 0;
    std::size_t seeds = 1;
    bool drop_ambiguous = false;
    double min_motion_px = -1.0;  // < 0: off
    std::string scaling = "log1p";
    std::string methods;  // comma-separated, empty = the default set
    std::string context_features;  // comma-separated, empty = all
    std::size_t svm_grid_points = 3000;
    bool cfp_or = false;
    std::string model, mlp_preset = "default";
    std::vector<std::size_t> mlp_hidden{64, 64};
    std::string roc, split_out;
    bool json = false;
};

/// Rows of `src` that pass the filters.
std::vector<std::size_t> kept_rows(const EvalSource& src, const ClassifyEvalOptions& o) {
    const LabelledDataset& ds = src.data;
    std::vector<double> ambiguous, motion;
    if (o.drop_ambiguous) {
        if (!ds.extra_index("ambiguous"))
            throw DataError(ds.source, 0, "--drop-ambiguous needs a column named 'ambiguous', which this file lacks");
        ambiguous = ds.extra_numbers("ambiguous");
    }
    if (o.min_motion_px >= 0.0) {
        if (!ds.extra_index("motion_px"))
            throw DataError(ds.source, 0, "--min-motion-px needs a column named 'motion_px', which this file lacks");
        motion = ds.extra_numbers("motion_px");
    }
    std::vector<std::size_t> kept;
    for (std::size_t r = 0; r < ds.size(); ++r) {
        if (!ambiguous.empty() && ambiguous[r] != 0.0) continue;
        if (!motion.empty() && ds.rows[r].label == kDynamicClass && motion[r] < o.min_motion_px) continue;
        kept.push_back(r);
    }
    std::size_t dynamic = 0;
    for (auto r : kept) dynamic += ds.rows[r].label == kDynamicClass;
    if (dynamic == 0 || dynamic == kept.size())
        throw DataError(ds.source, 0, "after the filters " + std::to_string(kept.size()) + " rows remain, " +
                                          std::to_string(dynamic) + " dynamic: both classes are needed");
    return kept;
}

std::vector<std::size_t> map_rows(std::span<const std::size_t> idx, std::span<const std::size_t> kept) {
    std::vector<std::size_t> out(idx.size());
    for (std::size_t k = 0; k < idx.size(); ++k) out[k] = kept[idx[k]];
    return out;
}

std::vector<std::uint8_t> labels_of(const EvalSource& src, std::span<const std::size_t> rows) {
    std::vector<std::uint8_t> l(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) l[k] = src.data.rows[rows[k]].label;
    return l;
}

struct SeedResult {
    ConfusionMatrix cm;
    double us_per_1k = 0.0;
    nlohmann::json params;
};

/// Best of several timed runs of classify over `part`, in microseconds per 1,000 points.
double time_classify(EvalMethod& method, const EvalPart& part, std::span<std::uint8_t> labels) {
    using clock = std::chrono::steady_clock;
    double best = std::numeric_limits<double>::infinity(), total = 0.0;
    for (int run = 0; run < 200 && (run < 3 || total < 0.05); ++run) {
        const auto t0 = clock::now();
        method.classify(part, labels);
        const double s = std::chrono::duration<double>(clock::now() - t0).count();
        best = std::min(best, s);
        total += s;
    }
    const std::size_t n = std::max<std::size_t>(1, method.timed_points(part));
    return best * 1e6 / static_cast<double>(n) * 1000.0;
}

std::string number(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string percent(double mean, double std, bool with_std) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << 100.0 * mean;
    if (with_std) s << " ± " << std::setprecision(2) << 100.0 * std;
    return s.str();
}

void classify_eval(Context& context, const ClassifyEvalOptions& o) {
    const bool generalise = !o.train.empty() || !o.test.empty();
    if (generalise && (o.train.empty() || o.test.empty()))
        throw InvalidArgument("--train and --test go together");
    if (generalise == !o.data.empty())
        throw InvalidArgument(generalise ? "give either --data or --train/--test, not both" : "--data CSV is required (or --train CSV --test CSV)");
    if (o.seeds == 0) throw InvalidArgument("--seeds must be at least 1");
    MethodSettings settings;
    settings.scaling = parse_feature_scaling(o.scaling);
    settings.svm_grid_points = o.svm_grid_points;
    settings.cfp_or = o.cfp_or;
    settings.mlp_model = o.model;
    (void)TrainerConfig::preset(o.mlp_preset);  // reject an unknown preset before any work
    settings.mlp_preset = o.mlp_preset;
    settings.mlp_hidden = o.mlp_hidden;
    if (!o.context_features.empty()) {
        settings.context_features.clear();
        std::stringstream ss(o.context_features);
        for (std::string name; std::getline(ss, name, ',');)
            settings.context_features.push_back(parse_box_context_feature(name));
    }

    const EvalSource fit_source = EvalSource::load(generalise ? o.train : o.data);
    std::unique_ptr<EvalSource> test_owned;
    if (generalise) test_owned = std::make_unique<EvalSource>(EvalSource::load(o.test));
    const EvalSource& test_source = generalise ? *test_owned : fit_source;
    const auto fit_kept = kept_rows(fit_source, o);
    const auto test_kept = generalise ? kept_rows(test_source, o) : fit_kept;

    // the methods asked for
    std::vector<MethodEntry> entries;
    {
        const auto all = eval_methods();
        if (o.methods.empty()) {
            for (const auto& e : all)
                if (e.by_default) entries.push_back(e);
        } else {
            std::stringstream ss(o.methods);
            std::string name;
            while (std::getline(ss, name, ',')) {
                auto it = std::find_if(all.begin(), all.end(), [&](const MethodEntry& e) { return e.name == name; });
                if (it == all.end()) {
                    std::string known;
                    for (const auto& e : all) known += (known.empty() ? "" : ", ") + e.name;
                    throw InvalidArgument("unknown method '" + name + "' (known: " + known + ")");
                }
                entries.push_back(*it);
            }
        }
    }
    for (const auto& e : entries)
        if (e.needs_box_context && (!fit_source.groups || !test_source.groups))
            throw DataError(!fit_source.groups ? fit_source.data.source : test_source.data.source, 0,
                            "no column named 'track': method '" + e.name +
                                "' needs each row's box (leave it out with --methods)");

    std::vector<std::vector<SeedResult>> results(entries.size());
    nlohmann::json split_sizes;
    std::string roc_text;
    Progress progress(context, "classify-eval", o.seeds * entries.size());
    for (std::size_t s = 0; s < o.seeds; ++s) {
        const std::uint64_t seed = o.seed + s;
        settings.seed = seed;
        const auto fit_labels = labels_of(fit_source, fit_kept);
        const DatasetSplit split = balanced_split(fit_labels, seed);
        std::vector<std::size_t> test_rows;
        if (generalise) {
            const auto test_labels = labels_of(test_source, test_kept);
            test_rows = map_rows(balanced_split(test_labels, seed, {0.0, 1.0, 0.0}).test, test_kept);
        } else {
            test_rows = map_rows(split.test, fit_kept);
        }
        const EvalPart train = EvalPart::make(fit_source, map_rows(split.train, fit_kept));
        const EvalPart validation = EvalPart::make(fit_source, map_rows(split.validation, fit_kept));
        const EvalPart test = EvalPart::make(test_source, std::move(test_rows));
        if (train.size() == 0 || validation.size() == 0 || test.size() == 0)
            throw DataError(fit_source.data.source, 0, "too few rows for a 70/20/10 balanced split (train " +
                                                           std::to_string(train.size()) + ", validation " +
                                                           std::to_string(validation.size()) + ", test " +
                                                           std::to_string(test.size()) + ")");
        if (s == 0) split_sizes = {{"train", train.size()}, {"test", test.size()}, {"validation", validation.size()}};
        std::vector<std::uint8_t> predicted(test.size());
        std::vector<float> scores(test.size());
        nlohmann::json svm_params;
        for (std::size_t m = 0; m < entries.size(); ++m) {
            auto method = entries[m].make(settings);
            const auto t0 = std::chrono::steady_clock::now();
            method->fit(train, validation);
            const double fit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            SeedResult r;
            r.us_per_1k = time_classify(*method, test, predicted);
            r.cm = confusion_matrix(test.labels, predicted);
            r.params = method->params();
            r.params["fit_s"] = fit_s;
            if (entries[m].name == "svm") {
                svm_params = r.params;
                svm_params["test_accuracy"] = r.cm.accuracy();
            }
            if (s == 0 && !o.roc.empty() && method->score(test, scores)) {
                for (const auto& p : roc_curve(test.labels, scores)) {
                    std::ostringstream line;
                    line << std::setprecision(9) << entries[m].name << ',' << p.threshold << ','
                         << p.false_positive_rate << ',' << p.true_positive_rate << '\n';
                    roc_text += line.str();
                }
            }
            results[m].push_back(std::move(r));
            progress.update(s * entries.size() + m + 1);
        }
        if (s == 0 && !o.split_out.empty()) {
            std::vector<std::string> scaling;
            for (auto f : error_scaling(settings.scaling)) scaling.emplace_back(to_string(f));
            auto absolute = [](const std::string& f) { return std::filesystem::absolute(f).string(); };
            nlohmann::json j{{"data", absolute(generalise ? o.train : o.data)},
                             {"test_data", absolute(generalise ? o.test : o.data)},
                             {"rows", "0-based data rows of the CSV files, header and empty lines not counted"},
                             {"seed", seed},
                             {"features", {"e_I", "e_D", "e_Re"}},
                             {"scaling", scaling},
                             {"normalisation", "z-score with the training part's mean and population std"},
                             {"train", train.rows},
                             {"validation", validation.rows},
                             {"test", test.rows}};
            if (!svm_params.is_null()) j["svm"] = svm_params;
            write_file_atomically(o.split_out, [&](std::ostream& out) { out << j.dump(1) << '\n'; });
        }
    }
    progress.finish();
    if (!o.roc.empty())
        write_file_atomically(o.roc, [&](std::ostream& out) { out << "method,threshold,fpr,tpr\n" << roc_text; });

    // aggregate: mean and sample standard deviation over seeds
    auto stats = [](const std::vector<SeedResult>& rs, auto metric) {
        double sum = 0.0;
        for (const auto& r : rs) sum += metric(r);
        const double mean = sum / static_cast<double>(rs.size());
        double ss = 0.0;
        for (const auto& r : rs) ss += (metric(r) - mean) * (metric(r) - mean);
        const double std = rs.size() > 1 ? std::sqrt(ss / static_cast<double>(rs.size() - 1)) : 0.0;
        return std::pair{mean, std};
    };
    struct Row {
        std::string name;
        std::pair<double, double> acc, prec, rec, f1, us;
        nlohmann::json params;
    };
    std::vector<Row> rows;
    for (std::size_t m = 0; m < entries.size(); ++m) {
        const auto& rs = results[m];
        Row row;
        row.name = entries[m].name;
        row.acc = stats(rs, [](const SeedResult& r) { return r.cm.accuracy(); });
        row.prec = stats(rs, [](const SeedResult& r) { return r.cm.precision(); });
        row.rec = stats(rs, [](const SeedResult& r) { return r.cm.recall(); });
        row.f1 = stats(rs, [](const SeedResult& r) { return r.cm.f1(); });
        row.us = stats(rs, [](const SeedResult& r) { return r.us_per_1k; });
        if (rs.size() == 1) {
            row.params = rs.front().params;
        } else {  // each parameter as the list of its per-seed values
            row.params = nlohmann::json::object();
            for (const auto& r : rs)
                for (auto it = r.params.begin(); it != r.params.end(); ++it) row.params[it.key()].push_back(it.value());
        }
        rows.push_back(std::move(row));
    }

    if (o.json) {
        nlohmann::json methods = nlohmann::json::array();
        for (const auto& r : rows) {
            nlohmann::json j{{"name", r.name},       {"accuracy", r.acc.first}, {"precision", r.prec.first},
                             {"recall", r.rec.first}, {"f1", r.f1.first},       {"us_per_1k", r.us.first},
                             {"params", r.params}};
            if (o.seeds > 1) {
                j["accuracy_std"] = r.acc.second;
                j["precision_std"] = r.prec.second;
                j["recall_std"] = r.rec.second;
                j["f1_std"] = r.f1.second;
                j["us_per_1k_std"] = r.us.second;
            }
            methods.push_back(std::move(j));
        }
        print_json(context, {{"methods", methods}, {"split", split_sizes}});
        return;
    }
    auto& out = context.out;
    const bool with_std = o.seeds > 1;
    out << "Classification on " << (generalise ? o.train + " -> " + o.test : o.data) << " (scaling " << o.scaling
        << (o.drop_ambiguous ? ", ambiguous dropped" : "")
        << (o.min_motion_px >= 0.0 ? ", dynamic rows with motion_px >= " + number(o.min_motion_px) : "") << "; "
        << o.seeds << (o.seeds == 1 ? " seed" : " seeds, mean ± std") << " from " << o.seed << "; split train "
        << split_sizes["train"].get<std::size_t>() << ", validation " << split_sizes["validation"].get<std::size_t>()
        << ", test " << split_sizes["test"].get<std::size_t>() << ")\n\n";
    out << "| Method | Accuracy % | F1 % | Precision % | Recall % | us / 1k points | Paper accuracy % | Paper F1 % |\n";
    out << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t m = 0; m < rows.size(); ++m) {
        const auto& r = rows[m];
        const auto& e = entries[m];
        std::ostringstream us;
        us << std::fixed << std::setprecision(1) << r.us.first;
        auto paper = [](const std::optional<double>& v) {
            if (!v) return std::string("-");
            std::ostringstream s;
            s << std::fixed << std::setprecision(2) << *v;
            return s.str();
        };
        out << "| " << r.name << " | " << percent(r.acc.first, r.acc.second, with_std) << " | "
            << percent(r.f1.first, r.f1.second, with_std) << " | " << percent(r.prec.first, r.prec.second, with_std)
            << " | " << percent(r.rec.first, r.rec.second, with_std) << " | " << us.str() << " | "
            << paper(e.paper_accuracy) << " | " << paper(e.paper_f1) << " |\n";
    }
    out << "\nFitted parameters" << (with_std ? " (per seed)" : "") << ":\n";
    for (const auto& r : rows) out << "- " << r.name << ": " << r.params.dump() << '\n';
    out << "\nPaper figures: Li and Sun, MLP-SLAM, Table 1 (their 50k-point KITTI set). cfp's time includes "
           "clustering every point of every box.\n";
}

const Register classify_eval_command{"classify-eval", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<ClassifyEvalOptions>();
    auto* cmd = app.add_subcommand("classify-eval",
                                   "Compare the dynamic/static classifiers on a labelled CSV (the paper's Table 1)");
    cmd->add_option("--data", o->data, "Labelled CSV: balanced 70/20/10 split per seed");
    cmd->add_option("--train", o->train, "Generalisation mode: fit on this CSV (its 70/10 train/validation parts)");
    cmd->add_option("--test", o->test, "Generalisation mode: test on all of this CSV (balanced)");
    cmd->add_option("--seed", o->seed, "Seed of the first split")->capture_default_str();
    cmd->add_option("--seeds", o->seeds, "Number of seeds (seed, seed+1, ...): mean and std")->capture_default_str();
    cmd->add_flag("--drop-ambiguous", o->drop_ambiguous, "Drop rows with ambiguous = 1");
    cmd->add_option("--min-motion-px", o->min_motion_px, "Drop dynamic rows with motion_px below this");
    cmd->add_option("--scaling", o->scaling, "Feature transform shared by every method: log1p (e_I, e_Re) or raw")
        ->capture_default_str();
    cmd->add_option("--methods", o->methods,
                    "Comma-separated methods (default: every paper method; svm+ only when named)");
    cmd->add_option("--context-features", o->context_features,
                    "Box-context rows for the + methods: depth_z,depth_robust_z,box_u,box_v,depth_m,group_size "
                    "(default: depth_z,depth_robust_z,box_u,box_v)");
    cmd->add_option("--svm-grid-points", o->svm_grid_points,
                    "Training points per SVM grid-search fit (0 = all; the final fit uses all)")
        ->capture_default_str();
    cmd->add_option("--model", o->model, "mlp: use this weights file (3 inputs) instead of training");
    cmd->add_option("--mlp-preset", o->mlp_preset, "Trainer preset of mlp and mlp+: default or paper")
        ->capture_default_str();
    cmd->add_option("--mlp-hidden", o->mlp_hidden, "Hidden widths of mlp and mlp+, e.g. 64,64")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_flag("--cfp-or", o->cfp_or, "cfp: dynamic if e_Re or e_D is above its threshold (default: and)");
    cmd->add_option("--roc", o->roc, "Write each method's ROC points (first seed) to this CSV");
    cmd->add_option("--split-out", o->split_out,
                    "Write the first seed's split (row indices), features and SVM parameters as JSON "
                    "(for scripts/compare_sklearn_svm.py)");
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { classify_eval(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
