#pragma once
/// @file sim/sequence.hpp
/// StereoSimulator: renders the frames of one simulated sequence (a scenario from a seed) as a
/// rectified KITTI-like stereo pair with the left view's depth and object ids, the ground-truth
/// camera poses, and every visible object's 3-D box, 2-D box, truncation, occlusion and moving
/// flag. Same configuration, same bytes. Eigen only.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/sim/raster.hpp>
#include <mlpslam/sim/scenarios.hpp>
#include <mlpslam/sim/sensor.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace mlpslam::sim {

/// The simulator's rendering version of each scenario (indexed as kScenarioNames), raised
/// whenever a change makes that scenario's seeds render other images, labels or poses, so that
/// sequences rendered before (the suite's, the training streets') are known to be stale
/// (kitti::write_simulated_sequence stamps it, the suite's plan renders a sequence of another
/// version again). A change to one scenario's generator raises its entry alone; a change to what
/// they share (the renderer, the textures, the street builder) raises every entry past the
/// highest. 4 (overtake only): slower overtakers, closer together, and a truck ahead in the ego's
/// lane; 3: overtake's facades plain (the other scenarios render as at 2); 2: eight tile variants
/// per material and drawn window layouts (no street repeats itself); 1: one periodic tile per
/// material.
inline constexpr std::array<int, kScenarioNames.size()> kScenarioVersions{3, 3, 3, 3, 3, 3, 4, 3, 3, 3};

/// The version stamped on `s`'s sequences (kScenarioVersions).
[[nodiscard]] constexpr int simulator_version(Scenario s) noexcept { return kScenarioVersions[static_cast<std::size_t>(s)]; }

/// What to simulate.
struct SimConfig {
    Scenario scenario = Scenario::Parked;
    std::uint64_t seed = 1;
    std::size_t frames = 100;
    SensorConfig sensor;
    RasterOptions raster;
    double label_range_m = 100.0;       ///< objects farther than this get no label
    std::size_t min_visible_px = 25;    ///< objects with fewer visible pixels get no label (a detector's limit)
};

/// The KITTI-like camera of the simulator: 1241 x 376, fx = fy = 718.856, baseline 0.54 m.
[[nodiscard]] inline StereoCamera kitti_like_camera() noexcept {
    StereoCamera c;
    c.fx = c.fy = 718.856, c.cx = 607.1928, c.cy = 185.2157, c.baseline_m = 0.54, c.width_px = 1241, c.height_px = 376;
    return c;
}

/// One object's label in one frame (left camera).
struct SimObjectLabel {
    int track_id = 0;
    ObjectClass object_class = ObjectClass::Car;
    double length_m = 0, width_m = 0, height_m = 0;
    RigidMotion camera_from_object;  ///< object frame as label::FrameObject: bottom-face centre, x length, y width, z up
    BoundingBox box_2d;              ///< projected corners (clipped at z = 0.1 m), clipped to the image
    double truncation = 0;           ///< fraction of the unclipped projected box outside the image
    int occlusion = 0;               ///< 0: >= 80 % of its covered pixels visible, 1: >= 40 %, 2: less
    std::size_t visible_px = 0;      ///< pixels of the object id in the left image
    bool moving = false;             ///< the object moves in the world at this frame
};

/// One rendered frame.
struct SimFrame {
    int width = 0, height = 0;
    std::vector<std::uint8_t> left, right;  ///< 8-bit grey, row-major
    std::vector<std::uint16_t> object_id;   ///< left view: 0 static world or sky, else track id + 1
    std::vector<float> depth_m;             ///< left view: z of the surface, +inf for sky
    std::vector<SimObjectLabel> objects;    ///< labelled objects, by track id
    RigidMotion pose;                       ///< T_{camera 0 <- camera of this frame}
    double time_s = 0;
};

/// Projects a box's 8 corners (near-clipped at `near_m`) and returns the raw and image-clipped rectangles.
inline bool project_object_box(const StereoCamera& cam, const RigidMotion& camera_from_object, double l, double w,
                               double h, BoundingBox& raw, BoundingBox& clipped, double near_m = 0.1) {
    std::array<Eigen::Vector3d, 8> c;
    for (int i = 0; i < 8; ++i)
        c[static_cast<std::size_t>(i)] =
            camera_from_object * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * l, (i & 2 ? 0.5 : -0.5) * w, i & 4 ? h : 0.0);
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    bool any = false;
    auto add = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector2d q = cam.project(p);
        x0 = std::min(x0, q.x()), y0 = std::min(y0, q.y()), x1 = std::max(x1, q.x()), y1 = std::max(y1, q.y());
        any = true;
    };
    for (const auto& p : c)
        if (p.z() >= near_m) add(p);
    for (int a = 0; a < 8; ++a)
        for (int bit : {1, 2, 4}) {
            const int b = a | bit;
            if (b == a) continue;
            const Eigen::Vector3d &p = c[static_cast<std::size_t>(a)], &q = c[static_cast<std::size_t>(b)];
            if ((p.z() < near_m) != (q.z() < near_m)) add(p + (q - p) * ((near_m - p.z()) / (q.z() - p.z())));
        }
    if (!any) return false;
    raw = {static_cast<float>(x0), static_cast<float>(y0), static_cast<float>(x1), static_cast<float>(y1)};
    if (raw.x_max < 0 || raw.y_max < 0 || raw.x_min > cam.width_px - 1 || raw.y_min > cam.height_px - 1) return false;
    clipped = raw.clipped(static_cast<float>(cam.width_px), static_cast<float>(cam.height_px));
    return clipped.is_valid();
}

/// Renders a simulated sequence frame by frame (any order).
class StereoSimulator {
public:
    explicit StereoSimulator(const SimConfig& config)
        : config_(config),
          camera_(kitti_like_camera()),
          textures_(config.seed),
          world_(build_world(config.scenario, config.seed, config.frames)),
          raster_(camera_, textures_, config.raster),
          sensor_(config.sensor) {
        world_from_first_inverse_ = world_from_camera(0).inverse();
    }

    [[nodiscard]] const StereoCamera& camera() const noexcept { return camera_; }
    [[nodiscard]] std::size_t size() const noexcept { return config_.frames; }
    [[nodiscard]] const SimConfig& config() const noexcept { return config_; }
    [[nodiscard]] const World& world() const noexcept { return world_; }

    /// T_{world<-left camera} at `frame`.
    [[nodiscard]] RigidMotion world_from_camera(std::size_t frame) const {
        if (frame >= size()) throw InvalidArgument("StereoSimulator: frame " + std::to_string(frame) + " out of range");
        return ego_camera_pose(world_.road, world_.ego, world_.ego_states[frame], 0.1 * static_cast<double>(frame), world_.ego_phase);
    }
    /// T_{camera 0 <- camera of frame} (the KITTI pose; the identity at frame 0).
    [[nodiscard]] RigidMotion pose(std::size_t frame) const {
        return frame == 0 ? RigidMotion::identity() : world_from_first_inverse_ * world_from_camera(frame);
    }

    /// Renders `frame` into `out` (buffers reused: no allocation once warm).
    void render(std::size_t frame, SimFrame& out) {
        const double t = 0.1 * static_cast<double>(frame);
        const RigidMotion world_from_left = world_from_camera(frame);
        const RigidMotion world_from_right = world_from_left * RigidMotion{Eigen::Matrix3d::Identity(), {camera_.baseline_m, 0, 0}};
        const double s_ego = world_.ego_states[frame].s_m;
        out.width = camera_.width_px, out.height = camera_.height_px, out.time_s = t;
        out.pose = frame == 0 ? RigidMotion::identity() : world_from_first_inverse_ * world_from_left;
        for (int view = 0; view < 2; ++view) {
            RenderTarget& target = view == 0 ? left_ : right_;
            const RigidMotion camera_from_world = (view == 0 ? world_from_left : world_from_right).inverse();
            target.clear(camera_.width_px, camera_.height_px, world_.objects.size());
            draw_world(target, camera_from_world, s_ego, t);
            const FrameExposure e = frame_exposure(sensor_.config(), config_.seed, frame);
            Rng noise(config_.seed * 0x2545f4914f6cdd1dULL + frame * 2 + static_cast<std::size_t>(view) + 7);
            sensor_.expose(target.radiance, target.width, target.height,
                           e.gain * (view == 0 ? 1.0 : sensor_.config().right_gain), e.blur, noise, view == 0 ? out.left : out.right);
        }
        out.object_id = left_.object_id;
        out.depth_m = left_.depth_m;
        label_objects(world_from_left, t, out.objects);
    }

private:
    void draw_world(RenderTarget& target, const RigidMotion& camera_from_world, double s_ego, double t) {
        const auto& chunks = world_.street.chunks;
        std::size_t c0 = 0, c1 = chunks.size();
        if (config_.raster.culling) {
            c0 = static_cast<std::size_t>(std::max(0.0, s_ego - 30.0) / StaticWorld::kChunkM);
            c1 = std::min(chunks.size(), static_cast<std::size_t>((s_ego + 170.0) / StaticWorld::kChunkM) + 1);
        }
        for (std::size_t c = c0; c < c1; ++c)
            for (const Primitive& p : chunks[c]) raster_.draw(target, p, camera_from_world, 0);
        const Eigen::Vector3d eye = camera_from_world.inverse().translation;
        for (const SceneObject& o : world_.objects) {
            const RigidMotion world_from_object = o.trajectory.world_from_object(world_.road, t);
            if (config_.raster.culling && (world_from_object.translation - eye).squaredNorm() > 170.0 * 170.0) continue;
            const RigidMotion camera_from_object = camera_from_world * world_from_object;
            for (const Primitive& p : o.model.parts)
                raster_.draw(target, p, camera_from_object, static_cast<std::uint16_t>(o.track_id + 1));
        }
    }

    void label_objects(const RigidMotion& world_from_left, double t, std::vector<SimObjectLabel>& labels) {
        labels.clear();
        visible_.assign(world_.objects.size() + 1, 0);
        for (std::uint16_t id : left_.object_id) ++visible_[id];
        const RigidMotion left_from_world = world_from_left.inverse();
        for (const SceneObject& o : world_.objects) {
            const std::size_t id = static_cast<std::size_t>(o.track_id) + 1;
            if (visible_[id] < config_.min_visible_px) continue;
            SimObjectLabel l;
            l.track_id = o.track_id, l.object_class = o.model.object_class;
            l.length_m = o.model.length_m, l.width_m = o.model.width_m, l.height_m = o.model.height_m;
            l.camera_from_object = left_from_world * o.trajectory.world_from_object(world_.road, t);
            if (l.camera_from_object.translation.norm() > config_.label_range_m) continue;
            BoundingBox raw;
            if (!project_object_box(camera_, l.camera_from_object, l.length_m, l.width_m, l.height_m, raw, l.box_2d)) continue;
            l.truncation = raw.area() > 0 ? std::clamp(1.0 - static_cast<double>(l.box_2d.area()) / raw.area(), 0.0, 1.0) : 0.0;
            l.visible_px = visible_[id];
            const double seen = left_.coverage[id] > 0 ? static_cast<double>(visible_[id]) / left_.coverage[id] : 0.0;
            l.occlusion = seen >= 0.8 ? 0 : (seen >= 0.4 ? 1 : 2);
            l.moving = o.trajectory.moving_at(t);
            labels.push_back(l);
        }
    }

    SimConfig config_;
    StereoCamera camera_;
    TextureBank textures_;
    World world_;
    Rasterizer raster_;
    SensorModel sensor_;
    RigidMotion world_from_first_inverse_;
    RenderTarget left_, right_;
    std::vector<std::size_t> visible_;
};

}  // namespace mlpslam::sim
