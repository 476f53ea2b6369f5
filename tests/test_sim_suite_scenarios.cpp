// The evidence suite's scenarios do what each is for, checked on the world itself (the objects'
// boxes projected into the ego's camera at every frame, no rendering): crossing's long vehicles
// fill the view while the ego waits, jam's traffic moves with the ego close ahead and alongside,
// overtake's buses and trucks fill one side, depot's movers are small and its big boxes static.

#include <mlpslam/sim/sequence.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <vector>

using namespace mlpslam;

namespace {

struct Seen {
    const sim::SceneObject* object = nullptr;
    double distance_m = 0;   // camera z of the box's nearest corner
    double width_share = 0;  // clipped box width / image width
    double area_share = 0;   // clipped box area / image area
    bool moving = false;
};

// The objects in front of the camera at `frame` whose box is in the image.
std::vector<Seen> seen_at(const sim::StereoSimulator& s, std::size_t frame) {
    std::vector<Seen> out;
    const StereoCamera& cam = s.camera();
    const RigidMotion camera_from_world = s.world_from_camera(frame).inverse();
    const double t = 0.1 * static_cast<double>(frame);
    for (const auto& o : s.world().objects) {
        const RigidMotion c = camera_from_world * o.trajectory.world_from_object(s.world().road, t);
        if (c.translation.z() < 0.5 || c.translation.norm() > 80.0) continue;
        BoundingBox raw, clipped;
        if (!sim::project_object_box(cam, c, o.model.length_m, o.model.width_m, o.model.height_m, raw, clipped)) continue;
        Seen v;
        v.object = &o, v.distance_m = c.translation.z(), v.moving = o.trajectory.moving_at(t);
        for (int i = 0; i < 8; ++i)
            v.distance_m = std::min(v.distance_m, (c * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * o.model.length_m,
                                                                        (i & 2 ? 0.5 : -0.5) * o.model.width_m,
                                                                        i & 4 ? o.model.height_m : 0.0)).z());
        v.width_share = (clipped.x_max - clipped.x_min) / cam.width_px;
        v.area_share = clipped.area() / (static_cast<double>(cam.width_px) * cam.height_px);
        out.push_back(v);
    }
    return out;
}

sim::StereoSimulator simulator_of(sim::Scenario scenario, std::uint64_t seed, std::size_t frames) {
    sim::SimConfig c;
    c.scenario = scenario, c.seed = seed, c.frames = frames;
    return sim::StereoSimulator(c);
}

bool is_long(ObjectClass c) { return c == ObjectClass::Bus || c == ObjectClass::Tram || c == ObjectClass::Truck; }

}  // namespace

TEST_CASE("suite scenario crossing: long vehicles fill the view close ahead while the ego waits", "[sim][suite]") {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        INFO("seed " << seed);
        const auto s = simulator_of(sim::Scenario::Crossing, seed, 150);
        std::size_t standing = 0, filled = 0, pedestrians_in_front = 0;
        for (std::size_t f = 0; f < s.size(); ++f) {
            if (s.world().ego_states[f].speed_mps > 0.01) continue;
            ++standing;
            double long_share = 0;
            for (const Seen& v : seen_at(s, f)) {
                if (v.moving && is_long(v.object->model.object_class) && v.distance_m >= 7.0 && v.distance_m <= 20.0)
                    long_share = std::max(long_share, v.width_share);
                if (v.moving && v.object->model.object_class == ObjectClass::Pedestrian && v.distance_m < 8.0) ++pedestrians_in_front;
            }
            filled += long_share >= 0.3;
        }
        CHECK(standing >= 40);                      // a wait of 4-8 s within the 15 s
        CHECK(filled >= standing / 2);              // a long mover covers >= 30 % of the width most of the wait
        CHECK(pedestrians_in_front > 0);
        CHECK(s.world().ego_states.back().speed_mps > 1.0);  // and then it pulls away
    }
}

TEST_CASE("suite scenario jam: stop-and-go traffic 4-15 m away moves with the ego", "[sim][suite]") {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        INFO("seed " << seed);
        const auto s = simulator_of(sim::Scenario::Jam, seed, 150);
        std::size_t close_movers = 0, creeping_while_standing = 0, standing = 0;
        std::vector<double> mover_area;
        for (std::size_t f = 0; f < s.size(); ++f) {
            CHECK(s.world().ego_states[f].speed_mps <= 5.0 + 1e-9);
            const bool stands = s.world().ego_states[f].speed_mps < 0.01;
            standing += stands;
            double area = 0;
            bool close = false, creep = false;
            for (const Seen& v : seen_at(s, f)) {
                const bool jam_traffic = v.object->trajectory.profile != nullptr;  // moves with the ego, stands with it
                close = close || (jam_traffic && v.distance_m >= 4.0 && v.distance_m <= 15.0);
                if (!v.moving) continue;
                area += v.area_share;
                creep = creep || (v.distance_m <= 15.0);
            }
            close_movers += close;
            creeping_while_standing += stands && creep;
            mover_area.push_back(area);
        }
        std::sort(mover_area.begin(), mover_area.end());
        CHECK(standing >= 10);                       // it stops at least once
        CHECK(creeping_while_standing >= 3);         // and traffic close by moves while it stands
        CHECK(close_movers >= s.size() * 9 / 10);    // jam traffic 4-15 m away in almost every frame
        CHECK(mover_area[mover_area.size() * 3 / 4] >= 0.2);  // moving, its boxes cover much of the view
    }
}

TEST_CASE("suite scenario overtake: buses and trucks fill one side of the view for seconds", "[sim][suite]") {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        INFO("seed " << seed);
        const auto s = simulator_of(sim::Scenario::Overtake, seed, 150);
        std::size_t filled = 0;
        for (std::size_t f = 0; f < s.size(); ++f) {
            double share = 0;
            for (const Seen& v : seen_at(s, f))
                if (v.moving && (is_long(v.object->model.object_class) || v.object->model.object_class == ObjectClass::Van))
                    share = std::max(share, v.width_share);
            filled += share >= 0.25;
        }
        CHECK(filled >= 40);  // 2-4 s per overtaker, several per 15 s
    }
}

TEST_CASE("suite scenario depot: only small things move, the big boxes stand", "[sim][suite]") {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        INFO("seed " << seed);
        const auto s = simulator_of(sim::Scenario::Depot, seed, 150);
        std::size_t moving_cars = 0, big_static = 0;
        for (const auto& o : s.world().objects) {
            const bool moves = o.trajectory.speed_mps > 0;
            const ObjectClass c = o.model.object_class;
            if (moves) {
                CHECK((c == ObjectClass::Pedestrian || c == ObjectClass::Cyclist || c == ObjectClass::Car));
                moving_cars += c == ObjectClass::Car;
            } else {
                big_static += is_long(c);
            }
        }
        CHECK(moving_cars == 1);
        CHECK(big_static >= 10);
        std::vector<double> moving_area, static_big_area;
        for (std::size_t f = 0; f < s.size(); f += 5)
            for (const Seen& v : seen_at(s, f)) {
                if (v.moving) moving_area.push_back(v.area_share);
                else if (is_long(v.object->model.object_class)) static_big_area.push_back(v.area_share);
            }
        REQUIRE(!moving_area.empty());
        REQUIRE(!static_big_area.empty());
        std::sort(moving_area.begin(), moving_area.end());
        std::sort(static_big_area.begin(), static_big_area.end());
        CHECK(moving_area[moving_area.size() / 2] < static_big_area[static_big_area.size() / 2]);
    }
}

TEST_CASE("every scenario has a name that parses back", "[sim]") {
    for (std::size_t i = 0; i < sim::kScenarioNames.size(); ++i) {
        const auto s = static_cast<sim::Scenario>(i);
        CHECK(sim::parse_scenario(sim::to_string(s)) == s);
        CHECK_NOTHROW(sim::build_world(s, 4, 30));
    }
}
