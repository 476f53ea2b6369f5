#pragma once
/// @file sim/scenarios.hpp
/// The scenarios of the street simulator and the world each one builds from a seed: the road's
/// curvature, junctions, the static street, parked cars, and every mover (oncoming and leading
/// traffic, overtakers, cyclists, pedestrians on the sidewalks, cars, pedestrians and a tram
/// crossing at junctions, a bus), plus the ego vehicle's stops and speed.

#include <mlpslam/error.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/sim/motion.hpp>
#include <mlpslam/sim/street.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::sim {

/// The scenarios (see docs/simulator.md).
enum class Scenario : std::uint8_t {
    Parked,    ///< residential street, many parked cars, few movers (like KITTI 00)
    Highway,   ///< two lanes each way, many fast movers, overtaking (like KITTI 01)
    Junction,  ///< junctions every 70-95 m with stops, crossing cars, pedestrians and a tram
    Static,    ///< parked cars and standing pedestrians only: no movers
};

inline constexpr std::array<std::string_view, 4> kScenarioNames{"parked", "highway", "junction", "static"};

/// Lower-case name of a scenario.
[[nodiscard]] constexpr std::string_view to_string(Scenario s) noexcept { return kScenarioNames[static_cast<std::size_t>(s)]; }

/// Parses a scenario name; nullopt for an unknown one.
[[nodiscard]] inline std::optional<Scenario> parse_scenario(std::string_view name) noexcept {
    for (std::size_t i = 0; i < kScenarioNames.size(); ++i)
        if (name == kScenarioNames[i]) return static_cast<Scenario>(i);
    return std::nullopt;
}

/// Most objects one sequence may hold: track id + 1 must fit the 16-bit object-id image.
inline constexpr std::size_t kMaxSimObjects = 65534;
/// Most frames of one simulated sequence (about 100 km of street: the object-id limit is reached
/// near 180 km, and the street's primitives stay under 100 MB).
inline constexpr std::size_t kMaxSimFrames = 100'000;

/// Everything of one simulated sequence except the images.
struct World {
    Centreline road;
    StreetLayout layout;
    std::vector<double> junctions_m;
    StaticWorld street;
    std::vector<SceneObject> objects;
    EgoConfig ego;
    std::vector<EgoState> ego_states;  ///< one per frame
    double ego_phase = 0;              ///< phase of the sway and pitch oscillations
};

namespace detail {

/// Time (s) of the first frame at which the ego has reached arc length s, or the last frame's.
inline double ego_time_at(const std::vector<EgoState>& states, double s) {
    for (std::size_t f = 0; f < states.size(); ++f)
        if (states[f].s_m >= s - 0.05) return 0.1 * static_cast<double>(f);
    return 0.1 * static_cast<double>(states.size());
}

/// Adds an object of class c with a random size for its class.
inline void add_object(World& w, Rng& rng, ObjectClass c, const Trajectory& t) {
    if (w.objects.size() >= kMaxSimObjects)
        throw InvalidArgument("simulate: more than " + std::to_string(kMaxSimObjects) +
                              " objects do not fit the 16-bit object-id image; ask for fewer frames");
    double l = 4.3, wd = 1.8, h = 1.5;
    switch (c) {
        case ObjectClass::Car: l = rng.uniform(3.8, 4.8), wd = rng.uniform(1.7, 1.9), h = rng.uniform(1.4, 1.6); break;
        case ObjectClass::Van: l = rng.uniform(4.8, 5.3), wd = rng.uniform(1.9, 2.0), h = rng.uniform(1.9, 2.2); break;
        case ObjectClass::Bus: l = 12.0, wd = 2.5, h = 3.1; break;
        case ObjectClass::Tram: l = 25.0, wd = 2.6, h = 3.3; break;
        case ObjectClass::Pedestrian: l = 0.6, wd = 0.6, h = rng.uniform(1.6, 1.9); break;
        case ObjectClass::Cyclist: l = 1.8, wd = 0.6, h = rng.uniform(1.7, 1.85); break;
        default: break;
    }
    SceneObject o;
    o.track_id = static_cast<int>(w.objects.size());
    o.model = make_object_model(c, l, wd, h, rng);
    o.trajectory = t;
    w.objects.push_back(std::move(o));
}

/// A stream of objects along one lane from s_begin to s_end with random gaps in [g0, g1].
inline void add_lane(World& w, Rng& rng, double s_begin, double s_end, double lateral, double direction, double speed,
                     double g0, double g1, double van_fraction = 0.15) {
    for (double s = s_begin + rng.uniform(0, g1 - g0); s < s_end; s += rng.uniform(g0, g1)) {
        Trajectory t;
        t.s0_m = s, t.lateral_m = lateral, t.direction = direction, t.speed_mps = speed;
        add_object(w, rng, rng.uniform() < van_fraction ? ObjectClass::Van : ObjectClass::Car, t);
    }
}

}  // namespace detail

/// Builds the world of `scenario` for `frames` frames at 10 Hz from `seed`.
/// @throws InvalidArgument when frames is 0 or above kMaxSimFrames, or the sequence would hold too many objects.
[[nodiscard]] inline World build_world(Scenario scenario, std::uint64_t seed, std::size_t frames) {
    if (frames == 0 || frames > kMaxSimFrames)
        throw InvalidArgument("simulate: the frame count must be in [1, " + std::to_string(kMaxSimFrames) + "], got " +
                              std::to_string(frames));
    using detail::add_lane;
    using detail::add_object;
    Rng rng(seed ^ (0x5eed0000ULL + static_cast<std::uint64_t>(scenario)));
    World w;
    const bool highway = scenario == Scenario::Highway, junction = scenario == Scenario::Junction;
    const bool movers = scenario != Scenario::Static;
    StreetLayout& lay = w.layout;
    if (highway) lay.lanes_per_direction = 2, lay.lane_width_m = 3.6, lay.parking_m = 0.0, lay.sidewalk_m = 2.5, lay.setback_m = 14.0;
    w.ego.cruise_mps = highway ? 11.0 : (junction ? 9.0 : 10.0);
    w.ego.lateral_m = highway ? -1.5 * lay.lane_width_m : -0.5 * lay.lane_width_m + 0.15;
    w.ego.wait_s = junction ? 6.0 : 4.0;
    w.ego_phase = rng.uniform(0, 6.283);
    const double s_start = 30.0, duration = 0.1 * static_cast<double>(frames);
    const double length = s_start + w.ego.cruise_mps * duration + 220.0;
    // Junctions on straight stretches; the ego stops before some of them.
    if (!highway) {
        const double g0 = junction ? 70.0 : 150.0, g1 = junction ? 95.0 : 250.0;
        for (double s = s_start + (junction ? 45.0 : 90.0); s < length - 80.0; s += rng.uniform(g0, g1)) w.junctions_m.push_back(s);
    }
    const double W = lay.half_width_m(), wc = lay.cross_half_width_m;
    for (double j : w.junctions_m)
        if (junction || rng.uniform() < 0.5) w.ego.stops_m.push_back(j - wc - 6.0);
    // Curvature: straights and arcs, ramped over 15 m, straight within 30 m of a junction.
    std::vector<double> target(static_cast<std::size_t>(length) + 1, 0.0), curvature(target.size(), 0.0);
    for (std::size_t i = 0; i < target.size();) {
        const auto n = static_cast<std::size_t>(rng.uniform(40, 150));
        const double r = highway ? rng.uniform(350, 900) : rng.uniform(90, 300);
        const double k = rng.uniform() < 0.45 ? 0.0 : (rng.uniform() < 0.5 ? -1.0 : 1.0) / r;
        for (std::size_t j = i; j < std::min(target.size(), i + n); ++j)
            target[j] = near_junction(w.junctions_m, static_cast<double>(j), 45.0) || j < 40 ? 0.0 : k;
        i += n;
    }
    double k = 0;
    for (std::size_t i = 0; i < target.size(); ++i) {
        const double step = 1.0 / (90.0 * 15.0);
        k += std::clamp(target[i] - k, -step, step);
        curvature[i] = k;
    }
    w.road = Centreline(curvature);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);

    // Parked cars along both kerbs (never near a junction or its crossing).
    const double parked_density = scenario == Scenario::Parked ? 0.85 : (scenario == Scenario::Highway ? 0.0 : 0.55);
    if (lay.parking_m > 0)
        for (double side : {-1.0, 1.0}) {
            for (double s = 3.0; s < length;) {
                if (near_junction(w.junctions_m, s - 5.0, wc + 9.0)) {
                    s += 1.0;
                    continue;
                }
                if (rng.uniform() > parked_density) {
                    s += rng.uniform(4, 12);
                    continue;
                }
                Trajectory t;
                t.lateral_m = side * (W - 1.05), t.direction = side < 0 ? 1.0 : -1.0;
                add_object(w, rng, rng.uniform() < 0.12 ? ObjectClass::Van : ObjectClass::Car, t);
                const double l = w.objects.back().model.length_m;
                w.objects.back().trajectory.s0_m = s + 0.5 * l;
                s += l + rng.uniform(0.8, 4.0);
            }
        }
    // Pedestrians on the sidewalks: walking either way, or standing.
    const double ped_gap = junction ? 35.0 : 45.0;
    if (!highway)
        for (double side : {-1.0, 1.0})
            for (double s = s_start - 10.0 + rng.uniform(0, ped_gap); s < length; s += rng.uniform(0.5, 1.5) * ped_gap) {
                Trajectory t;
                t.s0_m = s, t.lateral_m = side * (W + lay.sidewalk_m * rng.uniform(0.45, 0.8));
                t.direction = rng.uniform() < 0.5 ? 1.0 : -1.0;
                t.speed_mps = movers && rng.uniform() > 0.35 ? rng.uniform(1.1, 1.6) : 0.0;
                add_object(w, rng, ObjectClass::Pedestrian, t);
            }
    if (!movers) return w;

    const double far = length + 25.0 * duration;
    if (highway) {
        add_lane(w, rng, s_start + 15.0, far, 0.5 * lay.lane_width_m, -1.0, rng.uniform(18, 22), 25, 70);
        add_lane(w, rng, s_start + 15.0, far, 1.5 * lay.lane_width_m, -1.0, rng.uniform(16, 19), 30, 80);
        add_lane(w, rng, s_start - 12.0 * duration, length, -0.5 * lay.lane_width_m, 1.0, rng.uniform(15, 17), 30, 70, 0.25);
        add_lane(w, rng, s_start + 25.0, length, w.ego.lateral_m, 1.0, 13.0, 50, 100);
        Trajectory bus;  // a bus overtaking slowly in the inner lane
        bus.s0_m = s_start - 25.0, bus.lateral_m = -0.5 * lay.lane_width_m, bus.speed_mps = 12.5;
        add_object(w, rng, ObjectClass::Bus, bus);
        return w;
    }
    // Urban traffic: oncoming, leading, cyclists both ways.
    add_lane(w, rng, s_start + 10.0, far, 0.5 * lay.lane_width_m, -1.0, rng.uniform(8.5, 12), 40, 120);
    add_lane(w, rng, s_start + 25.0, length, w.ego.lateral_m, 1.0, w.ego.cruise_mps + 1.5, 70, 160);
    for (double side : {-1.0, 1.0})
        for (double s = s_start + 15.0 + rng.uniform(0, 60); s < length; s += rng.uniform(100, 220)) {
            Trajectory t;
            t.s0_m = s, t.lateral_m = side * (lay.lanes_per_direction * lay.lane_width_m - 0.45);
            t.direction = -side, t.speed_mps = rng.uniform(4, 6.5);
            add_object(w, rng, ObjectClass::Cyclist, t);
        }
    if (scenario == Scenario::Parked) {
        Trajectory bus;
        bus.s0_m = s_start + 140.0, bus.lateral_m = 0.5 * lay.lane_width_m, bus.direction = -1.0, bus.speed_mps = 9.0;
        add_object(w, rng, ObjectClass::Bus, bus);
    }
    // Crossing traffic at junctions, timed to pass while the ego approaches or waits.
    for (std::size_t ji = 0; ji < w.junctions_m.size(); ++ji) {
        const double j = w.junctions_m[ji];
        const bool stops = std::find(w.ego.stops_m.begin(), w.ego.stops_m.end(), j - wc - 6.0) != w.ego.stops_m.end();
        const double t_stop = detail::ego_time_at(w.ego_states, j - wc - 6.0);
        const double t0 = stops ? t_stop - 3.0 : detail::ego_time_at(w.ego_states, j - 70.0);
        const double t1 = stops ? t_stop + w.ego.wait_s - 2.5 : detail::ego_time_at(w.ego_states, j - 28.0);
        if (junction && ji == 1) {  // the tram crosses here
            Trajectory t;
            t.kind = Trajectory::Kind::Across, t.s0_m = j, t.direction = 1.0, t.speed_mps = 7.0;
            t.u0_m = -7.0 * (0.5 * (t0 + t1));
            add_object(w, rng, ObjectClass::Tram, t);
        } else {
            const int cars = junction ? 3 : 1;
            for (int c = 0; c < cars; ++c) {
                Trajectory t;
                t.kind = Trajectory::Kind::Across, t.s0_m = j, t.direction = (c % 2 == 0) ? 1.0 : -1.0;
                t.lateral_m = 1.75 * t.direction, t.speed_mps = rng.uniform(7.5, 11);
                const double tc = t0 + (t1 - t0) * (c + rng.uniform(0.1, 0.9)) / cars;
                t.u0_m = -t.direction * t.speed_mps * tc;
                add_object(w, rng, rng.uniform() < 0.2 ? ObjectClass::Van : ObjectClass::Car, t);
            }
        }
        if (junction && stops) {  // pedestrians on the zebra crossing, done before the ego pulls away
            for (int p = 0; p < 2; ++p) {
                Trajectory t;
                t.kind = Trajectory::Kind::Across, t.s0_m = j - wc - 2.5, t.lateral_m = rng.uniform(-1.0, 1.0);
                t.direction = p == 0 ? 1.0 : -1.0, t.speed_mps = rng.uniform(1.3, 1.7);
                t.u0_m = -t.direction * (W + 1.0);
                t.duration_s = 2.0 * (W + 1.0) / t.speed_mps;
                t.start_s = t_stop + w.ego.wait_s - 0.7 - t.duration_s - rng.uniform(0.0, 2.0);
                add_object(w, rng, ObjectClass::Pedestrian, t);
            }
        }
    }
    return w;
}

}  // namespace mlpslam::sim
