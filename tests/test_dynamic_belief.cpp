// DynamicBelief (stages/dynamic_belief.hpp): evidence over time per feature track and per object,
// on scripted probabilities: the single-frame start, a parked car through a noisy frame, a weak
// mover adding up, a car that pulls away, repeats of a frame, forgetting, no allocation after
// warm-up, the settings it refuses, the pipeline that hands it its candidates, and the plain
// rule (a test-local reference) matched bit for bit on random streets.

#include "alloc_counter.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/radix_sort.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/stages/dynamic_belief.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

using namespace mlpslam;

namespace {

/// One object's points in one frame: the same ids every frame, one probability for all.
struct ObjectFrame {
    std::vector<float> p;
    std::vector<std::uint8_t> verdict;
    std::vector<std::uint64_t> ids;
    std::vector<int> tracks;
    std::vector<std::uint8_t> labels;

    ObjectFrame(std::size_t n, std::uint64_t first_id, int track) : p(n), verdict(n), ids(n), tracks(n, track), labels(n) {
        std::iota(ids.begin(), ids.end(), first_id);
    }
    ObjectFrame& with(float probability) {
        for (std::size_t k = 0; k < p.size(); ++k) p[k] = probability, verdict[k] = probability > 0.5f ? 1 : 0;
        return *this;
    }
    std::size_t update(DynamicBelief& b, bool repeat = false) {
        return b.update(CandidateEvidence{p, verdict, ids, tracks, repeat}, labels);
    }
    [[nodiscard]] std::size_t dynamic() const { return static_cast<std::size_t>(std::count(labels.begin(), labels.end(), 1)); }
};

DynamicBeliefConfig enabled() {
    DynamicBeliefConfig c;
    c.enabled = true;
    return c;
}

/// Enabled, the beliefs also taking refusals back.
DynamicBeliefConfig overruling() {
    DynamicBeliefConfig c = enabled();
    c.keep_frame_refusals = false;
    return c;
}

}  // namespace

TEST_CASE("DynamicBelief disabled passes the verdicts through", "[belief]") {
    // unset, the caller's default decides (FilterPipeline passes its mode's); alone it acts
    const DynamicBelief unset;
    CHECK(unset.enabled());
    CHECK(unset.enabled(true));
    CHECK_FALSE(unset.enabled(false));
    DynamicBeliefConfig off;
    off.enabled = false;
    DynamicBelief b(off);
    CHECK_FALSE(b.enabled());
    CHECK_FALSE(b.enabled(true));
    ObjectFrame f(6, 1, 3);
    for (int t = 0; t < 5; ++t) {
        f.with(t % 2 ? 0.9f : 0.1f);
        CHECK(f.update(b) == 0);
        CHECK(f.labels == f.verdict);
    }
    CHECK(b.remembered_points() == 0);
}

TEST_CASE("DynamicBelief: new points of a new object get the single-frame decision", "[belief]") {
    DynamicBelief b(enabled());
    ObjectFrame f(4, 1, 7);
    f.p = {0.2f, 0.7f, 0.49f, 0.51f};
    f.verdict = {0, 1, 0, 1};
    CHECK(f.update(b) == 0);
    CHECK(f.labels == f.verdict);
    CHECK(b.remembered_points() == 4);
    CHECK(b.remembered_objects() == 1);
}

TEST_CASE("DynamicBelief overruling: a parked car keeps its points through one noisy frame", "[belief]") {
    DynamicBelief b(overruling());
    ObjectFrame car(20, 100, 5);
    for (int t = 0; t < 20; ++t) {
        car.with(0.1f).update(b);
        CHECK(car.dynamic() == 0);
    }
    CHECK(b.object_belief(5) == Approx(-4.0f));  // at the cap
    // one frame in which every error of the car looks dynamic
    const std::size_t changed = car.with(0.9f).update(b);
    CHECK(car.dynamic() == 0);
    CHECK(changed == 20);
    // and a new point of the car seen in that frame (no history) is kept by the car's belief
    DynamicBelief b2(overruling());
    for (int t = 0; t < 20; ++t) car.with(0.1f).update(b2);
    ObjectFrame both(21, 100, 5);
    both.ids[20] = 999;
    both.with(0.1f);
    both.p[20] = 0.9f, both.verdict[20] = 1;
    both.update(b2);
    CHECK(both.labels[20] == 0);
}

TEST_CASE("DynamicBelief by default keeps the classifier's refusals and only adds its own", "[belief]") {
    DynamicBelief b(enabled());
    REQUIRE(b.config().keep_frame_refusals);
    ObjectFrame car(20, 100, 5);
    for (int t = 0; t < 20; ++t) car.with(0.1f).update(b);
    CHECK(car.with(0.9f).update(b) == 0);  // the noisy frame's refusals stand: that frame's outliers
    CHECK(car.dynamic() == 20);
    CHECK(b.object_belief(5) < 0.0f);      // while the car is still believed static
}

TEST_CASE("DynamicBelief: a mover whose single-frame probabilities hover at the threshold is caught", "[belief]") {
    DynamicBelief b(enabled());
    ObjectFrame mover(10, 1, 2);
    std::size_t single_frame_dynamic = 0, belief_dynamic_late = 0;
    for (int t = 0; t < 12; ++t) {
        mover.with(t % 2 == 0 ? 0.62f : 0.46f).update(b);  // dynamic, static, dynamic, ...
        single_frame_dynamic += std::count(mover.verdict.begin(), mover.verdict.end(), 1);
        if (t >= 4) belief_dynamic_late += mover.dynamic();
    }
    CHECK(single_frame_dynamic == 60);         // half the frames
    CHECK(belief_dynamic_late == 8 * 10);      // every point of every frame once the evidence added up
}

TEST_CASE("DynamicBelief: a car that pulls away is caught within three frames", "[belief]") {
    // overruling, so that the label is the beliefs' alone (by default the classifier's refusal
    // at p = 0.95 would label it at once)
    DynamicBelief b(overruling());
    ObjectFrame car(15, 1, 9);
    for (int t = 0; t < 30; ++t) car.with(0.05f).update(b);
    int frames_to_catch = -1;
    for (int t = 0; t < 10 && frames_to_catch < 0; ++t) {
        car.with(0.95f).update(b);
        if (car.dynamic() == car.labels.size()) frames_to_catch = t + 1;
    }
    CHECK(frames_to_catch >= 2);  // the first frame's evidence does not outweigh thirty frames standing
    CHECK(frames_to_catch <= 3);
}

TEST_CASE("DynamicBelief: a repeated frame replaces its evidence, it does not add to it", "[belief]") {
    DynamicBelief once(enabled()), twice(enabled());
    ObjectFrame a(8, 1, 4), b(8, 1, 4);
    for (int t = 0; t < 6; ++t) {
        a.with(0.3f).update(once);
        // the frontend tried the frame twice: the first attempt's (different) evidence is dropped
        b.with(0.95f).update(twice);
        b.with(0.3f).update(twice, true);
        CHECK(a.labels == b.labels);
        CHECK(once.object_belief(4) == twice.object_belief(4));
        CHECK(once.point_belief(3) == twice.point_belief(3));
    }
}

TEST_CASE("DynamicBelief forgets a feature track unseen for longer than forget_frames", "[belief]") {
    DynamicBeliefConfig c = enabled();
    c.forget_frames = 3;
    c.object_weight = 0.0f;
    DynamicBelief b(c);
    ObjectFrame p(1, 42, -1), other(1, 7, -1);
    for (int t = 0; t < 10; ++t) p.with(0.05f).update(b);
    CHECK(b.point_belief(42) == Approx(-4.0f));
    for (int t = 0; t < 2; ++t) other.with(0.5f).update(b);
    CHECK(b.point_belief(42) == Approx(-4.0f));  // still remembered: the next frame is three away
    other.update(b);
    CHECK(std::isnan(b.point_belief(42)));       // the next frame would be four away: forgotten
    p.with(0.7f).update(b);
    CHECK(p.labels[0] == 1);  // starts anew: the single-frame decision
    CHECK(b.point_belief(42) == Approx(std::log(0.7f / 0.3f)));
}

TEST_CASE("DynamicBelief with labels only reads the verdicts as evidence, and without identities pools per object", "[belief]") {
    DynamicBelief b(overruling());
    std::vector<std::uint8_t> verdict(6, 0), labels(6);
    std::vector<int> tracks(6, 1);
    for (int t = 0; t < 10; ++t) b.update(CandidateEvidence{{}, verdict, {}, tracks, false}, labels);
    verdict[2] = 1;
    b.update(CandidateEvidence{{}, verdict, {}, tracks, false}, labels);
    CHECK(labels[2] == 0);  // the object's static belief outweighs one verdict
    CHECK(b.remembered_points() == 0);
    CHECK(b.remembered_objects() == 1);
}

TEST_CASE("DynamicBelief allocates nothing per frame once its tables have grown", "[belief]") {
    DynamicBelief b(enabled());
    ObjectFrame car(200, 1, 1), mover(100, 1000, 2);
    for (int t = 0; t < 3; ++t) car.with(0.2f).update(b), mover.with(0.8f).update(b);
    mlpslam::test::CountAllocations count;
    for (int t = 0; t < 20; ++t) car.with(t % 3 ? 0.2f : 0.7f).update(b), mover.with(0.8f).update(b);
    CHECK(count.count() == 0);
}

TEST_CASE("DynamicBeliefConfig refuses settings out of range, naming them", "[belief]") {
    auto refused = [](auto set) {
        DynamicBeliefConfig c;
        set(c);
        CHECK_THROWS_AS(c.validate(), InvalidArgument);
        CHECK_THROWS_AS(DynamicBelief(c), InvalidArgument);
    };
    refused([](DynamicBeliefConfig& c) { c.decay = 0.0f; });
    refused([](DynamicBeliefConfig& c) { c.decay = 1.5f; });
    refused([](DynamicBeliefConfig& c) { c.cap = std::numeric_limits<float>::quiet_NaN(); });
    refused([](DynamicBeliefConfig& c) { c.object_weight = -1.0f; });
    refused([](DynamicBeliefConfig& c) { c.threshold = std::numeric_limits<float>::infinity(); });
    refused([](DynamicBeliefConfig& c) { c.probability_floor = 0.5f; });
    refused([](DynamicBeliefConfig& c) { c.forget_frames = 0; });
    DynamicBeliefConfig c;
    c.decay = 2.0f;
    CHECK_THROWS_WITH(c.validate(), Catch::Contains("decay"));
    // a NaN probability is no evidence, not a crash
    DynamicBelief b(enabled());
    ObjectFrame f(2, 1, 1);
    f.p = {std::numeric_limits<float>::quiet_NaN(), 0.9f};
    f.verdict = {0, 1};
    f.update(b);
    CHECK(f.labels[0] == 0);
    CHECK(f.labels[1] == 1);
}

namespace {

/// Labels every candidate with a scripted probability (the same for all): a ScoringBatchClassifier
/// with the MLP's classify_and_score, so the pipeline hands its probabilities to the belief.
struct ScriptedProbability {
    float p = 0.1f;
    void classify(const PointBatch& batch, std::span<std::uint8_t> labels) const {
        for (std::size_t i = 0; i < batch.size(); ++i) labels[i] = p > 0.5f ? 1 : 0;
    }
    void classify_and_score(const PointBatch& batch, std::span<std::uint8_t> labels, std::span<float> scores) const {
        classify(batch, labels);
        for (std::size_t i = 0; i < batch.size() && i < scores.size(); ++i) scores[i] = p;
    }
};

struct IdentitySolver {
    PoseEstimate solve(const StereoCamera&, std::span<const Correspondence>, std::span<const std::uint8_t>,
                       const RigidMotion& initial) const {
        PoseEstimate e;
        e.ok = true;
        e.motion = initial;
        e.inliers = 10;
        return e;
    }
};

}  // namespace

TEST_CASE("FilterPipeline hands the candidates' probabilities, feature tracks and objects to the belief", "[belief][pipeline]") {
    StereoCamera cam;
    cam.fx = cam.fy = 700, cam.cx = 600, cam.cy = 180, cam.baseline_m = 0.5, cam.width_px = 1200, cam.height_px = 370;
    // 12 points on one car 10 m ahead, in its box, every one a candidate
    std::vector<Correspondence> points;
    std::vector<std::uint64_t> ids;
    for (int i = 0; i < 12; ++i) {
        Correspondence c;
        c.u1 = c.u2 = 560.0f + 6.0f * static_cast<float>(i), c.v1 = c.v2 = 190.0f;
        c.depth1_m = 10.0f, c.right_u2 = c.u2 - 35.0f;
        points.push_back(c);
        ids.push_back(static_cast<std::uint64_t>(i + 1));
    }
    const std::vector<ObjectBox> boxes{{ObjectClass::Car, 3, 1.0f, BoundingBox{540.0f, 170.0f, 650.0f, 210.0f}}};
    std::vector<std::uint8_t> gray(1200 * 370, 100);
    PipelineConfig pc;
    pc.mode = FilterMode::Full;
    DynamicBeliefConfig off;
    off.enabled = false;
    FilterPipeline single(pc, ScriptedProbability{}, IdentitySolver{}, DynamicBelief(off));
    FilterPipeline with_belief(pc, ScriptedProbability{}, IdentitySolver{}, DynamicBelief(overruling()));
    FilterPipeline by_default(pc, ScriptedProbability{}, IdentitySolver{});  // full: the belief on, only adding refusals
    auto frame = [&] {
        FrameData f;
        f.camera = cam;
        f.correspondences = points;
        f.boxes = boxes;
        f.point_ids = ids;
        f.previous_left = f.current_left = GrayImageView{gray.data(), 1200, 370, 1200};
        return f;
    };
    for (int t = 0; t < 10; ++t) {
        FrameData a = frame(), b = frame(), c = frame();
        single.process(a), with_belief.process(b), by_default.process(c);
        REQUIRE(with_belief.last_report().candidates == 12);
    }
    CHECK(by_default.belief().point_belief(1) < 0.0f);  // on in full unless told otherwise
    single.classifier().p = with_belief.classifier().p = 0.8f;  // one noisy frame
    FrameData a = frame(), b = frame();
    single.process(a), with_belief.process(b);
    CHECK(single.last_report().dynamic == 12);
    CHECK(with_belief.last_report().dynamic == 0);
    CHECK(with_belief.last_report().belief_overruled == 12);
    CHECK(single.last_report().belief_overruled == 0);
    CHECK(with_belief.belief().object_belief(3) < 0.0f);
    CHECK(with_belief.belief().point_belief(1) < 0.0f);  // the point ids reached the stage
    CHECK(std::isnan(single.belief().point_belief(1)));   // (the disabled one keeps nothing)
    // no allocation per frame once warmed up, with the belief on
    FrameData reused = frame();
    with_belief.process(reused);
    mlpslam::test::CountAllocations count;
    for (int t = 0; t < 5; ++t) with_belief.process(reused);
    CHECK(count.count() == 0);
    // point ids must be one per correspondence
    FrameData bad = frame();
    const std::vector<std::uint64_t> short_ids(3, 1);
    bad.point_ids = short_ids;
    CHECK_THROWS_AS(with_belief.process(bad), InvalidArgument);
}

TEST_CASE("DynamicBelief measures evidence from the classifier's own decision threshold", "[belief]") {
    // a model that refuses at p > 0.7: a new point at p = 0.6 is static for the classifier, and
    // the belief gives a point it has never seen the classifier's label
    DynamicBelief b(overruling());
    std::vector<float> p{0.6f, 0.8f};
    std::vector<std::uint8_t> verdict{0, 1}, labels(2);
    std::vector<std::uint64_t> ids{1, 2};
    CandidateEvidence e{p, verdict, ids, {}, false};
    e.verdict_threshold = 0.7f;
    CHECK(b.update(e, labels) == 0);
    CHECK(labels == verdict);
}

namespace {

/// The rule of stages/dynamic_belief.hpp written the plain way (a binary search per candidate,
/// std::sort of the frame's entries): what DynamicBelief computed before its per-frame work was
/// made cheaper, kept here as the reference it must match bit for bit.
class ReferenceBelief {
public:
    explicit ReferenceBelief(DynamicBeliefConfig c) : c_(c) {
        float d = 1.0f;
        for (std::uint32_t i = 0; i <= c_.forget_frames; ++i) pow_.push_back(d), d *= c_.decay;
    }
    std::size_t update(const CandidateEvidence& in, std::span<std::uint8_t> labels) {
        const std::size_t n = std::min(in.verdict.size(), labels.size());
        std::copy_n(in.verdict.begin(), n, labels.begin());
        if (!in.repeat_of_last_frame && staged_) points_ = next_points_, objects_ = next_objects_, ++frame_;
        staged_ = true;
        const bool has_p = in.p_dynamic.size() >= n, has_ids = in.point_id.size() >= n, has_tracks = in.track_id.size() >= n;
        const float t = in.verdict_threshold > 0.0f && in.verdict_threshold < 1.0f ? in.verdict_threshold : 0.5f;
        const float offset = std::log(t / (1.0f - t));
        std::vector<float> ev(n);
        for (std::size_t k = 0; k < n; ++k) {
            if (has_p) {
                float p = in.p_dynamic[k];
                if (!(p == p)) p = 0.5f;
                p = std::clamp(p, c_.probability_floor, 1.0f - c_.probability_floor);
                ev[k] = std::log(p / (1.0f - p)) - offset;
            } else {
                ev[k] = in.verdict[k] ? c_.label_evidence : -c_.label_evidence;
            }
        }
        std::vector<E> objs;
        if (has_tracks)
            for (std::size_t k = 0; k < n; ++k)
                if (in.track_id[k] >= 0) objs.push_back({static_cast<std::uint64_t>(in.track_id[k]), ev[k], frame_});
        std::sort(objs.begin(), objs.end(), less);
        std::vector<E> pooled;
        for (std::size_t i = 0; i < objs.size();) {
            std::size_t j = i;
            double sum = 0.0;
            for (; j < objs.size() && objs[j].id == objs[i].id; ++j) sum += objs[j].v;
            E o = objs[i];
            o.v = static_cast<float>(sum / static_cast<double>(j - i));
            const E* old = find(objects_, o.id);
            o.known = old != nullptr;
            o.v = clamp(old ? decayed(*old) + o.v : o.v);
            pooled.push_back(o);
            i = j;
        }
        std::vector<E> pts;
        std::size_t changed = 0;
        for (std::size_t k = 0; k < n; ++k) {
            float point = ev[k];
            if (has_ids && in.point_id[k] != kNoPointId) {
                if (const E* old = find(points_, in.point_id[k])) point = clamp(decayed(*old) + ev[k]);
                pts.push_back({in.point_id[k], point, frame_});
            }
            float score = point;
            if (has_tracks && in.track_id[k] >= 0) {
                const E* o = find(pooled, static_cast<std::uint64_t>(in.track_id[k]));
                if (o && o->known) score += c_.object_weight * o->v;
            }
            const std::uint8_t label = score > c_.threshold || (c_.keep_frame_refusals && in.verdict[k] != 0) ? 1 : 0;
            changed += label != labels[k];
            labels[k] = label;
        }
        std::sort(pts.begin(), pts.end(), less);
        pts.erase(std::unique(pts.begin(), pts.end(), [](const E& a, const E& b) { return a.id == b.id; }), pts.end());
        next_points_ = merge(points_, pts);
        next_objects_ = merge(objects_, pooled);
        return changed;
    }
    [[nodiscard]] float point_belief(std::uint64_t id) const {
        const auto it = std::find_if(next_points_.begin(), next_points_.end(), [&](const E& e) { return e.id == id; });
        return it == next_points_.end() ? std::numeric_limits<float>::quiet_NaN() : it->v;
    }
    [[nodiscard]] float object_belief(int id) const {
        const auto it = std::find_if(next_objects_.begin(), next_objects_.end(),
                                     [&](const E& e) { return e.id == static_cast<std::uint64_t>(id); });
        return id < 0 || it == next_objects_.end() ? std::numeric_limits<float>::quiet_NaN() : it->v;
    }
    [[nodiscard]] std::size_t remembered_points() const { return next_points_.size(); }

private:
    struct E {
        std::uint64_t id = 0;
        float v = 0.0f;
        std::uint32_t frame = 0;
        bool known = false;
    };
    static bool less(const E& a, const E& b) { return a.id != b.id ? a.id < b.id : a.v < b.v; }
    [[nodiscard]] float clamp(float x) const { return std::clamp(x, -c_.cap, c_.cap); }
    [[nodiscard]] float decayed(const E& e) const { return pow_[frame_ - e.frame] * e.v; }
    [[nodiscard]] const E* find(const std::vector<E>& table, std::uint64_t id) const {
        const auto it = std::lower_bound(table.begin(), table.end(), id, [](const E& e, std::uint64_t x) { return e.id < x; });
        if (it == table.end() || it->id != id || frame_ - it->frame > c_.forget_frames) return nullptr;
        return &*it;
    }
    [[nodiscard]] std::vector<E> merge(const std::vector<E>& old, const std::vector<E>& fresh) const {
        std::vector<E> out;
        std::size_t i = 0, j = 0;
        while (i < old.size() || j < fresh.size()) {
            if (j == fresh.size() || (i < old.size() && old[i].id < fresh[j].id)) {
                if (frame_ - old[i].frame < c_.forget_frames) out.push_back(old[i]);
                ++i;
            } else {
                if (i < old.size() && old[i].id == fresh[j].id) ++i;
                out.push_back(fresh[j++]);
            }
        }
        return out;
    }
    DynamicBeliefConfig c_;
    std::vector<float> pow_;
    std::vector<E> points_, next_points_, objects_, next_objects_;
    std::uint32_t frame_ = 0;
    bool staged_ = false;
};

}  // namespace

TEST_CASE("DynamicBelief gives the plain rule's labels and beliefs bit for bit on random streets", "[belief]") {
    // frames of 0-400 candidates: feature tracks carried over, lost and restarted, an id twice in
    // a frame, points without identity, untracked and tracked objects, NaN and extreme
    // probabilities, frames matched again, labels-only frames, ids spread over 64 bits
    DynamicBeliefConfig decaying = enabled();
    decaying.decay = 1.0f, decaying.forget_frames = 1;
    DynamicBeliefConfig weighted = overruling();
    weighted.object_weight = 0.0f, weighted.threshold = -1.0f;
    for (const DynamicBeliefConfig& config : {enabled(), overruling(), decaying, weighted}) {
        for (std::uint64_t seed : {1u, 2u, 3u}) {
            Rng rng(seed);
            DynamicBelief fast(config);
            ReferenceBelief plain(config);
            std::vector<std::uint64_t> pool;
            std::size_t frames_checked = 0, ids_checked = 0;
            for (int f = 0; f < 80; ++f) {
                const std::size_t n = rng.uniform_index(5) == 0 ? rng.uniform_index(5) : 50 + rng.uniform_index(350);
                const bool labels_only = rng.uniform_index(10) == 0, no_ids = rng.uniform_index(12) == 0,
                           no_tracks = rng.uniform_index(12) == 0, repeat = f > 0 && rng.uniform_index(8) == 0;
                std::vector<float> p(labels_only ? 0 : n);
                std::vector<std::uint8_t> verdict(n), a(n), b(n);
                std::vector<std::uint64_t> ids(no_ids ? 0 : n);
                std::vector<int> tracks(no_tracks ? 0 : n);
                for (std::size_t k = 0; k < n; ++k) {
                    if (!labels_only) switch (rng.uniform_index(25)) {
                            case 0: p[k] = std::numeric_limits<float>::quiet_NaN(); break;
                            case 1: p[k] = 0.0f; break;
                            case 2: p[k] = 1.0f; break;
                            default: p[k] = static_cast<float>(rng.uniform());
                        }
                    verdict[k] = p.empty() ? static_cast<std::uint8_t>(rng.uniform_index(2)) : (p[k] > 0.6f ? 1 : 0);
                    if (!no_ids) {
                        if (!pool.empty() && rng.uniform() < 0.8) ids[k] = pool[rng.uniform_index(pool.size())];
                        else pool.push_back(ids[k] = rng.uniform_index(8) == 0 ? rng.next() | 1 : 1 + rng.uniform_index(5000));
                        if (rng.uniform_index(40) == 0) ids[k] = kNoPointId;
                    }
                    if (!no_tracks) tracks[k] = static_cast<int>(rng.uniform_index(8)) - 2;  // -2, -1: untracked
                }
                const CandidateEvidence e{p, verdict, ids, tracks, repeat, 0.6f};
                const std::size_t changed_fast = fast.update(e, a), changed_plain = plain.update(e, b);
                REQUIRE(changed_fast == changed_plain);
                REQUIRE(a == b);
                ++frames_checked;
                for (std::uint64_t id : pool) {
                    const float x = fast.point_belief(id), y = plain.point_belief(id);
                    REQUIRE(((std::isnan(x) && std::isnan(y)) || x == y));
                    ++ids_checked;
                }
                for (int t = -1; t < 6; ++t) {
                    const float x = fast.object_belief(t), y = plain.object_belief(t);
                    REQUIRE(((std::isnan(x) && std::isnan(y)) || x == y));
                }
                REQUIRE(fast.remembered_points() == plain.remembered_points());
            }
            CHECK(frames_checked == 80);
            CHECK(ids_checked > 1000);
        }
    }
}

TEST_CASE("radix_sort orders by the key as std::stable_sort does, equal keys in their order", "[belief][sort]") {
    struct Item {
        std::uint64_t key;
        std::size_t at;
    };
    Rng rng(7);
    std::vector<Item> v, scratch;
    radix_sort(v, scratch, [](const Item& e) { return e.key; });  // empty
    CHECK(v.empty());
    for (std::size_t n : {1u, 2u, 300u, 5000u}) {
        for (int spread : {0, 1, 2}) {  // small ids with many repeats; 32-bit; the whole 64 bits
            v.clear();
            for (std::size_t i = 0; i < n; ++i) {
                const std::uint64_t k = spread == 0 ? rng.uniform_index(40) : spread == 1 ? rng.next() >> 32 : rng.next();
                v.push_back({k, i});
            }
            std::vector<Item> expected = v;
            std::stable_sort(expected.begin(), expected.end(), [](const Item& a, const Item& b) { return a.key < b.key; });
            radix_sort(v, scratch, [](const Item& e) { return e.key; });
            REQUIRE(v.size() == n);
            for (std::size_t i = 0; i < n; ++i) {
                REQUIRE(v[i].key == expected[i].key);
                REQUIRE(v[i].at == expected[i].at);
            }
        }
    }
}
