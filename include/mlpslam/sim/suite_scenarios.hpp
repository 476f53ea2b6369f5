#pragma once
/// @file sim/suite_scenarios.hpp
/// The evidence suite's scenarios (docs/suite.md), each built to test one part of the claim:
/// - `crossing`: the ego waits 4-8 s at a stop line while buses, trams, trucks and vans cross
///   8.5-14 m ahead, back to back, covering a third to most of the image width, in front of plain
///   facades; pedestrians cross in front; then it pulls away (movers must hurt a tracker that keeps them);
/// - `jam`: stop-and-go at 3.5-5 m/s; vans, buses and trucks 4-8 m ahead and alongside in the
///   next lane move with the ego (and move off before it), so their points agree with a standing
///   ego while it drives and with a moving one while it stands (movers must hurt);
/// - `overtake`: buses, trucks and vans overtake 3.2 m to the left at 1-2.5 m/s more than the ego,
///   filling the left of the image for seconds each, while the ego follows a truck 10-16 m ahead
///   that draws away slowly (movers must hurt);
/// - `depot` (the prior breaks): parked buses, trucks and vans are the near texture in front of
///   plain facades set far back, a tram stands at a stop and a queue of cars waits at a red light;
///   only cyclists, pedestrians and one car move (dropping every box must hurt; a classifier that
///   learnt "a big box moves" fails);
/// - `openroad` and `onramp`: little near texture, the strongest corners far off or on fast
///   traffic (a tracker that holds on streets it was not tuned on must hold here, or say it cannot).

#include <mlpslam/sim/world.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mlpslam::sim::detail {

/// Seeds a scenario's generator (as the everyday streets do: the scenario's index in the seed).
[[nodiscard]] inline Rng scenario_rng(Scenario s, std::uint64_t seed) {
    return Rng(seed ^ (0x5eed0000ULL + static_cast<std::uint64_t>(s)));
}

/// Draws one of `classes` with the given weights (summing to 1).
template <std::size_t N>
[[nodiscard]] ObjectClass pick_class(Rng& rng, const std::array<ObjectClass, N>& classes, const std::array<double, N>& weights) {
    double u = rng.uniform();
    for (std::size_t i = 0; i + 1 < N; ++i) {
        if (u < weights[i]) return classes[i];
        u -= weights[i];
    }
    return classes[N - 1];
}

inline constexpr std::array<ObjectClass, 4> kLongVehicles{ObjectClass::Bus, ObjectClass::Tram, ObjectClass::Truck, ObjectClass::Van};
inline constexpr std::array<ObjectClass, 4> kBigVehicles{ObjectClass::Van, ObjectClass::Bus, ObjectClass::Truck, ObjectClass::Car};

[[nodiscard]] inline World build_crossing(std::uint64_t seed, std::size_t frames) {
    Rng rng = scenario_rng(Scenario::Crossing, seed);
    World w;
    StreetLayout& lay = w.layout;
    // Plain facades behind front gardens: the crossers are the best-textured thing in view.
    lay.setback_m = 6.0, lay.facades = Material::Render, lay.tree_share = 0.3, lay.sidewalk_gap_scale = 1.6;
    w.ego.cruise_mps = 9.0;
    w.ego.lateral_m = -0.5 * lay.lane_width_m + 0.15;
    w.ego.wait_s = rng.uniform(4.0, 8.0);
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    const double wc = lay.cross_half_width_m;
    for (double s = s_start + rng.uniform(35.0, 50.0); s < length - 80.0; s += rng.uniform(70.0, 95.0)) w.junctions_m.push_back(s);
    // The ego waits 10.5-12 m before the cross road's centre (at the stop line), so the crossers
    // pass 8.5-14 m ahead and a bus covers half of the image width or more.
    const double stop_back = wc + 6.0 + rng.uniform(0.0, 1.5);
    for (double j : w.junctions_m) w.ego.stops_m.push_back(j - stop_back);
    w.road = curved_road(rng, length, w.junctions_m, 90.0, 300.0);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);
    add_parked(w, rng, length, 0.55, [](Rng& r) { return r.uniform() < 0.12 ? ObjectClass::Van : ObjectClass::Car; });
    add_sidewalk_pedestrians(w, rng, s_start - 10.0, length, 35.0, 0.35);
    add_urban_traffic(w, rng, s_start, length, length + 25.0 * duration);
    // At every stop: long vehicles crossing back to back, alternating lanes (8.75 and 12.25 m ahead
    // of the stopped camera), from just before the ego stands until its wait ends; each has left
    // the ego's lane before the ego reaches it.
    constexpr std::array<double, 4> weights{0.35, 0.1, 0.35, 0.2};
    for (double j : w.junctions_m) {
        const double t_stop = ego_time_at(w.ego_states, j - stop_back);
        if (t_stop >= duration) break;
        const double t_go = t_stop + w.ego.wait_s;
        double direction = rng.uniform() < 0.5 ? 1.0 : -1.0;
        double tc = t_stop - 1.0;  // time the next crosser's centre passes the road's centre line
        for (int k = 0; k < 8; ++k) {
            Trajectory t;
            t.kind = Trajectory::Kind::Across, t.s0_m = j, t.direction = direction;
            t.lateral_m = 1.75 * direction, t.speed_mps = rng.uniform(3.0, 6.0);
            add_object(w, rng, pick_class(rng, kLongVehicles, weights), t);
            SceneObject& o = w.objects.back();
            const double half = 0.5 * o.model.length_m, v = t.speed_mps;
            tc += half / v;
            if (tc + (half + 3.0) / v > t_go + 3.5) {  // would still block the ego's lane when it arrives
                w.objects.pop_back();
                break;
            }
            o.trajectory.u0_m = -direction * v * tc;
            tc += rng.uniform(0.3, 1.0) * (half + 4.0) / v;
            direction = -direction;
        }
        add_zebra_pedestrians(w, rng, j, t_stop, 4);
    }
    return w;
}

[[nodiscard]] inline World build_jam(std::uint64_t seed, std::size_t frames) {
    Rng rng = scenario_rng(Scenario::Jam, seed);
    World w;
    StreetLayout& lay = w.layout;
    lay.lanes_per_direction = 2, lay.lane_width_m = 3.3;
    w.ego.cruise_mps = rng.uniform(3.5, 5.0);
    w.ego.accel_mps2 = 1.0, w.ego.comfort_decel_mps2 = 1.5;
    w.ego.wait_s = rng.uniform(1.5, 3.5);
    w.ego.lateral_m = -1.5 * lay.lane_width_m;
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    for (double s = s_start + rng.uniform(6.0, 12.0); s < length; s += rng.uniform(12.0, 24.0)) w.ego.stops_m.push_back(s);
    w.road = curved_road(rng, length, w.junctions_m, 150.0, 400.0);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    // The ego's profile runs 6 s past the last frame, so traffic that leads it has somewhere to go.
    const std::vector<EgoState> profile_states = integrate_ego(w.ego, frames + 60, s_start);
    w.ego_states.assign(profile_states.begin(), profile_states.begin() + static_cast<long>(frames));
    add_parked(w, rng, length, 0.5, [](Rng& r) { return r.uniform() < 0.12 ? ObjectClass::Van : ObjectClass::Car; });
    add_sidewalk_pedestrians(w, rng, s_start - 10.0, length, 35.0, 0.35);
    constexpr std::array<double, 4> weights{0.35, 0.2, 0.25, 0.2};
    // Two vehicles ahead in the ego's lane, 4-8 m from the camera, moving off 0.4-1.2 s before it.
    double front = s_start + rng.uniform(4.0, 8.0), lead = rng.uniform(0.4, 1.2);
    for (int k = 0; k < 2; ++k) {
        Trajectory t;
        t.lateral_m = w.ego.lateral_m, t.profile = follow_profile(profile_states, lead, 1.0);
        add_object(w, rng, pick_class(rng, kBigVehicles, weights), t);
        SceneObject& o = w.objects.back();
        o.trajectory.s0_m = front + 0.5 * o.model.length_m;
        front += o.model.length_m + rng.uniform(2.5, 4.0);
        lead += rng.uniform(0.2, 0.6);
    }
    // A column in the next lane from 15 m behind to 45 m ahead, one time shift and gain for the lane
    // (so no two of its vehicles close up), slowly gaining on or falling back from the ego.
    const double lane_lead = rng.uniform(-1.0, 1.5), lane_scale = rng.uniform(0.95, 1.12);
    for (double s = s_start - 15.0 + rng.uniform(0.0, 4.0); s < s_start + 45.0;) {
        Trajectory t;
        t.lateral_m = -0.5 * lay.lane_width_m, t.profile = follow_profile(profile_states, lane_lead, lane_scale);
        add_object(w, rng, pick_class(rng, kBigVehicles, weights), t);
        SceneObject& o = w.objects.back();
        o.trajectory.s0_m = s + 0.5 * o.model.length_m;
        s += o.model.length_m + rng.uniform(2.5, 5.0);
    }
    // Oncoming traffic flows on the far side.
    add_lane(w, rng, s_start + 10.0, length + 12.0 * duration, 0.5 * lay.lane_width_m, -1.0, rng.uniform(6, 10), 30, 80);
    add_lane(w, rng, s_start + 10.0, length + 12.0 * duration, 1.5 * lay.lane_width_m, -1.0, rng.uniform(6, 10), 30, 80);
    return w;
}

[[nodiscard]] inline World build_overtake(std::uint64_t seed, std::size_t frames) {
    Rng rng = scenario_rng(Scenario::Overtake, seed);
    World w;
    StreetLayout& lay = w.layout;
    lay.lanes_per_direction = 2, lay.lane_width_m = 3.2, lay.parking_m = 0.0, lay.setback_m = 3.0;
    // Plain facades (since simulator version 3): with textured ones drawn per building the street
    // gave a tracker enough static corners that the overtakers no longer hurt it (none 1.14 x
    // oracle over the suite's seeds, against the purpose's 1.5 x).
    lay.facades = Material::Render, lay.tree_share = 0.3, lay.sidewalk_gap_scale = 1.6;
    w.ego.cruise_mps = rng.uniform(8.5, 10.5);
    w.ego.lateral_m = -1.5 * lay.lane_width_m;
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    w.road = curved_road(rng, length, w.junctions_m, 200.0, 600.0);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);  // no stops: s = s_start + cruise * t
    add_sidewalk_pedestrians(w, rng, s_start - 10.0, length, 60.0, 0.35);
    // Overtakers in the next lane, one every 2-3 s, 1-2.5 m/s faster (since version 4: slower and
    // closer together than version 3's 1.5-3.5 m/s every 2.5-4 s, so each fills the left of the
    // image for longer and then stays in view ahead); tc is when the centre passes the camera.
    constexpr std::array<ObjectClass, 3> classes{ObjectClass::Bus, ObjectClass::Truck, ObjectClass::Van};
    constexpr std::array<double, 3> weights{0.45, 0.45, 0.1};
    for (double tc = rng.uniform(0.5, 2.0); tc < duration; tc += rng.uniform(2.0, 3.0)) {
        Trajectory t;
        t.lateral_m = -0.5 * lay.lane_width_m, t.speed_mps = w.ego.cruise_mps + rng.uniform(1.0, 2.5);
        t.s0_m = s_start + (w.ego.cruise_mps - t.speed_mps) * tc;
        add_object(w, rng, pick_class(rng, classes, weights), t);
    }
    // The ego follows a truck 10-16 m ahead in its lane that draws away at 0.3-0.8 m/s (since
    // version 4; before, a car 25-40 m ahead): with the overtakers beside it, ORB-SLAM2 untouched
    // was as good as with the movers' points removed (1.02 x); its points now agree with a
    // slower ego (docs/suite.md).
    Trajectory ahead;
    ahead.lateral_m = w.ego.lateral_m;
    ahead.s0_m = s_start + rng.uniform(10.0, 16.0), ahead.speed_mps = w.ego.cruise_mps + rng.uniform(0.3, 0.8);
    add_object(w, rng, ObjectClass::Truck, ahead);
    add_lane(w, rng, s_start + 10.0, length + 16.0 * duration, 0.5 * lay.lane_width_m, -1.0, rng.uniform(12, 16), 30, 90);
    add_lane(w, rng, s_start + 10.0, length + 16.0 * duration, 1.5 * lay.lane_width_m, -1.0, rng.uniform(12, 16), 40, 110);
    return w;
}

[[nodiscard]] inline World build_depot(std::uint64_t seed, std::size_t frames) {
    Rng rng = scenario_rng(Scenario::Depot, seed);
    World w;
    StreetLayout& lay = w.layout;
    lay.lane_width_m = 3.5, lay.parking_m = 2.9, lay.setback_m = 10.0;
    lay.facades = Material::Render, lay.tree_share = 0.0, lay.sidewalk_gap_scale = 1.6;
    w.ego.cruise_mps = 8.5;
    w.ego.lateral_m = -0.5 * lay.lane_width_m + 0.15;
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    const double W = lay.half_width_m(), wc = lay.cross_half_width_m;
    for (double s = s_start + rng.uniform(70.0, 100.0); s < length - 80.0; s += rng.uniform(120.0, 200.0)) w.junctions_m.push_back(s);
    w.road = curved_road(rng, length, w.junctions_m, 120.0, 400.0);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);  // the light is green for the ego
    constexpr std::array<double, 4> parked_weights{0.2, 0.3, 0.3, 0.2};
    add_parked(w, rng, length, 0.9, [&](Rng& r) { return pick_class(r, kBigVehicles, parked_weights); });
    // A tram standing at a stop in the oncoming lane, facing the ego.
    Trajectory tram;
    tram.s0_m = s_start + rng.uniform(45.0, 75.0), tram.lateral_m = 1.6, tram.direction = -1.0;
    if (near_junction(w.junctions_m, tram.s0_m, wc + 14.0)) tram.s0_m += 2.0 * (wc + 14.0);
    add_object(w, rng, ObjectClass::Tram, tram);
    // At each junction a queue of 4-6 cars waiting at the red light in the oncoming lane.
    for (double j : w.junctions_m) {
        double s = j + wc + 3.0;
        const int cars = 4 + static_cast<int>(rng.uniform_index(3));
        for (int c = 0; c < cars; ++c) {
            Trajectory t;
            t.lateral_m = 0.5 * lay.lane_width_m, t.direction = -1.0;
            add_object(w, rng, rng.uniform() < 0.2 ? ObjectClass::Van : ObjectClass::Car, t);
            SceneObject& o = w.objects.back();
            o.trajectory.s0_m = s + 0.5 * o.model.length_m;
            s += o.model.length_m + rng.uniform(1.2, 2.5);
        }
    }
    // What moves is small: pedestrians (on the sidewalks and crossing ahead), cyclists ahead at
    // the ego lane's edge, and one car ahead in the ego's lane.
    add_sidewalk_pedestrians(w, rng, s_start - 10.0, length, 30.0, 0.35);
    for (double s = s_start + 15.0 + rng.uniform(0, 30); s < length; s += rng.uniform(50, 110)) {
        Trajectory t;
        t.s0_m = s, t.lateral_m = -(lay.lane_width_m - 0.45), t.speed_mps = rng.uniform(4, 6.5);
        add_object(w, rng, ObjectClass::Cyclist, t);
    }
    for (double tc = rng.uniform(1.0, 3.0); tc < duration; tc += rng.uniform(3.0, 6.0)) {
        // a pedestrian crossing the road from the right 10-25 m ahead of where the ego is at tc,
        // in the road's middle then, so it has left the ego's lane before the ego gets there
        const std::size_t f = std::min(w.ego_states.size() - 1, static_cast<std::size_t>(tc / 0.1));
        Trajectory t;
        t.kind = Trajectory::Kind::Across, t.s0_m = w.ego_states[f].s_m + rng.uniform(10.0, 25.0);
        t.direction = 1.0, t.speed_mps = rng.uniform(1.2, 1.7);
        t.u0_m = -t.direction * (W + 1.0), t.duration_s = 2.0 * (W + 1.0) / t.speed_mps;
        t.start_s = tc - 0.5 * t.duration_s;
        add_object(w, rng, ObjectClass::Pedestrian, t);
    }
    Trajectory car;
    car.s0_m = s_start + rng.uniform(18.0, 30.0), car.lateral_m = w.ego.lateral_m, car.speed_mps = w.ego.cruise_mps + 1.0;
    add_object(w, rng, ObjectClass::Car, car);
    return w;
}

[[nodiscard]] inline World build_openroad(std::uint64_t seed, std::size_t frames) {
    Rng rng = scenario_rng(Scenario::OpenRoad, seed);
    World w;
    StreetLayout& lay = w.layout;
    lay.lane_width_m = 3.5, lay.parking_m = 0.0, lay.sidewalk_m = 1.5, lay.setback_m = 40.0;
    lay.tree_share = 0.2, lay.sidewalk_gap_scale = 3.0;
    w.ego.cruise_mps = 13.0;
    w.ego.lateral_m = -0.5 * lay.lane_width_m;
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames, 260.0);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    w.road = curved_road(rng, length, w.junctions_m, 800.0, 2000.0);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);
    add_lane(w, rng, s_start + 20.0, length + 18.0 * duration, 0.5 * lay.lane_width_m, -1.0, rng.uniform(14, 18), 60, 150);
    Trajectory ahead;
    ahead.s0_m = s_start + rng.uniform(30.0, 50.0), ahead.lateral_m = w.ego.lateral_m, ahead.speed_mps = w.ego.cruise_mps + 0.5;
    add_object(w, rng, ObjectClass::Car, ahead);
    return w;
}

[[nodiscard]] inline World build_onramp(std::uint64_t seed, std::size_t frames) {
    Rng rng = scenario_rng(Scenario::OnRamp, seed);
    World w;
    StreetLayout& lay = w.layout;
    lay.lane_width_m = 3.6, lay.parking_m = 0.0, lay.sidewalk_m = 1.0, lay.setback_m = 60.0;
    lay.facades = Material::Foliage, lay.tree_share = 0.0, lay.sidewalk_gap_scale = 4.0;
    lay.wall_m = 0.8, lay.wall_material = Material::Kerb;
    w.ego.cruise_mps = 12.0;
    w.ego.lateral_m = -0.5 * lay.lane_width_m;
    w.ego_phase = rng.uniform(0, 6.283);
    const SequenceSpan span = sequence_span(w.ego.cruise_mps, frames, 260.0);
    const double s_start = span.s_start_m, duration = span.duration_s, length = span.length_m;
    // One long curve to the left from 40 m on (radius 100-160 m), ramped over 15 m.
    const double k = 1.0 / rng.uniform(100.0, 160.0);
    std::vector<double> curvature(static_cast<std::size_t>(length) + 1, 0.0);
    for (std::size_t i = 40; i < curvature.size(); ++i) curvature[i] = k * std::min(1.0, static_cast<double>(i - 40) / 15.0);
    w.road = Centreline(curvature);
    w.street = build_street(w.road, lay, w.junctions_m, length, rng);
    w.ego_states = integrate_ego(w.ego, frames, s_start);
    // The highway beside the ramp, behind the left rail, 12-19 m from the ramp's centre: fast
    // traffic both ways sweeping across the view on the curve.
    add_lane(w, rng, s_start - 20.0 * duration, length, 13.0, 1.0, rng.uniform(24, 28), 35, 90, 0.3);
    add_lane(w, rng, s_start + 20.0, length + 28.0 * duration, 17.0, -1.0, rng.uniform(24, 28), 35, 90, 0.3);
    return w;
}

}  // namespace mlpslam::sim::detail
