// orbslam2_hooks.cpp: the hooks of mlpslam_orbslam2_hooks.h and the Filters behind them. Built
// into libORB_SLAM2 by examples/orbslam2/orbslam2_host.cmake (as C++20; ORB-SLAM2's own files stay
// C++14).

#include "mlpslam_orbslam2_hooks.h"
#include "orbslam2_adapter.hpp"
#include "orbslam2_filters.hpp"

#include <mlpslam/frontend.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pose.hpp>
#include <mlpslam/vo/vo_run.hpp>

#include "Frame.h"
#include "KeyFrame.h"
#include "MapPoint.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <unordered_map>
#include <utility>

namespace mlpslam::orbslam2 {
namespace {

using Clock = std::chrono::steady_clock;

// The verdict on a keypoint of the current frame.
constexpr std::uint8_t kKeep = 0;       // static: pose and map
constexpr std::uint8_t kRefuse = 1;     // out of the pose and the map
constexpr std::uint8_t kProbation = 3;  // out of the pose; may become a map point (Impl::probation)
constexpr std::uint8_t kUnjudged = 2;   // scratch: no correspondence judged it yet

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// The mode's pipeline behind one interface (one virtual call per frame, none per point).
struct Judge {
    virtual ~Judge() = default;
    virtual const FrameReport& process(FrameData& frame) = 0;
    [[nodiscard]] virtual bool refuses_unjudged(float u, float v, std::span<const ObjectBox> boxes,
                                                std::span<const std::uint8_t> moving) const = 0;
};

template <class Classifier>
struct JudgeWith final : Judge {
    FilterPipeline<Classifier, RobustPoseSolver> pipeline;
    JudgeWith(const PipelineConfig& config, Classifier classifier, RobustPoseSolver solver, DynamicBelief belief)
        : pipeline(config, std::move(classifier), std::move(solver), std::move(belief)) {}
    const FrameReport& process(FrameData& frame) override { return pipeline.process(frame); }
    bool refuses_unjudged(float u, float v, std::span<const ObjectBox> boxes,
                          std::span<const std::uint8_t> moving) const override {
        return pipeline.refuses_unjudged(u, v, boxes, moving);
    }
};

std::atomic<Filters*> g_filters{nullptr};

}  // namespace

struct Filters::Impl {
    FilterSettings settings;
    std::unique_ptr<Judge> judge;
    std::optional<double> rule_accuracy;
    FrameInput input;
    OrbFramePair pair;
    FramePairer pairer;
    FrameData data;
    FrontendFrameStorage storage;
    std::vector<std::uint64_t> point_ids;  // per correspondence: its map point's mnId + 1, 0 for a box match
    // The last judged frame: its ORB-SLAM2 id and the verdict on each keypoint.
    long long judged_frame = -1;
    std::vector<std::uint8_t> refused;  // kKeep, kRefuse or kProbation
    // In the classifier modes with boxes an in-box keypoint no correspondence judged is on
    // probation: out of this frame's pose, but it may become a map point, which the next frame
    // then judges as a shared map point (ORB-SLAM2 pairs only map points; refusing it from the
    // map would keep every new in-box point, a parked car's too, out of the map for good). The
    // modes that drop boxes outright (oracle, boxdrop, boxes) refuse it.
    bool probation = false;
    // The last frame's pose at the previous call (frame before_last_index - 1): with this call's
    // last frame it gives the last frame pair's motion.
    cv::Mat before_last_tcw;
    std::size_t before_last_index = static_cast<std::size_t>(-2);
    std::size_t keyframes = 0;
    // The filters' last verdict on each map point they judged as a shared map point, by
    // MapPoint::mnId: the frame index and whether it was refused. A keypoint on probation that
    // the local-map search (or TrackReferenceKeyFrame's BoW search) matched to a map point
    // follows that verdict when it is recent (kVerdictFrames); a map point without one is kept.
    struct Verdict {
        std::size_t frame = 0;
        bool refused = false;
    };
    std::unordered_map<unsigned long, Verdict> verdicts;
    static constexpr std::size_t kVerdictFrames = 30;

    // Whether a keypoint on probation matched to `mp` leaves the pose.
    bool probation_refuses(const ORB_SLAM2::MapPoint* mp) const {
        const auto it = verdicts.find(mp->mnId);
        return it != verdicts.end() && it->second.refused && input.index - it->second.frame <= kVerdictFrames;
    }
    // Whether the filters refused `mp` in this frame's pairing.
    bool refused_now(const ORB_SLAM2::MapPoint* mp) const {
        const auto it = verdicts.find(mp->mnId);
        return it != verdicts.end() && it->second.refused && it->second.frame == input.index;
    }
    void forget_old_verdicts() {
        if (verdicts.size() < 50000) return;
        for (auto it = verdicts.begin(); it != verdicts.end();)
            it = input.index - it->second.frame > kVerdictFrames ? verdicts.erase(it) : std::next(it);
    }
    std::vector<FrameRecord> records;
    mutable std::mutex keyframes_mutex;
    std::unordered_map<unsigned long, std::vector<std::uint8_t>> keyframe_refused;  // by KeyFrame::mnId

    // Whether (u, v) lies in a box of a potentially dynamic class.
    bool in_boxes(float u, float v) const {
        for (const ObjectBox& b : input.boxes)
            if (b.box.is_valid() && is_potentially_dynamic(b.object_class) && b.box.contains(u, v)) return true;
        return false;
    }
    // The verdict on a keypoint no correspondence judged.
    std::uint8_t unjudged(float u, float v) const {
        if (!judge->refuses_unjudged(u, v, input.boxes, input.moving)) return kKeep;
        return probation ? kProbation : kRefuse;
    }

    // The refused mask of `frame`: the judged one when the filters saw it, else the unjudged
    // rule on every keypoint (the first frame, a relocalised one).
    const std::vector<std::uint8_t>& mask_of(const ORB_SLAM2::Frame& frame) {
        if (judged_frame != static_cast<long long>(frame.mnId) || refused.size() != static_cast<std::size_t>(frame.N)) {
            refused.assign(static_cast<std::size_t>(frame.N), 0);
            for (int i = 0; i < frame.N; ++i)
                refused[static_cast<std::size_t>(i)] = unjudged(frame.mvKeysUn[i].pt.x, frame.mvKeysUn[i].pt.y);
            judged_frame = static_cast<long long>(frame.mnId);
        }
        return refused;
    }
};

Filters::Filters(const FilterSettings& settings) : impl_(std::make_unique<Impl>()) {
    impl_->settings = settings;
    impl_->probation = settings.probation && uses_classifier(settings.mode) && uses_boxes(settings.mode);
    settings.belief.validate();
    check_evidence_setting(settings.mode, settings.belief.enabled);
    PipelineConfig config;
    config.mode = settings.mode;
    config.final_pose = FinalPose::Host;  // ORB-SLAM2's PoseOptimization solves it
    RobustPoseSolverConfig solver;
    solver.ransac.seed = settings.seed;
    impl_->rule_accuracy = vo::with_mode_classifier(vo::ModeClassifierSource{settings.mode, settings.model, {}, settings.fit_on},
                                                    [&](auto classifier) {
                                                        using C = decltype(classifier);
                                                        impl_->judge = std::make_unique<JudgeWith<C>>(
                                                            config, std::move(classifier), RobustPoseSolver(solver),
                                                            DynamicBelief(settings.belief));
                                                    });
}

Filters::~Filters() = default;

void Filters::begin_frame(FrameInput input) {
    impl_->input = std::move(input);
    impl_->judged_frame = -1;  // ORB-SLAM2 restarts frame ids after a reset: never reuse a mask
}

void Filters::filter_tracked_frame(const ORB_SLAM2::Frame& last, ORB_SLAM2::Frame& current) {
    Impl& m = *impl_;
    const auto start = Clock::now();
    m.pair.last = &last;
    m.pair.current = &current;
    m.pair.camera = camera_of(current);
    if (uses_boxes(m.settings.mode)) m.pair.boxes = m.input.boxes;  // no box matches in none and mlp
    else m.pair.boxes.clear();
    m.pair.left = m.input.left;
    m.pair.previous_left = m.input.previous_left;
    // T_{t<-t-1}: ORB-SLAM2's prediction; TrackReferenceKeyFrame starts from the last pose
    // (exactly the identity), so there the last frame pair's motion predicts better (KITTI moves
    // about 1 m a frame: the identity leaves most box matches outside the search window).
    RigidMotion prior = motion_between(last.mTcw, current.mTcw).value_or(RigidMotion{});
    const bool same_pose = cv::countNonZero(last.mTcw != current.mTcw) == 0;
    if (same_pose && m.before_last_index + 1 == m.input.index && m.before_last_tcw.rows == 4)
        prior = motion_between(m.before_last_tcw, last.mTcw).value_or(prior);
    if (m.before_last_index != m.input.index) {  // (a second call for the same frame keeps it)
        last.mTcw.copyTo(m.before_last_tcw);  // same 4x4 every frame: no allocation once warm
        m.before_last_index = m.input.index;
    }
    m.pairer.pair(m.pair, prior);
    bind_frontend_frame(m.pair, prior, m.data, m.storage);
    m.data.box_is_moving = m.input.moving;
    // evidence over time follows ORB-SLAM2's map points; a second call for the same frame
    // (TrackWithMotionModel failed, TrackReferenceKeyFrame) replaces the first one's evidence
    m.point_ids.resize(m.pair.correspondences.size());
    for (std::size_t k = 0; k < m.point_ids.size(); ++k) {
        const ORB_SLAM2::MapPoint* mp = current.mvpMapPoints[m.pair.current_keypoint[k]];
        m.point_ids[k] = m.pair.by_map_point[k] != 0 && mp != nullptr ? static_cast<std::uint64_t>(mp->mnId) + 1 : 0;
    }
    m.data.point_ids = m.point_ids;
    m.data.repeat_of_last_frame = !m.records.empty() && m.records.back().frame == m.input.index;
    const auto tp = Clock::now();
    const FrameReport& report = m.judge->process(m.data);
    FrameRecord rec;
    rec.pipeline_ms = ms_since(tp);
    // which keypoints are refused: judged ones by their label, the others by the boxes
    m.refused.assign(static_cast<std::size_t>(current.N), kUnjudged);
    m.forget_old_verdicts();
    for (std::size_t k = 0; k < m.pair.correspondences.size(); ++k) {
        const int i = m.pair.current_keypoint[k];
        const bool refused = FilterPipeline<NoClassifier, RobustPoseSolver>::refuses(m.data.labels[k]);
        m.refused[static_cast<std::size_t>(i)] = refused ? kRefuse : kKeep;
        if (m.pair.by_map_point[k] != 0) m.verdicts[current.mvpMapPoints[i]->mnId] = {m.input.index, refused};
    }
    for (int i = 0; i < current.N; ++i) {
        std::uint8_t& r = m.refused[static_cast<std::size_t>(i)];
        const cv::Point2f& p = current.mvKeysUn[i].pt;
        const bool in_box = m.in_boxes(p.x, p.y);
        rec.in_boxes += in_box;
        if (r == kUnjudged) {
            rec.unjudged_in_boxes += in_box;
            rec.unjudged_with_depth += in_box && current.mvDepth[i] > 0;
            r = m.unjudged(p.x, p.y);
        }
        if (r == kKeep) continue;
        rec.refused += r == kRefuse;
        rec.probation += r == kProbation;
        if (r == kProbation && current.mvpMapPoints[i] != nullptr && !m.probation_refuses(current.mvpMapPoints[i])) continue;
        if (current.mvpMapPoints[i] != nullptr) {
            current.mvpMapPoints[i] = nullptr;
            current.mvbOutlier[i] = false;
            ++rec.refused_matched;
        }
    }
    m.judged_frame = static_cast<long long>(current.mnId);
    rec.frame = m.input.index;
    rec.correspondences = m.pair.correspondences.size();
    for (auto b : m.pair.by_map_point) rec.box_matches += b == 0;
    rec.candidates = report.candidates;
    rec.coarse_ok = report.coarse.ok;
    rec.ms = ms_since(start);
    // TrackWithMotionModel failing hands the frame to TrackReferenceKeyFrame: one record a frame
    if (!m.records.empty() && m.records.back().frame == rec.frame) rec.ms += m.records.back().ms, m.records.back() = rec;
    else m.records.push_back(rec);
}

void Filters::refuse_local_map_matches(ORB_SLAM2::Frame& current) {
    Impl& m = *impl_;
    const bool judged = m.judged_frame == static_cast<long long>(current.mnId);
    const std::vector<std::uint8_t>& refused = m.mask_of(current);
    std::size_t emptied = 0, kept = 0;
    for (int i = 0; i < current.N; ++i) {
        const std::uint8_t r = refused[static_cast<std::size_t>(i)];
        ORB_SLAM2::MapPoint* mp = current.mvpMapPoints[i];
        if (mp == nullptr) continue;
        // the search can match a map point refused this frame to another keypoint: refused too
        if (r == kKeep && !m.refused_now(mp)) continue;
        if (r == kProbation && !m.probation_refuses(mp)) {
            ++kept;
            continue;
        }
        current.mvpMapPoints[i] = nullptr;
        current.mvbOutlier[i] = false;
        ++emptied;
    }
    if (judged && !m.records.empty() && m.records.back().frame == m.input.index)
        m.records.back().local_map_refused = emptied, m.records.back().local_map_probation_kept = kept;
}

bool Filters::refuses_keypoint(const ORB_SLAM2::Frame& frame, int index) {
    const std::vector<std::uint8_t>& refused = impl_->mask_of(frame);
    return index >= 0 && static_cast<std::size_t>(index) < refused.size() && refused[static_cast<std::size_t>(index)] == kRefuse;
}

void Filters::remember_keyframe(const ORB_SLAM2::Frame& frame, const ORB_SLAM2::KeyFrame* keyframe) {
    if (keyframe == nullptr) return;
    ++impl_->keyframes;
    std::vector<std::uint8_t> mask = impl_->mask_of(frame);
    for (auto& v : mask) v = v == kRefuse ? 1 : 0;  // probation ends with the frame
    const std::lock_guard lock(impl_->keyframes_mutex);
    impl_->keyframe_refused[keyframe->mnId] = std::move(mask);
}

bool Filters::keyframe_refuses(const ORB_SLAM2::KeyFrame* keyframe, int index) const {
    if (keyframe == nullptr || index < 0) return false;
    const std::lock_guard lock(impl_->keyframes_mutex);
    const auto it = impl_->keyframe_refused.find(keyframe->mnId);
    return it != impl_->keyframe_refused.end() && static_cast<std::size_t>(index) < it->second.size() &&
           it->second[static_cast<std::size_t>(index)] != 0;
}

const std::vector<FrameRecord>& Filters::records() const noexcept { return impl_->records; }
std::optional<double> Filters::rule_test_accuracy() const noexcept { return impl_->rule_accuracy; }
FilterMode Filters::mode() const noexcept { return impl_->settings.mode; }
std::size_t Filters::keyframes() const noexcept { return impl_->keyframes; }

void install_filters(Filters* filters) noexcept { g_filters.store(filters); }

}  // namespace mlpslam::orbslam2

namespace mlpslam_orbslam2 {
namespace {

// ORB-SLAM2's tracking is not exception-safe and its other threads would go on calling the
// hooks: an error in the filters ends the process, saying what it was.
template <class Call>
auto guarded(const char* hook, Call&& call) noexcept {
    try {
        return call();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mlpslam (%s inside ORB-SLAM2): %s\n", hook, e.what());
    } catch (...) {
        std::fprintf(stderr, "mlpslam (%s inside ORB-SLAM2): unknown error\n", hook);
    }
    std::abort();
}

}  // namespace

using mlpslam::orbslam2::g_filters;

void filter_tracked_frame(const ORB_SLAM2::Frame& last, ORB_SLAM2::Frame& current) {
    if (auto* f = g_filters.load()) guarded("filter_tracked_frame", [&] { f->filter_tracked_frame(last, current); });
}
void refuse_local_map_matches(ORB_SLAM2::Frame& current) {
    if (auto* f = g_filters.load()) guarded("refuse_local_map_matches", [&] { f->refuse_local_map_matches(current); });
}
bool refuses_keypoint(const ORB_SLAM2::Frame& frame, int index) {
    auto* f = g_filters.load();
    return f != nullptr && guarded("refuses_keypoint", [&] { return f->refuses_keypoint(frame, index); });
}
void remember_keyframe(const ORB_SLAM2::Frame& frame, const ORB_SLAM2::KeyFrame* keyframe) {
    if (auto* f = g_filters.load()) guarded("remember_keyframe", [&] { f->remember_keyframe(frame, keyframe); });
}
bool keyframe_refuses(const ORB_SLAM2::KeyFrame* keyframe, int index) {
    const auto* f = g_filters.load();
    return f != nullptr && guarded("keyframe_refuses", [&] { return f->keyframe_refuses(keyframe, index); });
}

}  // namespace mlpslam_orbslam2
