// The street simulator: boxes, object ids, depths and poses of rendered frames agree with each
// other; the same seed gives the same bytes; ORB finds features at every pyramid level.

#include <catch2/catch.hpp>

#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/sim/sequence.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

using namespace mlpslam;

namespace {

sim::SimConfig config_of(sim::Scenario s, std::uint64_t seed, std::size_t frames) {
    sim::SimConfig c;
    c.scenario = s, c.seed = seed, c.frames = frames;
    return c;
}

const sim::SimObjectLabel* label_of(const sim::SimFrame& f, int track) {
    for (const auto& o : f.objects)
        if (o.track_id == track) return &o;
    return nullptr;
}

/// Inverse depth interpolated bilinearly at (u, v) of a render, or NaN when the four pixels are
/// not one smooth static surface (an id other than 0, sky, or depths differing by over 2 %).
double smooth_static_depth(const sim::SimFrame& f, double u, double v) {
    const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
    if (x < 0 || y < 0 || x + 1 >= f.width || y + 1 >= f.height) return NAN;
    double inv[4], lo = 1e30, hi = 0;
    for (int k = 0; k < 4; ++k) {
        const std::size_t i = static_cast<std::size_t>((y + k / 2) * f.width + x + k % 2);
        if (f.object_id[i] != 0 || !std::isfinite(f.depth_m[i])) return NAN;
        inv[k] = 1.0 / f.depth_m[i];
        lo = std::min(lo, static_cast<double>(f.depth_m[i])), hi = std::max(hi, static_cast<double>(f.depth_m[i]));
    }
    if (hi > 1.02 * lo) return NAN;
    const double ax = u - x, ay = v - y;
    const double top = inv[0] + ax * (inv[1] - inv[0]), bottom = inv[2] + ax * (inv[3] - inv[2]);
    return 1.0 / (top + ay * (bottom - top));
}

}  // namespace

TEST_CASE("simulated frames: boxes, object ids, depths and poses agree", "[sim]") {
    for (const auto scenario : {sim::Scenario::Parked, sim::Scenario::Highway, sim::Scenario::Junction, sim::Scenario::Static}) {
        INFO("scenario " << sim::to_string(scenario));
        sim::StereoSimulator simulator(config_of(scenario, 11, 2));
        const StereoCamera& cam = simulator.camera();
        sim::SimFrame f0, f1;
        simulator.render(0, f0);
        simulator.render(1, f1);
        REQUIRE(f0.width == 1241);
        REQUIRE(f0.height == 376);
        CHECK(f0.pose.translation.norm() < 1e-12);
        CHECK((f0.pose.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-12);
        const double step_m = f1.pose.translation.norm();
        CHECK(step_m > 0.5);   // about 1 m per frame at 9-11 m/s
        CHECK(step_m < 1.5);

        // Every pixel of an object lies in its 2-D box and, back-projected with its depth, inside its 3-D box.
        std::size_t object_px = 0, unlabelled_px = 0, moving_objects = 0;
        std::vector<std::size_t> count(simulator.world().objects.size() + 1, 0);
        for (int v = 0; v < f0.height; ++v)
            for (int u = 0; u < f0.width; ++u) {
                const std::size_t i = static_cast<std::size_t>(v * f0.width + u);
                const int id = f0.object_id[i];
                if (id == 0) continue;
                ++count[static_cast<std::size_t>(id)];
                const sim::SimObjectLabel* o = label_of(f0, id - 1);
                if (!o) {
                    ++unlabelled_px;
                    continue;
                }
                ++object_px;
                const bool in_box = u >= o->box_2d.x_min - 1e-3 && u <= o->box_2d.x_max + 1e-3 &&
                                    v >= o->box_2d.y_min - 1e-3 && v <= o->box_2d.y_max + 1e-3;
                if (!in_box) FAIL_CHECK("pixel " << u << "," << v << " of track " << id - 1 << " outside its 2-D box");
                const Eigen::Vector3d p = o->camera_from_object.inverse() * cam.back_project(u, v, f0.depth_m[i]);
                const double tol = 0.01;
                const bool in_3d = std::abs(p.x()) <= 0.5 * o->length_m + tol && std::abs(p.y()) <= 0.5 * o->width_m + tol &&
                                   p.z() >= -tol && p.z() <= o->height_m + tol;
                if (!in_3d) FAIL_CHECK("pixel " << u << "," << v << " of track " << id - 1 << " outside its 3-D box: " << p.transpose());
            }
        for (const auto& o : f0.objects) {
            CHECK(o.visible_px == count[static_cast<std::size_t>(o.track_id + 1)]);
            CHECK(o.visible_px >= simulator.config().min_visible_px);
            moving_objects += o.moving;
        }
        for (std::size_t id = 1; id < count.size(); ++id)  // unlabelled objects: too few pixels or too far
            if (count[id] > 0 && !label_of(f0, static_cast<int>(id) - 1)) {
                const RigidMotion c = simulator.world_from_camera(0).inverse() *
                                      simulator.world().objects[id - 1].trajectory.world_from_object(simulator.world().road, 0.0);
                CHECK((count[id] < simulator.config().min_visible_px || c.translation.norm() > simulator.config().label_range_m));
            }
        CHECK(object_px > 2000);
        CHECK(f0.objects.size() >= 3);
        if (scenario == sim::Scenario::Static) CHECK(moving_objects == 0);
        else CHECK(moving_objects >= 1);

        // A static pixel, back-projected with its rendered depth and moved by the true relative pose,
        // lands on the same surface in the next frame's render: its depth there, back-projected and
        // moved back, reprojects onto the original pixel.
        const RigidMotion one_from_zero = f1.pose.inverse() * f0.pose;
        std::vector<double> errors;
        for (int v = 2; v < f0.height - 2; v += 3)
            for (int u = 2; u < f0.width - 2; u += 3) {
                const std::size_t i = static_cast<std::size_t>(v * f0.width + u);
                if (f0.object_id[i] != 0 || !std::isfinite(f0.depth_m[i])) continue;
                const Eigen::Vector3d x1 = one_from_zero * cam.back_project(u, v, f0.depth_m[i]);
                if (x1.z() < 0.5) continue;
                const Eigen::Vector2d q = cam.project(x1);
                const double z = smooth_static_depth(f1, q.x(), q.y());
                if (!std::isfinite(z) || std::abs(z - x1.z()) > 0.01 * x1.z()) continue;  // occluded, edge or out of view
                const Eigen::Vector2d back = cam.project(one_from_zero.inverse() * cam.back_project(q.x(), q.y(), z));
                errors.push_back((back - Eigen::Vector2d(u, v)).norm());
            }
        REQUIRE(errors.size() > 10000);
        std::sort(errors.begin(), errors.end());
        INFO("static points " << errors.size() << ", median " << errors[errors.size() / 2] << " px, 99th percentile "
                              << errors[errors.size() * 99 / 100] << " px, max " << errors.back());
        CHECK(errors[errors.size() * 99 / 100] < 0.5);
        CHECK(errors[errors.size() / 2] < 0.05);
    }
}

TEST_CASE("simulator: the same seed gives the same bytes, another seed others", "[sim]") {
    sim::StereoSimulator a(config_of(sim::Scenario::Junction, 5, 3)), b(config_of(sim::Scenario::Junction, 5, 3));
    sim::StereoSimulator c(config_of(sim::Scenario::Junction, 6, 3));
    sim::SimFrame fa, fb, fc;
    a.render(2, fa);
    b.render(2, fb);
    c.render(2, fc);
    CHECK(fa.left == fb.left);
    CHECK(fa.right == fb.right);
    CHECK(fa.object_id == fb.object_id);
    REQUIRE(fa.objects.size() == fb.objects.size());
    for (std::size_t i = 0; i < fa.objects.size(); ++i) {
        CHECK(fa.objects[i].track_id == fb.objects[i].track_id);
        CHECK(fa.objects[i].camera_from_object.translation == fb.objects[i].camera_from_object.translation);
    }
    CHECK(fa.pose.translation == fb.pose.translation);
    CHECK(fa.left != fc.left);
    // Frames are independent of the order in which they are rendered.
    sim::SimFrame again;
    a.render(0, again);
    a.render(2, again);
    CHECK(again.left == fa.left);
    CHECK_THROWS_AS(a.render(3, again), InvalidArgument);
    CHECK_THROWS_AS(sim::StereoSimulator(config_of(sim::Scenario::Parked, 1, 0)), InvalidArgument);
    CHECK(sim::parse_scenario("junction") == sim::Scenario::Junction);
    CHECK_FALSE(sim::parse_scenario("city").has_value());
}

TEST_CASE("simulated frames carry ORB features at every pyramid level and sane stereo depth", "[sim]") {
    for (const auto scenario : {sim::Scenario::Parked, sim::Scenario::Highway}) {
        INFO("scenario " << sim::to_string(scenario));
        sim::StereoSimulator simulator(config_of(scenario, 3, 1));
        sim::SimFrame f;
        simulator.render(0, f);
        opencv::StereoOrbFrontend frontend(simulator.camera(), opencv::OrbFrontendConfig{});
        const cv::Mat left(f.height, f.width, CV_8UC1, f.left.data()), right(f.height, f.width, CV_8UC1, f.right.data());
        const opencv::StereoFrame frame = frontend.process(left, right);
        std::array<int, 8> per_level{};
        for (const auto& kp : frame.keypoints)
            if (kp.octave >= 0 && kp.octave < 8) ++per_level[static_cast<std::size_t>(kp.octave)];
        INFO("keypoints " << frame.size() << ", per level " << per_level[0] << " " << per_level[1] << " " << per_level[2] << " "
                          << per_level[3] << " " << per_level[4] << " " << per_level[5] << " " << per_level[6] << " "
                          << per_level[7] << ", with stereo depth " << frame.stereo_count());
        CHECK(frame.size() > 1500);
        for (int n : per_level) CHECK(n >= 20);
        const double stereo_fraction = static_cast<double>(frame.stereo_count()) / static_cast<double>(frame.size());
        // The same frontend finds a stereo match for 46-48 % of its 2000 keypoints on frames 0, 50
        // and 100 of the shared KITTI raw drive; the simulator gives 40-49 % over its scenarios.
        CHECK(stereo_fraction > 0.35);
        CHECK(stereo_fraction < 0.9);
        // Stereo depths agree with the rendered depth for most matched static keypoints.
        std::size_t checked = 0, close = 0;
        for (std::size_t i = 0; i < frame.size(); ++i) {
            if (!(frame.depth_m[i] > 0)) continue;
            const int x = static_cast<int>(std::lround(frame.keypoints[i].pt.x)), y = static_cast<int>(std::lround(frame.keypoints[i].pt.y));
            const float z = f.depth_m[static_cast<std::size_t>(y * f.width + x)];
            if (!std::isfinite(z) || z > 40) continue;
            ++checked;
            close += std::abs(frame.depth_m[i] - z) < 0.05 * z + 0.1;
        }
        INFO("stereo depth within 5 % of the render: " << close << " of " << checked);
        CHECK(checked > 300);
        CHECK(static_cast<double>(close) > 0.8 * static_cast<double>(checked));
    }
}

TEST_CASE("simulator textures: every material has distinct variants and a street does not repeat itself", "[sim]") {
    // A street that showed one periodic tile per material looked the same every few metres: a
    // place-recognition system (ORB-SLAM2's) closed false loops on it and ended tens of metres off.
    STATIC_REQUIRE(sim::kTextureVariants >= 4);
    const sim::TextureBank bank(5);
    for (int m = 0; m < sim::kMaterialCount; ++m) {
        const auto material = static_cast<sim::Material>(m);
        for (int a = 0; a < sim::kTextureVariants; ++a)
            for (int b = a + 1; b < sim::kTextureVariants; ++b) {
                double diff = 0;
                for (int i = 0; i < 32; ++i)
                    for (int j = 0; j < 32; ++j) {
                        const float x = 0.1f * static_cast<float>(i), y = 0.1f * static_cast<float>(j);
                        diff += std::abs(bank.tile(material, static_cast<std::uint8_t>(a)).sample(x, y, 1.0f) -
                                         bank.tile(material, static_cast<std::uint8_t>(b)).sample(x, y, 1.0f));
                    }
                INFO("material " << m << ", variants " << a << " and " << b);
                CHECK(diff / 1024.0 > 2.0);  // grey levels, mean absolute difference
            }
    }

    const sim::Centreline road(std::vector<double>(200, 0.0));
    Rng rng(3);
    const sim::StaticWorld street = sim::build_street(road, sim::StreetLayout{}, {}, 300.0, rng);
    std::array<int, sim::kTextureVariants> asphalt{};
    struct Building {
        std::uint8_t variant;
        float scale;
    };
    std::vector<std::pair<std::pair<float, float>, Building>> buildings;  // by (gain, bias): one per building
    for (const auto& chunk : street.chunks)
        for (const auto& p : chunk) {
            if (p.material == sim::Material::Asphalt) ++asphalt[p.variant];
            if (!sim::has_windows(p.material) || p.edge_a.z() != 0.0 || p.edge_a.norm() < 1e-9) continue;
            const std::pair<float, float> key{p.gain, p.bias};
            const Building b{p.variant, p.tex_a.x() / static_cast<float>(p.edge_a.norm())};
            const auto it = std::find_if(buildings.begin(), buildings.end(), [&](const auto& e) { return e.first == key; });
            if (it == buildings.end()) {
                buildings.push_back({key, b});
                continue;
            }
            // every piece of a building with windows: the building's variant and window spacing
            CHECK(it->second.variant == b.variant);
            CHECK(it->second.scale == Approx(b.scale).epsilon(1e-5));
        }
    for (int v = 0; v < sim::kTextureVariants; ++v) CHECK(asphalt[static_cast<std::size_t>(v)] > 0);
    REQUIRE(buildings.size() >= 10);
    std::array<int, sim::kTextureVariants> used{};
    float lo = 10, hi = 0;
    for (const auto& [key, b] : buildings) ++used[b.variant], lo = std::min(lo, b.scale), hi = std::max(hi, b.scale);
    CHECK(std::count_if(used.begin(), used.end(), [](int n) { return n > 0; }) >= 5);
    CHECK(lo >= 0.8f);
    CHECK(hi <= 1.25f);
    CHECK(hi - lo > 0.2f);
}
