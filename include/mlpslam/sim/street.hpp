#pragma once
/// @file sim/street.hpp
/// The static street: road surface with lane markings, zebra crossings and stop lines, kerbs and
/// raised sidewalks, building facades with end walls, trees, poles with signs, and cross roads
/// at junctions, all as primitives bucketed by 20 m of road so the renderer only visits the
/// stretch in view.

#include <mlpslam/random.hpp>
#include <mlpslam/sim/scene.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace mlpslam::sim {

/// Cross-section of the street.
struct StreetLayout {
    int lanes_per_direction = 1;
    double lane_width_m = 3.4;
    double parking_m = 2.2;    ///< parking strip on each side (0: none)
    double sidewalk_m = 3.0;
    double setback_m = 0.5;    ///< mean distance from the sidewalk's outer edge to the facades
    double cross_half_width_m = 4.5;  ///< half width of a cross road's carriageway
    /// Every facade of this material (Material::Render: plain walls, little texture behind the
    /// kerb; Material::Foliage: a tree line); Material::Count: brick, plaster or shop fronts drawn per building.
    Material facades = Material::Count;
    double tree_share = 0.65;    ///< share of the sidewalk's trees and poles that are trees
    double sidewalk_gap_scale = 1.0;  ///< scales the gaps between trees and poles (2: half as many)
    double wall_m = 0.0;         ///< height of a low wall (or guard rail) along the sidewalk's outer edge (0: none)
    Material wall_material = Material::Render;  ///< what that wall is made of (Material::Kerb: a guard rail with posts)
    /// Half width of the carriageway (lanes and parking).
    [[nodiscard]] double half_width_m() const noexcept { return lanes_per_direction * lane_width_m + parking_m; }
};

/// The static world: primitives per 20 m chunk of arc length.
struct StaticWorld {
    static constexpr double kChunkM = 20.0;
    std::vector<std::vector<Primitive>> chunks;

    /// The chunk vector for arc length s (grown on demand).
    std::vector<Primitive>& at(double s) {
        const auto i = static_cast<std::size_t>(std::max(0.0, s) / kChunkM);
        if (chunks.size() <= i) chunks.resize(i + 1);
        return chunks[i];
    }
    /// Number of primitives.
    [[nodiscard]] std::size_t size() const noexcept {
        std::size_t n = 0;
        for (const auto& c : chunks) n += c.size();
        return n;
    }
};

namespace detail {

/// Two ground triangles covering s in [sa, sb], d in [d_lo, d_hi] at height z.
inline void ground_strip(std::vector<Primitive>& out, const Centreline& road, double sa, double sb, double d_lo,
                         double d_hi, double z, Material m, float gain, float bias) {
    const Eigen::Vector3d r0 = road.point(sa, d_lo, z), r1 = road.point(sb, d_lo, z);
    const Eigen::Vector3d l0 = road.point(sa, d_hi, z), l1 = road.point(sb, d_hi, z);
    out.push_back(make_ground_triangle(r0, r1, l1, m, gain, bias));
    out.push_back(make_ground_triangle(r0, l1, l0, m, gain, bias));
}

/// Tile variant of a whole building: the materials with windows keep one variant over the
/// building's pieces (a facade's window rows do not change every 4 m); the others (plain render,
/// tree lines, kerbs) draw one per piece (kAnyVariant).
[[nodiscard]] inline int building_variant(Material m, double tex_offset, double d) noexcept {
    return has_windows(m) ? texture_variant(tex_offset, d, m) : kAnyVariant;
}

/// A vertical wall from ground point p to q, z in [z0, z0 + h], whose front faces `facing`, on
/// tile `variant` (kAnyVariant: drawn from its texture origin), the texture scaled by `tex_scale`.
inline void wall(std::vector<Primitive>& out, Eigen::Vector3d p, Eigen::Vector3d q, double z0, double h,
                 const Eigen::Vector3d& facing, Material m, float tex_u, float gain, float bias, int variant = kAnyVariant,
                 float tex_scale = 1.0f) {
    if ((q - p).dot(Eigen::Vector3d::UnitZ().cross(facing)) < 0) std::swap(p, q);
    p.z() = q.z() = z0;
    out.push_back(make_quad(p, q - p, Eigen::Vector3d(0, 0, h), m, {tex_u, static_cast<float>(z0)}, gain, bias, tex_scale, variant));
}

/// A facade (or kerb face) along the road at lateral offset d from sa to sb, facing the road, in
/// pieces of `step` metres; texture u continuous along the road (u = s on the left side, -s on
/// the right); every piece on tile `variant` (kAnyVariant: each piece draws its own), the texture
/// scaled by `tex_scale`.
inline void facade(StaticWorld& w, const Centreline& road, double sa, double sb, double d, double z0, double h,
                   Material m, float tex_offset, float gain, float bias, int variant = kAnyVariant, float tex_scale = 1.0f,
                   double step = 4.0) {
    for (double s = sa; s < sb - 1e-6; s += step) {
        const double e = std::min(sb, s + step);
        const Eigen::Vector3d pa = road.point(s, d, z0), pb = road.point(e, d, z0);
        const Eigen::Vector3d up(0, 0, h);
        auto& out = w.at(s);
        const float u = d < 0 ? static_cast<float>(-e) + tex_offset : static_cast<float>(s) + tex_offset;
        if (d < 0) out.push_back(make_quad(pb, pa - pb, up, m, {u, static_cast<float>(z0)}, gain, bias, tex_scale, variant));
        else out.push_back(make_quad(pa, pb - pa, up, m, {u, static_cast<float>(z0)}, gain, bias, tex_scale, variant));
    }
}

/// The parts of [s, e] outside every [j - half, j + half].
inline std::vector<std::pair<double, double>> outside_junctions(double s, double e, const std::vector<double>& junctions,
                                                                double half) {
    std::vector<std::pair<double, double>> out{{s, e}};
    for (double j : junctions) {
        std::vector<std::pair<double, double>> next;
        for (const auto& [a, b] : out) {
            if (b <= j - half || a >= j + half) {
                next.push_back({a, b});
                continue;
            }
            if (a < j - half) next.push_back({a, j - half});
            if (b > j + half) next.push_back({j + half, b});
        }
        out = std::move(next);
    }
    return out;
}

}  // namespace detail

/// True when s lies within `margin_m` of a junction's cross road (half width `half_m`).
[[nodiscard]] inline bool near_junction(const std::vector<double>& junctions, double s, double half_m, double margin_m = 0.0) {
    for (double j : junctions)
        if (std::abs(s - j) < half_m + margin_m) return true;
    return false;
}

/// Builds the static street along `road` up to `length_m`, junction cross roads at `junctions`.
[[nodiscard]] inline StaticWorld build_street(const Centreline& road, const StreetLayout& lay,
                                              const std::vector<double>& junctions, double length_m, Rng& rng) {
    using detail::facade;
    using detail::ground_strip;
    StaticWorld w;
    const double W = lay.half_width_m(), sw = lay.sidewalk_m, wc = lay.cross_half_width_m, kerb = 0.12;
    const double wc_total = wc + 3.0;
    const double drive = lay.lanes_per_direction * lay.lane_width_m;
    // Road, kerbs, sidewalks, markings.
    for (double s = 0; s < length_m; s += 4.0) {
        const double e = s + 4.0;
        ground_strip(w.at(s), road, s, e, -W, W, 0.0, Material::Asphalt, 1.0f, 0.0f);
        const bool in_junction = near_junction(junctions, s + 2.0, wc + 2.0);
        // Kerbs and sidewalks stop at a cross road's carriageway, verges at its sidewalks.
        for (const auto& [a, b] : detail::outside_junctions(s, e, junctions, wc))
            for (double side : {-1.0, 1.0}) {
                facade(w, road, a, b, side * W, 0.0, kerb, Material::Kerb, 0.0f, 1.0f, 0.0f);
                if (side < 0) ground_strip(w.at(s), road, a, b, -W - sw, -W, kerb, Material::Paving, 1.0f, 0.0f);
                else ground_strip(w.at(s), road, a, b, W, W + sw, kerb, Material::Paving, 1.0f, 0.0f);
            }
        const double verge = lay.setback_m * 1.8 + 14.0;  // grass from the sidewalk to behind the deepest facade
        for (const auto& [a, b] : detail::outside_junctions(s, e, junctions, wc + 3.0)) {
            ground_strip(w.at(s), road, a, b, -W - sw - verge, -W - sw, kerb, Material::Foliage, 0.8f, 0.0f);
            ground_strip(w.at(s), road, a, b, W + sw, W + sw + verge, kerb, Material::Foliage, 0.8f, 0.0f);
        }
        if (!in_junction) {
            constexpr double kLine = 0.15, kLift = 0.01;
            for (double side : {-1.0, 1.0}) {  // edge lines between lanes and parking (or the shoulder)
                const double d = side * (lay.parking_m > 0 ? drive : W - 0.4);
                ground_strip(w.at(s), road, s, e, d - 0.5 * kLine, d + 0.5 * kLine, kLift, Material::Marking, 1.0f, 0.0f);
                for (int k = 1; k < lay.lanes_per_direction; ++k) {  // dashed lane dividers
                    const double dd = side * k * lay.lane_width_m;
                    ground_strip(w.at(s), road, s, s + 2.5, dd - 0.5 * kLine, dd + 0.5 * kLine, kLift, Material::Marking, 1.0f, 0.0f);
                }
            }
            if (lay.lanes_per_direction == 1) {
                if (static_cast<int>(s / 4.0) % 3 == 0)
                    ground_strip(w.at(s), road, s, s + 3.0, -0.5 * kLine, 0.5 * kLine, kLift, Material::Marking, 1.0f, 0.0f);
            } else {
                ground_strip(w.at(s), road, s, e, -0.5 * kLine, 0.5 * kLine, kLift, Material::Marking, 1.0f, 0.0f);
            }
        }
    }
    // Junctions: cross roads with sidewalks, a zebra crossing and a stop line before each.
    for (double j : junctions) {
        auto& out = w.at(j);
        for (double side : {-1.0, 1.0}) {
            const double d0 = side < 0 ? -W - 60.0 : W, d1 = side < 0 ? -W : W + 60.0;
            ground_strip(out, road, j - wc, j + wc, d0, d1, 0.0, Material::Asphalt, 1.0f, 0.0f);
            for (double u = W + 2.0; u < W + 60.0; u += 9.0) {
                const double a = side * u, b = side * (u + 3.0);
                ground_strip(out, road, j - 0.075, j + 0.075, std::min(a, b), std::max(a, b), 0.01, Material::Marking, 1.0f, 0.0f);
            }
            for (double edge : {-1.0, 1.0}) {  // sidewalks and building walls along the cross road
                const double sa = edge < 0 ? j - wc_total : j + wc, sb = edge < 0 ? j - wc : j + wc_total;
                const double o0 = side < 0 ? -W - 60.0 : W + sw, o1 = side < 0 ? -W - sw : W + 60.0;
                ground_strip(out, road, sa, sb, o0, o1, kerb, Material::Paving, 1.0f, 0.0f);
                const double sk = j + edge * wc;
                detail::wall(out, road.point(sk, side * W), road.point(sk, side * (W + 60.0)), 0.0, kerb,
                             road.point(j, 0) - road.point(sk, 0), Material::Kerb, 0.0f, 1.0f, 0.0f);
                const double sf = j + edge * (wc_total + 0.5);
                const Material drawn = rng.uniform() < 0.5 ? Material::Brick : Material::Plaster;
                const Material m = lay.facades != Material::Count ? lay.facades : drawn;
                detail::wall(out, road.point(sf, side * (W + sw + 1.0)), road.point(sf, side * (W + 60.0)), 0.0,
                             rng.uniform(7, 16), road.point(j, 0) - road.point(sf, 0), m, static_cast<float>(rng.uniform(0, 6.4)),
                             static_cast<float>(rng.uniform(0.7, 1.2)), static_cast<float>(rng.uniform(-20, 20)));
            }
        }
        const double cw = j - wc - 2.5;  // zebra crossing, bars along the road
        for (double d = -W + 0.6; d < W - 0.3; d += 1.0)
            ground_strip(out, road, cw - 1.5, cw + 1.5, d, d + 0.5, 0.01, Material::Marking, 1.0f, 0.0f);
        ground_strip(out, road, cw - 2.1, cw - 1.7, -drive, 0.0, 0.01, Material::Marking, 1.0f, 0.0f);  // stop line
    }
    // Buildings on each side, with end walls so that setbacks and gaps look solid.
    for (double side : {-1.0, 1.0}) {
        double s = 0;
        while (s < length_m) {
            if (near_junction(junctions, s, wc_total, 1.0)) {
                s += 1.0;
                continue;
            }
            double e = std::min(length_m, s + rng.uniform(8, 30));
            for (double j : junctions)
                if (j - wc_total - 1.0 > s && j - wc_total - 1.0 < e) e = j - wc_total - 1.0;
            const int kind = static_cast<int>(rng.uniform_index(5));
            const Material drawn = kind < 2 ? Material::Brick : (kind < 4 ? Material::Plaster : Material::Shopfront);
            const double h = drawn == Material::Shopfront ? rng.uniform(4.5, 6.2) : rng.uniform(6, 18);
            const Material m = lay.facades != Material::Count ? lay.facades : drawn;
            const double d = side * (W + sw + lay.setback_m * rng.uniform(0.2, 1.8));
            const float gain = static_cast<float>(rng.uniform(0.65, 1.25)), bias = static_cast<float>(rng.uniform(-20, 20));
            const float off = static_cast<float>(rng.uniform(0, 6.4));
            // Each building its own tile variant (materials with windows) and window spacing.
            const int variant = detail::building_variant(m, off, d);
            const float scale = texture_scale(off, d, m);
            facade(w, road, s, e, d, 0.0, h, m, off, gain, bias, variant, scale);
            const Eigen::Vector3d along = road.point(s + 1.0, 0) - road.point(s, 0);
            detail::wall(w.at(s), road.point(s, d), road.point(s, d + side * 12.0), 0.0, h, -along.normalized(), m, off, gain, bias,
                         variant, scale);
            const Eigen::Vector3d along_e = road.point(e, 0) - road.point(e - 1.0, 0);
            detail::wall(w.at(e), road.point(e, d), road.point(e, d + side * 12.0), 0.0, h, along_e.normalized(), m, off, gain, bias,
                         variant, scale);
            s = e + (rng.uniform() < 0.2 ? rng.uniform(3, 9) : 0.0);
        }
    }
    // A low wall or guard rail along the sidewalks' outer edges (gaps at the junctions).
    if (lay.wall_m > 0)
        for (double side : {-1.0, 1.0})
            for (const auto& [a, b] : detail::outside_junctions(0.0, length_m, junctions, wc_total + 0.5))
                facade(w, road, a, b, side * (W + sw), kerb, lay.wall_m, lay.wall_material, 0.0f, 0.8f, 0.0f);
    // Trees and lamp poles with signs on the sidewalks.
    for (double side : {-1.0, 1.0}) {
        for (double s = rng.uniform(2, 10); s < length_m; s += lay.sidewalk_gap_scale * rng.uniform(9, 22)) {
            if (near_junction(junctions, s, wc_total, 1.5)) continue;
            const Eigen::Vector3d base = road.point(s, side * (W + 0.6), kerb);
            const Eigen::Vector2f tex(static_cast<float>(rng.uniform(0, 4)), static_cast<float>(rng.uniform(0, 4)));
            auto& out = w.at(s);
            if (rng.uniform() < lay.tree_share) {
                const double trunk = rng.uniform(2.2, 3.0), crown = rng.uniform(2.2, 3.6);
                add_box(out, base + Eigen::Vector3d(-0.17, -0.17, 0), base + Eigen::Vector3d(0.17, 0.17, trunk), Material::Bark, tex, 1.0f, 0.0f);
                add_box(out, base + Eigen::Vector3d(-0.5 * crown, -0.5 * crown, trunk),
                        base + Eigen::Vector3d(0.5 * crown, 0.5 * crown, trunk + crown * rng.uniform(0.9, 1.3)), Material::Foliage, tex,
                        static_cast<float>(rng.uniform(0.8, 1.2)), 0.0f, true);
            } else {
                add_box(out, base + Eigen::Vector3d(-0.07, -0.07, 0), base + Eigen::Vector3d(0.07, 0.07, 6.0), Material::Kerb, tex, 0.8f, -20.0f);
                if (rng.uniform() < 0.6) {
                    const double z = rng.uniform(2.0, 2.6);
                    add_box(out, base + Eigen::Vector3d(-0.35, -0.35, z), base + Eigen::Vector3d(0.35, 0.35, z + 0.7), Material::Cloth,
                            tex, static_cast<float>(rng.uniform(0.6, 1.6)), static_cast<float>(rng.uniform(-40, 40)), true);
                }
            }
        }
    }
    return w;
}

}  // namespace mlpslam::sim
