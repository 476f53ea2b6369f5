#pragma once
/// @file sim/world.hpp
/// What a simulated sequence is made of before it is rendered (sim::World: the road, the static
/// street, the objects and their motion, the ego's states), the scenario names, and the helpers
/// every scenario builds its traffic with.

#include <mlpslam/error.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/sim/motion.hpp>
#include <mlpslam/sim/street.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam::sim {

/// The scenarios (see docs/simulator.md).
/// The first four are the everyday streets; crossing, jam, overtake and depot are the evidence
/// suite's, each built to test one part of the claim (docs/suite.md); openroad and onramp are
/// streets where near texture is poor and the strongest corners are far or moving (the tracker's
/// robustness, docs/local_map.md).
enum class Scenario : std::uint8_t {
    Parked,    ///< residential street, parked cars the nearest texture, few movers (like KITTI 00)
    Highway,   ///< two lanes each way, many fast movers, overtaking (like KITTI 01)
    Junction,  ///< junctions every 70-95 m with stops, crossing cars, pedestrians and a tram
    Static,    ///< parked cars and standing pedestrians only: no movers
    Crossing,  ///< the ego waits at a stop line while buses, trams and trucks cross 8-13 m ahead
    Jam,       ///< stop-and-go: vans, buses and trucks ahead and alongside move with the ego
    Overtake,  ///< buses and trucks overtake close in the next lane, filling one side of the view, behind a truck
    Depot,     ///< parked buses and trucks, a standing tram and a waiting queue; only small things move
    OpenRoad,  ///< a straight road through open ground, far buildings: little near texture
    OnRamp,    ///< a curve through grass behind guard rails, a tree line far off, a fast highway alongside
};

inline constexpr std::array<std::string_view, 10> kScenarioNames{"parked", "highway",  "junction", "static",  "crossing",
                                                                 "jam",    "overtake", "depot",    "openroad", "onramp"};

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
        case ObjectClass::Truck: l = rng.uniform(7.5, 10.0), wd = 2.5, h = rng.uniform(3.2, 3.8); break;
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


/// Parks vehicles along both kerbs from 3 m to `length_m` (never within 9 m of a junction's cross
/// road): each slot is taken with probability `density` by a vehicle of the class `pick(rng)`
/// draws, 0.8-4 m apart; a free slot skips 4-12 m.
template <class PickClass>
void add_parked(World& w, Rng& rng, double length_m, double density, PickClass pick) {
    const double W = w.layout.half_width_m(), wc = w.layout.cross_half_width_m;
    for (double side : {-1.0, 1.0}) {
        for (double s = 3.0; s < length_m;) {
            if (near_junction(w.junctions_m, s - 5.0, wc + 9.0)) {
                s += 1.0;
                continue;
            }
            if (rng.uniform() > density) {
                s += rng.uniform(4, 12);
                continue;
            }
            Trajectory t;
            t.direction = side < 0 ? 1.0 : -1.0;
            add_object(w, rng, pick(rng), t);
            SceneObject& o = w.objects.back();
            o.trajectory.lateral_m = side * (W - (o.model.width_m > 2.05 ? 0.5 * o.model.width_m + 0.1 : 1.05));
            o.trajectory.s0_m = s + 0.5 * o.model.length_m;
            s += o.model.length_m + rng.uniform(0.8, 4.0);
        }
    }
}

/// Pedestrians on both sidewalks from `s_begin_m` to `length_m`, one every 0.5-1.5 x `gap_m`,
/// each standing with probability `standing` (1: all stand) or walking either way at 1.1-1.6 m/s.
inline void add_sidewalk_pedestrians(World& w, Rng& rng, double s_begin_m, double length_m, double gap_m, double standing) {
    const double W = w.layout.half_width_m();
    for (double side : {-1.0, 1.0})
        for (double s = s_begin_m + rng.uniform(0, gap_m); s < length_m; s += rng.uniform(0.5, 1.5) * gap_m) {
            Trajectory t;
            t.s0_m = s, t.lateral_m = side * (W + w.layout.sidewalk_m * rng.uniform(0.45, 0.8));
            t.direction = rng.uniform() < 0.5 ? 1.0 : -1.0;
            t.speed_mps = standing < 1.0 && rng.uniform() > standing ? rng.uniform(1.1, 1.6) : 0.0;
            add_object(w, rng, ObjectClass::Pedestrian, t);
        }
}

/// Everyday urban traffic from `s_start_m`: an oncoming lane (8.5-12 m/s, 40-120 m apart, on to
/// `far_m`), cars ahead in the ego's lane 1.5 m/s faster than its cruise, cyclists both ways.
inline void add_urban_traffic(World& w, Rng& rng, double s_start_m, double length_m, double far_m) {
    const StreetLayout& lay = w.layout;
    add_lane(w, rng, s_start_m + 10.0, far_m, 0.5 * lay.lane_width_m, -1.0, rng.uniform(8.5, 12), 40, 120);
    add_lane(w, rng, s_start_m + 25.0, length_m, w.ego.lateral_m, 1.0, w.ego.cruise_mps + 1.5, 70, 160);
    for (double side : {-1.0, 1.0})
        for (double s = s_start_m + 15.0 + rng.uniform(0, 60); s < length_m; s += rng.uniform(100, 220)) {
            Trajectory t;
            t.s0_m = s, t.lateral_m = side * (lay.lanes_per_direction * lay.lane_width_m - 0.45);
            t.direction = -side, t.speed_mps = rng.uniform(4, 6.5);
            add_object(w, rng, ObjectClass::Cyclist, t);
        }
}

/// `count` pedestrians on the zebra crossing before junction `j`, alternating directions, done
/// before the ego (standing at the stop line from `t_stop_s` for its wait) pulls away.
inline void add_zebra_pedestrians(World& w, Rng& rng, double j, double t_stop_s, int count) {
    const double W = w.layout.half_width_m(), wc = w.layout.cross_half_width_m;
    for (int p = 0; p < count; ++p) {
        Trajectory t;
        t.kind = Trajectory::Kind::Across, t.s0_m = j - wc - 2.5, t.lateral_m = rng.uniform(-1.0, 1.0);
        t.direction = p % 2 == 0 ? 1.0 : -1.0, t.speed_mps = rng.uniform(1.3, 1.7);
        t.u0_m = -t.direction * (W + 1.0);
        t.duration_s = 2.0 * (W + 1.0) / t.speed_mps;
        t.start_s = t_stop_s + w.ego.wait_s - 0.7 - t.duration_s - rng.uniform(0.0, 2.0);
        add_object(w, rng, ObjectClass::Pedestrian, t);
    }
}

/// Where a sequence runs: the ego starts at arc length `s_start_m` (30 m in, so the street behind
/// it is built), drives for `duration_s`, and the street reaches `tail_m` beyond where a cruise
/// without stops would end (what the camera sees ahead at the last frame).
struct SequenceSpan {
    double s_start_m = 30.0;
    double duration_s = 0;
    double length_m = 0;
};

/// The span of `frames` frames at 10 Hz for an ego cruising at `cruise_mps`.
[[nodiscard]] inline SequenceSpan sequence_span(double cruise_mps, std::size_t frames, double tail_m = 220.0) {
    SequenceSpan s;
    s.duration_s = 0.1 * static_cast<double>(frames);
    s.length_m = s.s_start_m + cruise_mps * s.duration_s + tail_m;
    return s;
}

/// A centre line of `length_m` of straights and arcs (radii in [r_lo, r_hi], 55 % of the stretches
/// curved), ramped over 15 m, straight within 45 m of a junction and over the first 40 m.
[[nodiscard]] inline Centreline curved_road(Rng& rng, double length_m, const std::vector<double>& junctions_m,
                                            double r_lo, double r_hi) {
    std::vector<double> target(static_cast<std::size_t>(length_m) + 1, 0.0), curvature(target.size(), 0.0);
    for (std::size_t i = 0; i < target.size();) {
        const auto n = static_cast<std::size_t>(rng.uniform(40, 150));
        const double r = rng.uniform(r_lo, r_hi);
        const double k = rng.uniform() < 0.45 ? 0.0 : (rng.uniform() < 0.5 ? -1.0 : 1.0) / r;
        for (std::size_t j = i; j < std::min(target.size(), i + n); ++j)
            target[j] = near_junction(junctions_m, static_cast<double>(j), 45.0) || j < 40 ? 0.0 : k;
        i += n;
    }
    double k = 0;
    for (std::size_t i = 0; i < target.size(); ++i) {
        const double step = 1.0 / (90.0 * 15.0);
        k += std::clamp(target[i] - k, -step, step);
        curvature[i] = k;
    }
    return Centreline(curvature);
}

/// The distance profile (Trajectory::profile) of traffic that moves with the ego: the ego's
/// distance from its first position at every frame, taken `lead_s` seconds ahead (positive: the
/// vehicle moves off and stops that much before the ego; clamped at the last state) and scaled by
/// `scale` (above 1: it slowly gains on the ego, below: it falls back).
[[nodiscard]] inline std::shared_ptr<const std::vector<double>> follow_profile(const std::vector<EgoState>& ego,
                                                                               double lead_s, double scale) {
    auto p = std::make_shared<std::vector<double>>();
    if (ego.empty()) return p;
    const double s0 = ego.front().s_m;
    const auto shift = static_cast<long>(std::lround(lead_s / Trajectory::kProfileStepS));
    const auto n = static_cast<long>(ego.size());
    p->reserve(ego.size());
    for (long f = 0; f < n; ++f) {
        const long g = std::clamp(f + shift, 0L, n - 1);
        p->push_back(scale * (ego[static_cast<std::size_t>(g)].s_m - s0));
    }
    return p;
}

}  // namespace detail

}  // namespace mlpslam::sim
