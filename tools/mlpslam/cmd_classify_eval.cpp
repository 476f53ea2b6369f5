// mlpslam classify-eval: the paper's Table 1 on a labelled CSV. Parses the flags, runs the
// library's protocol (include/mlpslam/eval/: filters, balanced splits over seeds, fitting,
// scoring, aggregation) and prints the table, the fitted parameters, and optionally the ROC
// points and the first seed's split.

#include "mlpslam/cli.hpp"

#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/classify/normalization.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/eval/methods.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/mlp/trainer.hpp>
#ifdef MLPSLAM_HAVE_LIBSVM
#include <mlpslam/baselines/svm.hpp>
#endif

#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

namespace mlpslam::cli {
namespace {

#ifdef MLPSLAM_HAVE_LIBSVM
using Method = eval::MethodVariant<SvmBatchClassifier>;
#else
using Method = eval::MethodVariant<>;
#endif

struct ClassifyEvalOptions {
    std::string data, test;
    std::vector<std::string> train;  // one entry per --train: a source, its files comma-separated
    std::string test_part = "all";
    std::uint64_t seed = 0;
    std::size_t seeds = 1;
    bool drop_ambiguous = false;
    std::optional<double> min_motion_px;
    std::string scaling = "log1p";
    std::string methods;           // comma-separated, empty = the default set
    std::string context_features;  // comma-separated, empty = the default
    std::size_t svm_grid_points = 3000;
    bool cfp_or = false;
    std::string model, mlp_preset = "default";
    std::vector<std::size_t> mlp_hidden{64, 64};
    std::string roc, split_out;
    bool json = false;
    bool no_timings = false;
};

Method make_method(const eval::MethodInfo& info, const eval::MethodSettings& s) {
    if (auto m = eval::make_core_method<Method>(info.name, s)) return std::move(*m);
#ifdef MLPSLAM_HAVE_LIBSVM
    SvmFitConfig c;
    c.scaling = s.scaling;
    c.grid.max_points = s.svm_grid_points;
    if (info.name == "svm+") c.context = s.context_features;
    return Method(std::in_place_type<SvmBatchClassifier>, std::move(c));
#else
    throw InvalidArgument("method '" + info.name + "' needs libsvm, which this build lacks (apt-get install libsvm-dev)");
#endif
}

nlohmann::json to_json(const FittedParams& params) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& p : params) std::visit([&](const auto& v) { j[p.name] = v; }, p.value);
    return j;
}

std::string number(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string percent(const eval::MeanStd& v, bool with_std) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << 100.0 * v.mean;
    if (with_std) s << " ± " << std::setprecision(2) << 100.0 * v.std;
    return s.str();
}

// The files of one source: comma-separated paths.
std::vector<std::filesystem::path> source_files(const std::string& list) {
    std::vector<std::filesystem::path> files;
    std::stringstream ss(list);
    for (std::string f; std::getline(ss, f, ',');) {
        if (f.empty()) throw InvalidArgument("empty file name in the source '" + list + "'");
        files.emplace_back(f);
    }
    if (files.empty()) throw InvalidArgument("a source names no file");
    return files;
}

bool same_files(const std::vector<std::filesystem::path>& a, const std::vector<std::filesystem::path>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (std::filesystem::weakly_canonical(a[k]) != std::filesystem::weakly_canonical(b[k])) return false;
    return true;
}

void classify_eval(Context& context, const ClassifyEvalOptions& o) {
    const bool generalise = !o.train.empty() || !o.test.empty();
    if (generalise && (o.train.empty() || o.test.empty())) throw InvalidArgument("--train and --test go together");
    if (!generalise && o.test_part != "all") throw InvalidArgument("--test-part goes with --train/--test");
    if (!o.split_out.empty() && o.train.size() > 1) throw InvalidArgument("--split-out needs a single --train source");
    if (generalise == !o.data.empty())
        throw InvalidArgument(generalise ? "give either --data or --train/--test, not both"
                                         : "--data CSV is required (or --train CSV --test CSV)");
    if (o.seeds == 0) throw InvalidArgument("--seeds must be at least 1");
    eval::MethodSettings settings;
    settings.scaling = parse_feature_scaling(o.scaling);
    settings.svm_grid_points = o.svm_grid_points;
    settings.cfp_or = o.cfp_or;
    settings.mlp_model = o.model;
    (void)TrainerConfig::preset(o.mlp_preset);  // reject an unknown preset before any work
    settings.mlp_preset = o.mlp_preset;
    settings.mlp_hidden = o.mlp_hidden;
    if (!o.context_features.empty()) settings.context_features = parse_box_context_features(o.context_features);
    {  // the MLP's widths against the limits, before any work
        std::vector<std::size_t> w{kErrorFeatureCount + settings.context_features.size()};
        w.insert(w.end(), o.mlp_hidden.begin(), o.mlp_hidden.end());
        w.push_back(kMlpOutputs);
        MlpModel::check_widths(w);
    }

    std::vector<eval::MethodInfo> methods;
    if (o.methods.empty()) {
        for (const auto& m : eval::method_table()) {
#ifndef MLPSLAM_HAVE_LIBSVM
            if (m.needs_libsvm) continue;
#endif
            if (m.by_default) methods.push_back(m);
        }
    } else {
        std::stringstream ss(o.methods);
        for (std::string name; std::getline(ss, name, ',');) {
            methods.push_back(eval::find_method(name));
#ifndef MLPSLAM_HAVE_LIBSVM
            if (methods.back().needs_libsvm)
                throw InvalidArgument("method '" + name + "' needs libsvm, which this build lacks");
#endif
        }
    }

    // every source once: a --test naming the same files as a --train is that source itself, so
    // the protocol scores it on its test split only
    std::vector<std::vector<std::filesystem::path>> fit_paths;
    for (const auto& t : generalise ? o.train : std::vector<std::string>{o.data}) fit_paths.push_back(source_files(t));
    std::vector<std::unique_ptr<eval::EvalData>> fit_owned;
    std::vector<const eval::EvalData*> fit_sources;
    for (const auto& files : fit_paths) {
        fit_owned.push_back(std::make_unique<eval::EvalData>(eval::EvalData::load_pool(files)));
        fit_sources.push_back(fit_owned.back().get());
    }
    const eval::EvalData* test_source = nullptr;
    std::unique_ptr<eval::EvalData> test_owned;
    if (generalise) {
        const auto test_files = source_files(o.test);
        for (std::size_t k = 0; k < fit_paths.size(); ++k)
            if (same_files(fit_paths[k], test_files)) test_source = fit_sources[k];
        if (!test_source) {
            test_owned = std::make_unique<eval::EvalData>(eval::EvalData::load_pool(test_files));
            test_source = test_owned.get();
        }
    }
    for (const auto& m : methods) {
        const eval::EvalData* lacking = test_source && !test_source->has_box_context() ? test_source : nullptr;
        for (const auto* f : fit_sources)
            if (!f->has_box_context()) lacking = f;
        if (m.needs_box_context && lacking)
            throw DataError(lacking->data.source, 0,
                            "no column named 'track': method '" + m.name + "' needs each row's box (leave it out with --methods)");
    }
    eval::ProtocolConfig config;
    config.filter.drop_ambiguous = o.drop_ambiguous;
    config.filter.min_motion_px = o.min_motion_px;
    config.first_seed = o.seed;
    config.seeds = o.seeds;
    const eval::EvalProtocol protocol =
        generalise ? eval::EvalProtocol(fit_sources, test_source,
                                        o.test_part == "test" ? eval::TestPart::Split : eval::TestPart::All, config)
                   : eval::EvalProtocol(*fit_sources.front(), config);

    std::vector<std::vector<eval::MethodRun>> runs(methods.size());
    nlohmann::json split_sizes;
    std::string roc_text;
    Progress progress(context, "classify-eval", o.seeds * methods.size());
    for (std::size_t s = 0; s < protocol.seeds(); ++s) {
        const eval::EvalParts parts = protocol.parts(s);
        if (s == 0)
            split_sizes = {{"train", parts.train.size()}, {"test", parts.test.size()}, {"validation", parts.validation.size()}};
        eval::RunOptions run_options;
        run_options.timings = !o.no_timings;
        run_options.scores = s == 0 && !o.roc.empty();
        nlohmann::json svm_params;
        for (std::size_t m = 0; m < methods.size(); ++m) {
            Method method = make_method(methods[m], settings);
            eval::MethodRun r = std::visit([&](auto& c) { return eval::run_method(c, parts, run_options); }, method);
            if (methods[m].name == "svm") {
                svm_params = to_json(r.params);
                svm_params["test_accuracy"] = r.confusion.accuracy();
            }
            if (!r.test_scores.empty()) {
                for (const auto& p : roc_curve(parts.test.labels, r.test_scores)) {
                    std::ostringstream line;
                    line << std::setprecision(9) << methods[m].name << ',' << p.threshold << ','
                         << p.false_positive_rate << ',' << p.true_positive_rate << '\n';
                    roc_text += line.str();
                }
            }
            runs[m].push_back(std::move(r));
            progress.update(s * methods.size() + m + 1);
        }
        if (s == 0 && !o.split_out.empty()) {
            std::vector<std::string> scaling;
            for (auto f : error_scaling(settings.scaling)) scaling.emplace_back(to_string(f));
            auto absolute = [](const std::string& f) { return std::filesystem::absolute(f).string(); };
            nlohmann::json j{{"data", absolute(generalise ? o.train.front() : o.data)},
                             {"test_data", absolute(generalise ? o.test : o.data)},
                             {"rows", "0-based data rows of the CSV files, header and empty lines not counted"},
                             {"seed", parts.seed},
                             {"features", {"e_I", "e_D", "e_Re"}},
                             {"scaling", scaling},
                             {"normalisation", "z-score with the training part's mean and population std"},
                             {"train", parts.train.rows},
                             {"validation", parts.validation.rows},
                             {"test", parts.test.rows}};
            if (!svm_params.is_null()) j["svm"] = svm_params;
            write_file_atomically(o.split_out, [&](std::ostream& out) { out << json_text(j, 1) << '\n'; });
        }
    }
    progress.finish();
    if (!o.roc.empty())
        write_file_atomically(o.roc, [&](std::ostream& out) { out << "method,threshold,fpr,tpr\n" << roc_text; });

    // per method: the summary, and the parameters (one object, or each as its list over seeds)
    const bool timings = !o.no_timings;
    std::vector<eval::MethodSummary> summaries;
    std::vector<nlohmann::json> params;
    for (const auto& rs : runs) {
        summaries.push_back(eval::summarise(rs));
        nlohmann::json p = nlohmann::json::object();
        for (const auto& r : rs) {
            nlohmann::json one = to_json(r.params);
            if (timings) one["fit_s"] = r.fit_s;
            if (rs.size() == 1) p = std::move(one);
            else
                for (auto it = one.begin(); it != one.end(); ++it) p[it.key()].push_back(it.value());
        }
        params.push_back(std::move(p));
    }

    if (o.json) {
        nlohmann::json out = nlohmann::json::array();
        for (std::size_t m = 0; m < methods.size(); ++m) {
            const auto& r = summaries[m];
            nlohmann::json j{{"name", methods[m].name}, {"accuracy", r.accuracy.mean}, {"precision", r.precision.mean},
                             {"recall", r.recall.mean},  {"f1", r.f1.mean},             {"params", params[m]}};
            if (timings) j["us_per_1k"] = r.us_per_1k.mean;
            if (o.seeds > 1) {
                j["accuracy_std"] = r.accuracy.std;
                j["precision_std"] = r.precision.std;
                j["recall_std"] = r.recall.std;
                j["f1_std"] = r.f1.std;
                if (timings) j["us_per_1k_std"] = r.us_per_1k.std;
            }
            out.push_back(std::move(j));
        }
        print_json(context, {{"methods", out}, {"split", split_sizes}});
        return;
    }
    auto& out = context.out;
    const bool with_std = o.seeds > 1;
    std::string fitted;
    for (const auto& t : o.train) fitted += (fitted.empty() ? "" : " and ") + t;
    out << "Classification on "
        << (generalise ? fitted + " -> " + o.test + (o.test_part == "test" ? " (its test split)" : "") : o.data)
        << " (scaling " << o.scaling
        << (o.drop_ambiguous ? ", ambiguous dropped" : "")
        << (o.min_motion_px ? ", dynamic rows with motion_px >= " + number(*o.min_motion_px) : "") << "; " << o.seeds
        << (o.seeds == 1 ? " seed" : " seeds, mean ± std") << " from " << o.seed << "; split train "
        << split_sizes["train"].get<std::size_t>() << ", validation " << split_sizes["validation"].get<std::size_t>()
        << ", test " << split_sizes["test"].get<std::size_t>() << ")\n\n";
    out << "| Method | Accuracy % | F1 % | Precision % | Recall % | us / 1k points | Paper accuracy % | Paper F1 % |\n";
    out << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t m = 0; m < methods.size(); ++m) {
        const auto& r = summaries[m];
        const auto& e = methods[m];
        std::ostringstream us;
        if (timings) us << std::fixed << std::setprecision(1) << r.us_per_1k.mean;
        else us << '-';
        auto paper = [](const std::optional<double>& v) {
            if (!v) return std::string("-");
            std::ostringstream s;
            s << std::fixed << std::setprecision(2) << *v;
            return s.str();
        };
        out << "| " << e.name << " | " << percent(r.accuracy, with_std) << " | " << percent(r.f1, with_std) << " | "
            << percent(r.precision, with_std) << " | " << percent(r.recall, with_std) << " | " << us.str() << " | "
            << paper(e.paper_accuracy) << " | " << paper(e.paper_f1) << " |\n";
    }
    out << "\nFitted parameters" << (with_std ? " (per seed)" : "") << ":\n";
    for (std::size_t m = 0; m < methods.size(); ++m) out << "- " << methods[m].name << ": " << json_text(params[m]) << '\n';
    out << "\nPaper figures: Li and Sun, MLP-SLAM, Table 1 (their 50k-point KITTI set). cfp's time includes "
           "clustering every point of the test part's boxes.\n";
}

const Register classify_eval_command{"classify-eval", [](CLI::App& app, Context& context) {
    auto o = std::make_shared<ClassifyEvalOptions>();
    auto* cmd = app.add_subcommand("classify-eval",
                                   "Compare the dynamic/static classifiers on a labelled CSV (the paper's Table 1)");
    cmd->add_option("--data", o->data, "Labelled CSV: balanced 70/20/10 split per seed");
    cmd->add_option("--train", o->train,
                    "Generalisation mode: fit on this source's 70/10 train/validation parts; comma-separated CSVs "
                    "are pooled into one source; repeat for more sources, each split on its own")
        ->allow_extra_args(false);
    cmd->add_option("--test", o->test, "Generalisation mode: test on this source (comma-separated CSVs pooled)");
    cmd->add_option("--test-part", o->test_part,
                    "all: every filtered row of --test, balanced; test: the test part of its own 70/20/10 split "
                    "(the rows --data scores; required when --test is also a --train source)")
        ->check(CLI::IsMember({"all", "test"}))
        ->capture_default_str();
    cmd->add_option("--seed", o->seed, "Seed of the first split")->capture_default_str();
    cmd->add_option("--seeds", o->seeds, "Number of seeds (seed, seed+1, ...): mean and std")->capture_default_str();
    cmd->add_flag("--drop-ambiguous", o->drop_ambiguous, "Drop rows with ambiguous = 1");
    cmd->add_option("--min-motion-px", o->min_motion_px, "Drop dynamic rows with motion_px below this")
        ->check(finite_non_negative());
    cmd->add_option("--scaling", o->scaling, "Feature transform shared by every method: log1p (e_I, e_Re) or raw")
        ->check(CLI::IsMember({"log1p", "raw"}))
        ->capture_default_str();
    cmd->add_option("--methods", o->methods,
                    "Comma-separated methods (default: every paper method; svm+ only when named)");
    cmd->add_option("--context-features", o->context_features,
                    "Box-context rows for the + methods: " + box_context_feature_list(",") +
                        " (default: depth_z,depth_robust_z,box_u,box_v)");
    cmd->add_option("--svm-grid-points", o->svm_grid_points,
                    "Training points per SVM grid-search fit (0 = all; the final fit uses all)")
        ->capture_default_str();
    cmd->add_option("--model", o->model, "mlp: use this weights file instead of training (it reads the inputs it names)");
    cmd->add_option("--mlp-preset", o->mlp_preset, "Trainer preset of mlp and mlp+: default or paper")
        ->check(CLI::IsMember({"paper", "default"}))
        ->capture_default_str();
    cmd->add_option("--mlp-hidden", o->mlp_hidden, "Hidden widths of mlp and mlp+, e.g. 64,64")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_flag("--cfp-or", o->cfp_or, "cfp: dynamic if e_Re or e_D is above its threshold (default: and)");
    cmd->add_option("--roc", o->roc, "Write each method's ROC points (first seed) to this CSV");
    cmd->add_option("--split-out", o->split_out,
                    "Write the first seed's split (row indices), features and SVM parameters as JSON "
                    "(for scripts/compare_sklearn_svm.py)");
    cmd->add_flag("--no-timings", o->no_timings,
                  "Leave out every time (us_per_1k, fit_s), so that two runs compare byte for byte");
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->callback([&context, o] { classify_eval(context, *o); });
}};

}  // namespace
}  // namespace mlpslam::cli
