// FilterPipeline: which points each mode hands to each pose, the labels it writes, the errors it
// computes with the coarse pose, its refusals, and no allocation per frame after warm-up. Most
// cases use a solver that records its inputs (the pose solver itself is tested in
// test_pose.cpp); the last ones run the bundled RobustPoseSolver and the MLP.

#include "alloc_counter.hpp"
#include "mlp_test_support.hpp"

#include <catch2/catch.hpp>

#include <mlpslam/baselines.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/trainer.hpp>
#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pose.hpp>
#include <mlpslam/random.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

using namespace mlpslam;

namespace {

/// Records the `use` mask of each solve (into buffers reserved up front) and returns the motion
/// it was built with.
struct RecordingSolver {
    RigidMotion answer;
    std::vector<std::vector<std::uint8_t>> masks;
    std::vector<RigidMotion> initials;
    std::size_t calls = 0;

    RecordingSolver() {
        masks.resize(4);
        for (auto& m : masks) m.reserve(4096);
        initials.resize(4);
    }
    PoseEstimate solve(const StereoCamera&, std::span<const Correspondence> points, std::span<const std::uint8_t> use,
                       const RigidMotion& initial) {
        auto& m = masks[calls % masks.size()];
        m.assign(use.begin(), use.end());
        initials[calls % initials.size()] = initial;
        ++calls;
        PoseEstimate e;
        std::size_t used = 0;
        for (auto u : use) used += u != 0;
        e.ok = used >= 3 && points.size() == use.size();
        e.motion = e.ok ? answer : initial;
        e.inliers = used;
        return e;
    }
};
static_assert(PoseSolver<RecordingSolver>);

StereoCamera kitti_camera() {
    StereoCamera c;
    c.fx = c.fy = 718.856;
    c.cx = 607.19;
    c.cy = 185.22;
    c.baseline_m = 0.54;
    c.width_px = 1241;
    c.height_px = 376;
    return c;
}

enum class Kind { World, MovingObject, BoxBackground, ParkedObject };

/// A frame of a street: world points everywhere, a moving car (box 0) 12 m ahead with the
/// facade 40 m behind it seen through its box, a parked car (box 1) 9 m ahead on the right.
struct Scene {
    StereoCamera camera = kitti_camera();
    RigidMotion motion;  // T_{t<-t-1}, the ego motion
    std::vector<Correspondence> points;
    std::vector<Kind> kind;
    std::vector<ObjectBox> boxes;
    std::vector<std::uint8_t> moving{1, 0};

    explicit Scene(std::uint64_t seed) {
        motion.rotation = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
        motion.translation = Eigen::Vector3d(0.02, 0.0, -1.0);
        Rng rng(seed);
        auto add = [&](double u, double v, double z, Kind k) {
            const Eigen::Vector3d x1 = camera.back_project(u, v, z);
            Eigen::Vector3d x2 = motion * x1;
            if (k == Kind::MovingObject) x2 += Eigen::Vector3d(0.5, 0.0, 0.3);  // the car crosses at 5 m/s
            const Eigen::Vector2d q = camera.project(x2);
            Correspondence c;
            c.u1 = static_cast<float>(u), c.v1 = static_cast<float>(v), c.depth1_m = static_cast<float>(z);
            c.u2 = static_cast<float>(q.x()), c.v2 = static_cast<float>(q.y());
            c.right_u2 = static_cast<float>(q.x() - camera.bf() / x2.z());
            c.octave = 0;
            points.push_back(c);
            kind.push_back(k);
        };
        for (int i = 0; i < 40; ++i) add(rng.uniform(480.0, 620.0), rng.uniform(170.0, 230.0), 12.0, Kind::MovingObject);
        for (int i = 0; i < 30; ++i) add(rng.uniform(930.0, 1070.0), rng.uniform(190.0, 260.0), 9.0, Kind::ParkedObject);
        // (one depth per object: DepthFilter marks none of their points as background)
        // the boxes: the current-frame extent of each object's points, 3 px larger
        auto extent = [&](Kind a) {
            BoundingBox b{1e9f, 1e9f, -1e9f, -1e9f};
            for (std::size_t i = 0; i < points.size(); ++i)
                if (kind[i] == a) {
                    b.x_min = std::min(b.x_min, points[i].u2 - 3.0f), b.x_max = std::max(b.x_max, points[i].u2 + 3.0f);
                    b.y_min = std::min(b.y_min, points[i].v2 - 3.0f), b.y_max = std::max(b.y_max, points[i].v2 + 3.0f);
                }
            return b;
        };
        boxes.push_back({ObjectClass::Car, 1, 1.0f, extent(Kind::MovingObject)});
        boxes.push_back({ObjectClass::Car, 2, 1.0f, extent(Kind::ParkedObject)});
        // the facade seen through the moving car's box
        const BoundingBox& b0 = boxes[0].box;
        while (count(Kind::BoxBackground) < 8) {
            add(rng.uniform(b0.x_min, b0.x_max), rng.uniform(b0.y_min, b0.y_max), rng.uniform(39.0, 41.0), Kind::BoxBackground);
            if (!b0.contains(points.back().u2, points.back().v2)) points.pop_back(), kind.pop_back();
        }
        while (count(Kind::World) < 250) {
            add(rng.uniform(20.0, 1220.0), rng.uniform(20.0, 360.0), rng.uniform(5.0, 60.0), Kind::World);
            const auto& c = points.back();
            if (boxes[0].box.contains(c.u2, c.v2) || boxes[1].box.contains(c.u2, c.v2)) points.pop_back(), kind.pop_back();
        }
    }

    FrameData frame() const {
        FrameData f;
        f.camera = camera;
        f.correspondences = points;
        f.boxes = boxes;
        f.box_is_moving = moving;
        f.motion_prior = motion;
        return f;
    }
    std::size_t count(Kind k) const { return static_cast<std::size_t>(std::count(kind.begin(), kind.end(), k)); }
};

template <class Pipeline>
std::size_t used(const Pipeline& p, std::size_t call, const Scene& s, Kind k) {
    const auto& mask = const_cast<Pipeline&>(p).solver().masks[call];
    std::size_t n = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) n += mask[i] != 0 && s.kind[i] == k;
    return n;
}

}  // namespace

TEST_CASE("FilterPipeline modes hand each pose the points the mode defines", "[pipeline]") {
    const Scene s(7);
    REQUIRE(s.count(Kind::World) > 100);
    RecordingSolver solver;
    solver.answer = s.motion;
    PipelineConfig config;

    SECTION("none: one pose from every point") {
        config.mode = FilterMode::None;
        FilterPipeline p(config, NoClassifier{}, solver);
        FrameData f = s.frame();
        const FrameReport& r = p.process(f);
        CHECK(p.solver().calls == 1);
        CHECK(r.fine_points == s.points.size());
        CHECK(r.fine.ok);
        CHECK(r.timings.depth_filter_ms == 0.0);
        for (auto l : f.labels) CHECK(l == PointLabel::Outside);
    }
    SECTION("oracle: the truly moving box's points are dropped, the parked car's kept") {
        config.mode = FilterMode::Oracle;
        FilterPipeline p(config, NoClassifier{}, solver);
        FrameData f = s.frame();
        p.process(f);
        CHECK(used(p, 0, s, Kind::MovingObject) == 0);
        CHECK(used(p, 0, s, Kind::BoxBackground) == 0);  // seen through the moving box
        CHECK(used(p, 0, s, Kind::ParkedObject) == s.count(Kind::ParkedObject));
        CHECK(used(p, 0, s, Kind::World) == s.count(Kind::World));
    }
    SECTION("boxdrop: every point in a potentially dynamic box is dropped") {
        config.mode = FilterMode::BoxDrop;
        FilterPipeline p(config, NoClassifier{}, solver);
        FrameData f = s.frame();
        const FrameReport& r = p.process(f);
        CHECK(used(p, 0, s, Kind::ParkedObject) == 0);
        CHECK(used(p, 0, s, Kind::MovingObject) == 0);
        CHECK(r.fine_points == s.count(Kind::World));
        CHECK(r.dynamic == s.points.size() - s.count(Kind::World));
    }
    SECTION("boxes: DepthFilter background is kept, every other in-box point dropped") {
        config.mode = FilterMode::Boxes;
        FilterPipeline p(config, NoClassifier{}, solver);
        FrameData f = s.frame();
        p.process(f);
        CHECK(used(p, 0, s, Kind::BoxBackground) == s.count(Kind::BoxBackground));
        CHECK(used(p, 0, s, Kind::MovingObject) == 0);
        CHECK(used(p, 0, s, Kind::ParkedObject) == 0);
        CHECK(used(p, 0, s, Kind::World) == s.count(Kind::World));
    }
    SECTION("full: coarse from outside + background, the classifier keeps the parked car and drops the mover") {
        config.mode = FilterMode::Full;
        FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
        FrameData f = s.frame();
        const FrameReport& r = p.process(f);
        REQUIRE(p.solver().calls == 2);
        CHECK(used(p, 0, s, Kind::MovingObject) == 0);
        CHECK(used(p, 0, s, Kind::ParkedObject) == 0);
        CHECK(used(p, 0, s, Kind::BoxBackground) == s.count(Kind::BoxBackground));
        CHECK(used(p, 1, s, Kind::MovingObject) == 0);
        CHECK(used(p, 1, s, Kind::ParkedObject) == s.count(Kind::ParkedObject));
        CHECK(r.candidates == s.count(Kind::MovingObject) + s.count(Kind::ParkedObject));
        CHECK(r.dynamic == s.count(Kind::MovingObject));
        // the fine pose starts at the coarse one; errors were computed with it
        CHECK(p.solver().initials[1].translation.isApprox(s.motion.translation));
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            if (s.kind[i] == Kind::MovingObject) CHECK(f.errors[i].reprojection_px2 > 4.0f);
            if (s.kind[i] == Kind::ParkedObject) CHECK(f.errors[i].reprojection_px2 < 1e-3f);
        }
    }
    SECTION("mlp: no boxes; the classifier judges every point") {
        config.mode = FilterMode::ClassifierOnly;
        FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
        FrameData f = s.frame();
        const FrameReport& r = p.process(f);
        CHECK(r.coarse_points == s.points.size());
        CHECK(r.candidates == s.points.size());
        CHECK(used(p, 1, s, Kind::MovingObject) == 0);
        CHECK(used(p, 1, s, Kind::World) == s.count(Kind::World));
        CHECK(r.timings.depth_filter_ms == 0.0);
    }
}

TEST_CASE("FilterPipeline with FinalPose::Host labels the points and leaves the final pose to the host", "[pipeline]") {
    const Scene s(7);
    RecordingSolver solver;
    solver.answer = s.motion;
    PipelineConfig config;
    config.final_pose = FinalPose::Host;

    SECTION("full: the coarse pose is solved (the errors need it), the fine one is not") {
        config.mode = FilterMode::Full;
        FilterPipeline host(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
        config.final_pose = FinalPose::Solve;
        FilterPipeline own(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
        FrameData f = s.frame(), g = s.frame();
        const FrameReport r = host.process(f);
        own.process(g);
        CHECK(host.solver().calls == 1);
        CHECK(own.solver().calls == 2);
        CHECK(r.coarse.ok);
        CHECK(r.fine.ok == r.coarse.ok);
        CHECK(r.timings.fine_pose_ms == 0.0);
        CHECK(f.fine_motion.translation.isApprox(f.coarse_motion.translation));
        CHECK(f.labels == g.labels);  // the same judgement either way
        CHECK(r.dynamic == s.count(Kind::MovingObject));
        CHECK(r.fine_points == s.points.size() - s.count(Kind::MovingObject));
    }
    SECTION("boxdrop: no pose at all, the labels only") {
        config.mode = FilterMode::BoxDrop;
        FilterPipeline p(config, NoClassifier{}, solver);
        FrameData f = s.frame();
        RigidMotion prior;
        prior.translation = Eigen::Vector3d(0, 0, -0.5);
        f.motion_prior = prior;
        const FrameReport& r = p.process(f);
        CHECK(p.solver().calls == 0);
        CHECK_FALSE(r.fine.ok);
        CHECK(r.fine.failure == PoseFailure::None);
        CHECK(f.fine_motion.translation.isApprox(prior.translation));
        CHECK(r.fine_points == s.count(Kind::World));
    }
}

TEST_CASE("FilterPipeline uses the motion prior when the coarse pose fails, and says so", "[pipeline]") {
    const Scene s(3);
    // two points outside the boxes and the mover's points, all at one depth (no DepthFilter
    // background): the coarse pose has too few points
    std::vector<Correspondence> points;
    std::size_t world = 0;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        if (s.kind[i] == Kind::MovingObject) {
            points.push_back(s.points[i]);
            points.back().depth1_m = 12.0f;
        }
        if (s.kind[i] == Kind::World && world < 2) points.push_back(s.points[i]), ++world;
    }
    std::size_t outside = 0;
    for (const auto& c : points) outside += !s.boxes[0].box.contains(c.u2, c.v2) && !s.boxes[1].box.contains(c.u2, c.v2);
    REQUIRE(outside < 3);
    PipelineConfig config;
    config.mode = FilterMode::Full;
    RecordingSolver solver;
    solver.answer = s.motion;
    FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
    FrameData f = s.frame();
    RigidMotion prior;
    prior.translation = Eigen::Vector3d(0, 0, -0.9);
    f.motion_prior = prior;
    f.correspondences = points;
    const FrameReport& r = p.process(f);
    CHECK_FALSE(r.coarse.ok);
    CHECK(r.errors_from_prior);
    CHECK(f.coarse_motion.translation.isApprox(prior.translation));
    CHECK(p.solver().initials[1].translation.isApprox(prior.translation));
}

TEST_CASE("FilterPipeline refuses what it cannot do", "[pipeline]") {
    PipelineConfig config;
    config.mode = FilterMode::Full;
    CHECK_THROWS_AS(FilterPipeline(config, NoClassifier{}, RecordingSolver{}), InvalidArgument);
    config.mode = FilterMode::Oracle;
    FilterPipeline p(config, NoClassifier{}, RecordingSolver{});
    const Scene s(1);
    FrameData f = s.frame();
    f.box_is_moving = {};
    CHECK_THROWS_AS(p.process(f), InvalidArgument);
    // an empty frame is a reported failure, not a crash
    FrameData empty;
    empty.camera = s.camera;
    config.mode = FilterMode::Full;
    FilterPipeline q(config, PointSlotLike{}, RecordingSolver{});
    const FrameReport& r = q.process(empty);
    CHECK_FALSE(r.fine.ok);
    CHECK(r.points == 0);
}

TEST_CASE("FilterPipeline allocates nothing per frame after warm-up", "[pipeline]") {
    const Scene s(11);
    PipelineConfig config;
    config.mode = FilterMode::Full;
    RecordingSolver solver;
    solver.answer = s.motion;
    FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
    FrameData f = s.frame();
    p.process(f);
    p.process(f);
    mlpslam::test::CountAllocations count;
    for (int k = 0; k < 5; ++k) p.process(f);
    CHECK(count.count() == 0);
}

TEST_CASE("Filter modes parse and print by their command-line names, one table", "[pipeline]") {
    for (const FilterModeInfo& info : kFilterModes) {
        const auto m = parse_filter_mode(info.name);
        REQUIRE(m);
        CHECK(*m == info.mode);
        CHECK(to_string(*m) == info.name);
        CHECK(filter_mode_names().find(info.name) != std::string::npos);
    }
    CHECK_FALSE(parse_filter_mode("dynaslam"));
    CHECK(uses_classifier(FilterMode::Full));
    CHECK_FALSE(uses_boxes(FilterMode::ClassifierOnly));
    // the rule modes: the full stage order, a classifier that is not the MLP, a rule to fit
    for (const FilterMode m : {FilterMode::Epipolar, FilterMode::PointSlot, FilterMode::Cfp}) {
        CHECK(stage_order(m) == FilterMode::Full);
        CHECK(uses_classifier(m));
        CHECK(uses_boxes(m));
        CHECK_FALSE(uses_mlp(m));
        REQUIRE(rule_of(m));
        CHECK(to_string(*rule_of(m)) == to_string(m));
    }
    for (const FilterMode m : {FilterMode::None, FilterMode::Oracle, FilterMode::BoxDrop, FilterMode::Boxes,
                               FilterMode::ClassifierOnly, FilterMode::Full}) {
        CHECK(stage_order(m) == m);
        CHECK_FALSE(rule_of(m));
    }
    CHECK(uses_mlp(FilterMode::Full));
    CHECK(uses_mlp(FilterMode::ClassifierOnly));
    // evidence over time acts by default in full alone: the other classifier modes are baselines
    for (const FilterModeInfo& info : kFilterModes) CHECK(evidence_by_default(info.mode) == (info.mode == FilterMode::Full));
}

namespace {

/// An evidence stage that passes the verdicts through and counts the frames it was given.
struct CountingBelief {
    std::optional<bool> setting;
    std::size_t updates = 0;
    [[nodiscard]] bool enabled(bool by_default) const noexcept { return setting.value_or(by_default); }
    std::size_t update(const CandidateEvidence& in, std::span<std::uint8_t> labels) {
        ++updates;
        std::copy_n(in.verdict.begin(), std::min(in.verdict.size(), labels.size()), labels.begin());
        return 0;
    }
};

}  // namespace

TEST_CASE("FilterPipeline runs the evidence stage by default in full only, unless told", "[pipeline][belief]") {
    const Scene s(7);
    RecordingSolver solver;
    solver.answer = s.motion;
    auto updates = [&](FilterMode mode, std::optional<bool> setting) {
        PipelineConfig config;
        config.mode = mode;
        FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver, CountingBelief{setting, 0});
        for (int k = 0; k < 3; ++k) {
            FrameData f = s.frame();
            p.process(f);
        }
        // what the pipeline says of its stage is what it did, and the one rule the reports follow
        CHECK(p.belief_active() == (p.belief().updates > 0));
        CHECK(p.belief_active() == evidence_active(mode, setting));
        return p.belief().updates;
    };
    CHECK(updates(FilterMode::Full, std::nullopt) == 3);
    CHECK(updates(FilterMode::PointSlot, std::nullopt) == 0);
    CHECK(updates(FilterMode::Cfp, std::nullopt) == 0);
    CHECK(updates(FilterMode::Full, false) == 0);
    CHECK(updates(FilterMode::PointSlot, true) == 3);
    CHECK(updates(FilterMode::BoxDrop, true) == 0);  // no classifier, nothing to weigh (vo::VoRunConfig refuses it)
    // the bundled stage: unset acts in full, passes through elsewhere
    const DynamicBelief unset;
    CHECK(unset.enabled(evidence_by_default(FilterMode::Full)));
    CHECK_FALSE(unset.enabled(evidence_by_default(FilterMode::Epipolar)));
    // a pipeline of a mode without a classifier never runs it, whatever the stage says of itself
    PipelineConfig boxdrop;
    boxdrop.mode = FilterMode::BoxDrop;
    DynamicBeliefConfig on;
    on.enabled = true;
    const FilterPipeline p(boxdrop, NoClassifier{}, RobustPoseSolver{}, DynamicBelief(on));
    CHECK_FALSE(p.belief_active());
    CHECK_FALSE(evidence_active(FilterMode::None, true));
    CHECK(evidence_active(FilterMode::ClassifierOnly, true));
    CHECK_FALSE(evidence_active(FilterMode::ClassifierOnly, std::nullopt));
    CHECK_FALSE(evidence_active(FilterMode::Full, false));
}

TEST_CASE("FilterPipeline says which unjudged keypoints it refuses, as its own labels do", "[pipeline]") {
    std::vector<ObjectBox> boxes{ObjectBox{ObjectClass::Car, 1, 1.0f, BoundingBox{0, 0, 10, 10}},
                                 ObjectBox{ObjectClass::Misc, 2, 1.0f, BoundingBox{20, 0, 30, 10}},
                                 ObjectBox{ObjectClass::Car, 3, 1.0f, BoundingBox{40, 0, 50, 10}}};
    const std::vector<std::uint8_t> moving{0, 0, 1};
    auto refused = [&](FilterMode mode, float u) {
        PipelineConfig c;
        c.mode = mode;
        const FilterPipeline p(c, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), RobustPoseSolver{});
        return p.refuses_unjudged(u, 5.0f, boxes, moving);
    };
    for (const FilterMode m : {FilterMode::None, FilterMode::ClassifierOnly}) {
        CHECK_FALSE(refused(m, 5.0f));
        CHECK_FALSE(refused(m, 45.0f));
    }
    for (const FilterMode m : {FilterMode::BoxDrop, FilterMode::Boxes, FilterMode::Full, FilterMode::Cfp}) {
        CHECK(refused(m, 5.0f));         // a parked car's box: dropped or judged, never a map point unjudged
        CHECK_FALSE(refused(m, 25.0f));  // a box of a class that is not potentially dynamic
        CHECK(refused(m, 45.0f));
        CHECK_FALSE(refused(m, 60.0f));  // outside every box
    }
    CHECK_FALSE(refused(FilterMode::Oracle, 5.0f));  // the oracle refuses only truly moving objects
    CHECK(refused(FilterMode::Oracle, 45.0f));
    CHECK(FilterPipeline<PointSlotLike, RobustPoseSolver>::refuses(PointLabel::Dynamic));
    CHECK(FilterPipeline<PointSlotLike, RobustPoseSolver>::refuses(PointLabel::Candidate));
    CHECK_FALSE(FilterPipeline<PointSlotLike, RobustPoseSolver>::refuses(PointLabel::Static));
    CHECK_FALSE(FilterPipeline<PointSlotLike, RobustPoseSolver>::refuses(PointLabel::Background));
    CHECK_FALSE(FilterPipeline<PointSlotLike, RobustPoseSolver>::refuses(PointLabel::Outside));
}

TEST_CASE("FilterPipeline's classifier modes refuse an unjudged keypoint by its box's verdict", "[pipeline]") {
    const Scene s(7);
    RecordingSolver solver;
    solver.answer = s.motion;
    PipelineConfig config;
    config.mode = FilterMode::Full;
    FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), solver);
    auto centre_u = [](const BoundingBox& b) { return 0.5f * (b.x_min + b.x_max); };
    auto centre_v = [](const BoundingBox& b) { return 0.5f * (b.y_min + b.y_max); };
    auto refused = [&](std::size_t b, std::span<const ObjectBox> boxes) {
        return p.refuses_unjudged(centre_u(s.boxes[b].box), centre_v(s.boxes[b].box), boxes, s.moving);
    };
    // before any frame nothing is judged: every potentially dynamic box refuses
    CHECK(p.box_verdicts().empty());
    CHECK(refused(0, s.boxes));
    CHECK(refused(1, s.boxes));

    FrameData f = s.frame();
    p.process(f);
    const auto verdicts = p.box_verdicts();
    REQUIRE(verdicts.size() == 2);
    CHECK(verdicts[0].judged == s.count(Kind::MovingObject));
    CHECK(verdicts[0].dynamic == s.count(Kind::MovingObject));
    CHECK(verdicts[1].judged == s.count(Kind::ParkedObject));
    CHECK(verdicts[1].dynamic == 0);
    CHECK(refused(0, s.boxes));        // the mover's new keypoints stay out
    CHECK_FALSE(refused(1, s.boxes));  // the parked car's become map points as its judged ones do
    CHECK_FALSE(p.refuses_unjudged(5.0f, 5.0f, s.boxes, s.moving));  // outside every box

    // another frame's boxes (the parked car's moved by a pixel): the verdicts are not theirs
    std::vector<ObjectBox> other = s.boxes;
    other[1].box.x_min += 1.0f;
    CHECK(refused(1, other));

    // the majority rule, ties refused
    CHECK(BoxVerdict{}.refused());
    CHECK(BoxVerdict{4, 2}.refused());
    CHECK_FALSE(BoxVerdict{4, 1}.refused());

    // the modes that drop boxes keep dropping them
    PipelineConfig drop;
    drop.mode = FilterMode::BoxDrop;
    FilterPipeline q(drop, NoClassifier{}, solver);
    FrameData g = s.frame();
    q.process(g);
    CHECK(q.box_verdicts().empty());
    CHECK(q.refuses_unjudged(centre_u(s.boxes[1].box), centre_v(s.boxes[1].box), s.boxes, s.moving));
}

TEST_CASE("FilterPipeline with the bundled solver recovers the ego motion among movers", "[pipeline][pose]") {
    const Scene s(5);
    for (const FilterMode mode : {FilterMode::None, FilterMode::Full, FilterMode::Oracle}) {
        INFO("mode " << to_string(mode));
        PipelineConfig config;
        config.mode = mode;
        FilterPipeline p(config, PointSlotLike(error_scaling(FeatureScaling::Raw), 4.0), RobustPoseSolver{});
        FrameData f = s.frame();
        f.motion_prior = RigidMotion::identity();  // no prior: a 1 m step from identity
        const FrameReport& r = p.process(f);
        REQUIRE(r.fine.ok);
        const RigidMotion error = f.fine_motion.inverse() * s.motion;
        if (mode == FilterMode::None) {
            // the mover's 40 points are outliers to a good solver too: its chi2 test drops them
            CHECK(error.translation.norm() < 1e-3);
        } else {
            CHECK(error.translation.norm() < 1e-6);
            CHECK(error.rotation_angle_rad() < 1e-6);
        }
        if (mode == FilterMode::Full) CHECK(r.dynamic == s.count(Kind::MovingObject));
    }
}

TEST_CASE("FilterPipeline with the MLP and the bundled solver allocates nothing after warm-up", "[pipeline][pose]") {
    const Scene s(13);
    const auto toy = test::separable_toy_set(400, 2);
    TrainerConfig tc;
    tc.hidden = {16};
    tc.epochs = 3;
    const std::vector<FeatureScaling> scaling{FeatureScaling::Log1p, FeatureScaling::Raw, FeatureScaling::Log1p};
    const MlpModel model = train_mlp(toy.x, toy.y, toy.x, toy.y, scaling, tc).model;
    PipelineConfig config;
    config.mode = FilterMode::Full;
    FilterPipeline p(config, MlpBatchClassifier(model), RobustPoseSolver{});
    FrameData f = s.frame();
    p.process(f);
    p.process(f);
    mlpslam::test::CountAllocations count;
    for (int k = 0; k < 3; ++k) p.process(f);
    CHECK(count.count() == 0);
}
