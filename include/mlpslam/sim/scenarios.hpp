#pragma once
/// @file sim/scenarios.hpp
/// The world each scenario builds from a seed (sim::build_world): for the everyday streets the
/// road's curvature, junctions, the static street, parked cars, and every mover (oncoming and
/// leading traffic, overtakers, cyclists, pedestrians on the sidewalks, cars, pedestrians and a
/// tram crossing at junctions, a bus), plus the ego vehicle's stops and speed; the evidence
/// suite's scenarios are in sim/suite_scenarios.hpp.

#include <mlpslam/sim/suite_scenarios.hpp>
#include <mlpslam/sim/world.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace mlpslam::sim {

namespace detail {

/// The everyday streets: parked, highway, junction, static.
[[nodiscard]] inline World build_everyday_world(Scenario scenario, std::uint64_t seed, std::size_t frames) {
    using detail::add_lane;
    using detail::add_object;
    Rng rng(seed ^ (0x5eed0000ULL + static_cast<std::uint64_t>(scenario)));
    World w;
    const bool highway = scenario == Scenario::Highway, junction = scenario == Scenario::Junction;
    const bool movers = scenario != Scenario::Static;
    StreetLayout& lay = w.layout;
    if (highway) lay.lanes_per_direction = 2, lay.lane_width_m = 3.6, lay.parking_m = 0.0, lay.sidewalk_m = 2.5, lay.setback_m = 14.0;
    if (scenario == Scenario::Parked) {
        // As on the real drive, the parked cars are the near, well-textured structure: plain
        // facades set back behind front gardens, few trees (docs/suite.md: box-dropping must cost the pose).
        lay.setback_m = 8.0, lay.facades = Material::Render, lay.tree_share = 0.3, lay.sidewalk_gap_scale = 1.6;
    }
    w.ego.cruise_mps = highway ? 11.0 : (junction ? 9.0 : 10.0);
    w.ego.lateral_m = highway ? -1.5 * lay.lane_width_m : -0.5 * lay.lane_width_m + 0.15;
    w.ego.wait_s = junction ? 6.0 : 4.0;
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    // Junctions on straight stretches; the ego stops before some of them.
    if (!highway) {
        const double g0 = junction ? 70.0 : 150.0, g1 = junction ? 95.0 : 250.0;
        for (double s = s_start + (junction ? 45.0 : 90.0); s < length - 80.0; s += rng.uniform(g0, g1)) w.junctions_m.push_back(s);
    }
    const double wc = lay.cross_half_width_m;
    for (double j : w.junctions_m)
        if (junction || rng.uniform() < 0.5) w.ego.stops_m.push_back(j - wc - 6.0);
    w.road = detail::curved_road(rng, length, w.junctions_m, highway ? 350.0 : 90.0, highway ? 900.0 : 300.0);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);

    // Parked cars along both kerbs (never near a junction or its crossing).
    const double parked_density = scenario == Scenario::Parked ? 0.85 : (scenario == Scenario::Highway ? 0.0 : 0.55);
    if (lay.parking_m > 0)
        detail::add_parked(w, rng, length, parked_density,
                           [](Rng& r) { return r.uniform() < 0.12 ? ObjectClass::Van : ObjectClass::Car; });
    if (!highway) detail::add_sidewalk_pedestrians(w, rng, s_start - 10.0, length, junction ? 35.0 : 45.0, movers ? 0.35 : 1.0);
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
    detail::add_urban_traffic(w, rng, s_start, length, far);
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
        if (junction && stops) detail::add_zebra_pedestrians(w, rng, j, t_stop, 2);
    }
    return w;
}

}  // namespace detail

/// Builds the world of `scenario` for `frames` frames at 10 Hz from `seed`.
/// @throws InvalidArgument when frames is 0 or above kMaxSimFrames, or the sequence would hold too many objects.
[[nodiscard]] inline World build_world(Scenario scenario, std::uint64_t seed, std::size_t frames) {
    if (frames == 0 || frames > kMaxSimFrames)
        throw InvalidArgument("simulate: the frame count must be in [1, " + std::to_string(kMaxSimFrames) + "], got " +
                              std::to_string(frames));
    switch (scenario) {
        case Scenario::Crossing: return detail::build_crossing(seed, frames);
        case Scenario::Jam: return detail::build_jam(seed, frames);
        case Scenario::Overtake: return detail::build_overtake(seed, frames);
        case Scenario::Depot: return detail::build_depot(seed, frames);
        case Scenario::OpenRoad: return detail::build_openroad(seed, frames);
        case Scenario::OnRamp: return detail::build_onramp(seed, frames);
        default: return detail::build_everyday_world(scenario, seed, frames);
    }
}

}  // namespace mlpslam::sim
