// FilterPipeline per frame on real frame pairs of the shared KITTI raw drive (frames 40..60,
// 2000 ORB features, matched by projection with the ground-truth motion, the tracklets as boxes,
// each correspondence carrying its feature track's identity as StereoVo gives it): every mode,
// `full` with the model `mlpslam run` uses (data/models/default.txt) and evidence over time on, as
// it is by default, and again with the belief off (FullNoBelief: the single-frame pipeline).
// `none` (one pose, every point) is the baseline in the same program: the counter
// filter_overhead_ms of a mode is its median time per frame minus none's, and ratio_to_none its
// time over none's; Full's belief_ms is its median minus FullNoBelief's (the stage, and what its
// labels change downstream: the fine pose solves over other points), belief_stage_ms the same for
// the classifier's timing, which includes the stage (the stage alone, and the probabilities it
// reads).
//
//   build/release/bin/bench_pipeline --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <mlpslam/baselines.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pose.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/vo/sequence.hpp>

#include <benchmark/benchmark.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace mlpslam;

struct Pair {
    std::vector<Correspondence> points;
    std::vector<std::uint64_t> point_ids;  ///< the feature track of each correspondence
    std::vector<ObjectBox> boxes;
    std::vector<std::uint8_t> moving;
    cv::Mat previous_left, current_left;
    RigidMotion motion;
};

struct Frames {
    StereoCamera camera;
    std::vector<Pair> pairs;
    std::string error;
};

const Frames& frames() {
    static const Frames f = [] {
        Frames out;
        try {
            const auto date = fs::path(MLPSLAM_SHARED_DATA_DIR) / "kitti_raw" / "2011_09_26";
            vo::StereoSequence seq = vo::raw_sequence(date, "2011_09_26_drive_0001_sync");
            out.camera = seq.camera;
            opencv::StereoOrbFrontend frontend(seq.camera);
            opencv::StereoFrame previous;
            cv::Mat previous_left;
            std::vector<std::pair<int, int>> keypoint_pairs;
            std::vector<std::uint64_t> previous_ids, current_ids;
            std::uint64_t next_id = 1;
            for (std::size_t t = 40; t <= 60; ++t) {
                const auto images = seq.load_images(t);
                opencv::StereoFrame current = frontend.process(images.left, images.right);
                current_ids.assign(current.keypoints.size(), kNoPointId);
                if (t > 40) {
                    Pair p;
                    p.motion = seq.ground_truth[t].inverse() * seq.ground_truth[t - 1];
                    frontend.match(previous, current, &p.motion, p.points, &keypoint_pairs);
                    for (const auto& [ip, ic] : keypoint_pairs) {
                        const std::uint64_t id = previous_ids[static_cast<std::size_t>(ip)];
                        current_ids[static_cast<std::size_t>(ic)] = id;
                        p.point_ids.push_back(id);
                    }
                    p.boxes = seq.boxes[t];
                    p.moving = seq.box_is_moving[t];
                    p.previous_left = previous_left;
                    p.current_left = images.left;
                    out.pairs.push_back(std::move(p));
                }
                for (auto& id : current_ids)
                    if (id == kNoPointId) id = next_id++;  // a keypoint no match carried starts a track
                previous_ids.swap(current_ids);
                previous = std::move(current);
                previous_left = images.left;
            }
        } catch (const std::exception& e) {
            out.error = e.what();
        }
        return out;
    }();
    return f;
}

std::map<std::string, double>& medians() {
    static std::map<std::string, double> m;
    return m;
}

template <class Classifier>
void run_mode(benchmark::State& state, const std::string& name, FilterMode mode, Classifier classifier,
              std::optional<bool> belief = std::nullopt) {
    const Frames& f = frames();
    if (!f.error.empty()) {
        state.SkipWithError(("shared KITTI drive: " + f.error).c_str());
        return;
    }
    PipelineConfig config;
    config.mode = mode;
    DynamicBeliefConfig belief_config;
    belief_config.enabled = belief;
    FilterPipeline pipeline(config, std::move(classifier), RobustPoseSolver{}, DynamicBelief(belief_config));
    std::vector<FrameData> data(f.pairs.size());
    for (std::size_t i = 0; i < f.pairs.size(); ++i) {
        const Pair& p = f.pairs[i];
        FrameData& d = data[i];
        d.camera = f.camera;
        d.correspondences = p.points;
        d.point_ids = p.point_ids;
        d.boxes = p.boxes;
        d.box_is_moving = p.moving;
        d.previous_left = opencv::gray_view(p.previous_left);
        d.current_left = opencv::gray_view(p.current_left);
        d.motion_prior = p.motion;
        pipeline.process(d);  // warm-up
    }
    std::vector<double> per_frame, classifier_times;
    std::size_t points = 0;
    for (auto _ : state) {
        for (auto& d : data) {
            const FrameReport& r = pipeline.process(d);
            benchmark::DoNotOptimize(r.fine.motion.translation.data());
            per_frame.push_back(r.timings.total_ms);
            classifier_times.push_back(r.timings.classifier_ms);
            points += d.correspondences.size();
        }
    }
    const double median = median_in_place(std::span<double>(per_frame));
    medians()[name] = median;
    const double classifier_ms = median_in_place(std::span<double>(classifier_times));
    medians()[name + ".classifier"] = classifier_ms;
    state.counters["median_ms_per_frame"] = median;
    if (uses_classifier(mode)) state.counters["classifier_ms"] = classifier_ms;
    state.counters["points_per_frame"] = static_cast<double>(points) / static_cast<double>(per_frame.size());
    if (mode != FilterMode::None && medians().count("none")) {
        state.counters["filter_overhead_ms"] = median - medians()["none"];
        state.counters["ratio_to_none"] = median / medians()["none"];
    }
    if (name == "full" && medians().count("full_no_belief")) {
        state.counters["belief_ms"] = median - medians()["full_no_belief"];
        // the stage itself (and the probabilities it reads): FrameTimings::classifier_ms counts both
        state.counters["belief_stage_ms"] = classifier_ms - medians()["full_no_belief.classifier"];
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(per_frame.size()));
}

MlpBatchClassifier shipped_model() {
    return MlpBatchClassifier(load_mlp(fs::path(MLPSLAM_SOURCE_DIR) / "data" / "models" / "default.txt"));
}

void BM_None(benchmark::State& s) { run_mode(s, "none", FilterMode::None, NoClassifier{}); }
void BM_Oracle(benchmark::State& s) { run_mode(s, "oracle", FilterMode::Oracle, NoClassifier{}); }
void BM_BoxDrop(benchmark::State& s) { run_mode(s, "boxdrop", FilterMode::BoxDrop, NoClassifier{}); }
void BM_Boxes(benchmark::State& s) { run_mode(s, "boxes", FilterMode::Boxes, NoClassifier{}); }
void BM_FullNoBelief(benchmark::State& s) { run_mode(s, "full_no_belief", FilterMode::Full, shipped_model(), false); }
void BM_Full(benchmark::State& s) { run_mode(s, "full", FilterMode::Full, shipped_model()); }
void BM_FullPointSlot(benchmark::State& s) {
    run_mode(s, "full_pointslot", FilterMode::Full, PointSlotLike(error_scaling(FeatureScaling::Log1p)));
}

}  // namespace

BENCHMARK(BM_None)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Oracle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BoxDrop)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Boxes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullNoBelief)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Full)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FullPointSlot)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
