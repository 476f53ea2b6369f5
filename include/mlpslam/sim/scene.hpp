#pragma once
/// @file sim/scene.hpp
/// The simulator's geometry: textured planar primitives (triangles and parallelograms), the
/// road's centre line, object models made of boxes, and the helpers that build walls, ground
/// strips and boxes. World frame: x east, y north, z up, ground at z = 0. Object frame (as
/// label::FrameObject): origin at the bottom-face centre, x along the length (forward), y along
/// the width (left), z up.

#include <mlpslam/sim/texture.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mlpslam::sim {

/// A textured planar primitive: the points P = origin + a * edge_a + b * edge_b with a, b >= 0
/// and a + b <= 1 (triangle) or a, b <= 1 (parallelogram). Its front side is the one
/// edge_a x edge_b points to; one-sided primitives are culled from behind. Texture coordinates
/// (metres on the material's tile) are affine in (a, b): tex0 + a * tex_a + b * tex_b, on the
/// tile `variant` of its material.
struct Primitive {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    Eigen::Vector3d edge_a = Eigen::Vector3d::Zero();
    Eigen::Vector3d edge_b = Eigen::Vector3d::Zero();
    Eigen::Vector2f tex0 = Eigen::Vector2f::Zero();
    Eigen::Vector2f tex_a = Eigen::Vector2f::Zero();
    Eigen::Vector2f tex_b = Eigen::Vector2f::Zero();
    float gain = 1.0f;   ///< brightness factor of the instance (and its shading)
    float bias = 0.0f;   ///< brightness offset of the instance
    Material material = Material::Asphalt;
    std::uint8_t variant = 0;  ///< which of the material's tiles (TextureBank::tile)
    bool triangle = false;
    bool two_sided = false;
};

/// Keeps a texture origin within one tile of zero (float precision far from the world origin).
[[nodiscard]] inline Eigen::Vector2f reduce_texture_origin(double x_m, double y_m, Material m) noexcept {
    const double p = tile_metres(m);
    return {static_cast<float>(x_m - p * std::floor(x_m / p)), static_cast<float>(y_m - p * std::floor(y_m / p))};
}

/// Lambert-like shade of a surface with unit normal `n` (world or object frame, z up): sky
/// light from above plus a low sun, so that the faces of a box differ in brightness.
[[nodiscard]] inline float shade_of(const Eigen::Vector3d& n) noexcept {
    const Eigen::Vector3d sun = Eigen::Vector3d(0.45, 0.3, 0.84).normalized();
    return static_cast<float>(0.62 + 0.25 * std::max(0.0, n.dot(sun)) + 0.13 * std::max(0.0, n.z()));
}

/// A primitive's tile variant drawn from its texture origin (texture_variant).
inline constexpr int kAnyVariant = -1;

/// A parallelogram from `origin` along `edge_a` (texture u) and `edge_b` (texture v), texture
/// origin `tex0` in metres, on tile `variant` (kAnyVariant: drawn from that origin); the texture
/// stretched by 1 / `tex_scale` (tex_scale texture metres per metre of surface); gain includes
/// the shade of its normal.
[[nodiscard]] inline Primitive make_quad(const Eigen::Vector3d& origin, const Eigen::Vector3d& edge_a,
                                         const Eigen::Vector3d& edge_b, Material m, Eigen::Vector2f tex0, float gain,
                                         float bias, float tex_scale = 1.0f, int variant = kAnyVariant) {
    Primitive p;
    p.origin = origin, p.edge_a = edge_a, p.edge_b = edge_b;
    p.material = m;
    p.variant = variant == kAnyVariant ? texture_variant(tex0.x(), tex0.y(), m) : static_cast<std::uint8_t>(variant);
    p.tex0 = reduce_texture_origin(tex_scale * tex0.x(), tex_scale * tex0.y(), m);
    p.tex_a = {tex_scale * static_cast<float>(edge_a.norm()), 0.0f};
    p.tex_b = {0.0f, tex_scale * static_cast<float>(edge_b.norm())};
    p.gain = gain * shade_of(edge_a.cross(edge_b).normalized());
    p.bias = bias;
    return p;
}

/// A ground triangle (front side up when p0, p1, p2 run counter-clockwise seen from above),
/// textured by its world x, y, the tile variant drawn from p0.
[[nodiscard]] inline Primitive make_ground_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                    const Eigen::Vector3d& p2, Material m, float gain, float bias) {
    Primitive p;
    p.origin = p0, p.edge_a = p1 - p0, p.edge_b = p2 - p0;
    p.triangle = true;
    p.material = m;
    p.variant = texture_variant(p0.x(), p0.y(), m);
    p.tex0 = reduce_texture_origin(p0.x(), p0.y(), m);
    p.tex_a = {static_cast<float>(p.edge_a.x()), static_cast<float>(p.edge_a.y())};
    p.tex_b = {static_cast<float>(p.edge_b.x()), static_cast<float>(p.edge_b.y())};
    p.gain = gain * shade_of(p.edge_a.cross(p.edge_b).normalized());
    p.bias = bias;
    return p;
}

/// Appends the five visible faces (no bottom unless `bottom`) of the axis-aligned box
/// [lo, hi] (object or world frame), faces pointing outwards, texture offset `tex` per instance.
inline void add_box(std::vector<Primitive>& out, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Material m,
                    Eigen::Vector2f tex, float gain, float bias, bool bottom = false) {
    const Eigen::Vector3d d = hi - lo;
    const Eigen::Vector3d ex(d.x(), 0, 0), ey(0, d.y(), 0), ez(0, 0, d.z());
    const float lx = static_cast<float>(d.x()), ly = static_cast<float>(d.y());
    out.push_back(make_quad({hi.x(), lo.y(), lo.z()}, ey, ez, m, tex, gain, bias));                           // +x
    out.push_back(make_quad({lo.x(), hi.y(), lo.z()}, -ey, ez, m, tex + Eigen::Vector2f(ly + lx, 0), gain, bias));  // -x
    out.push_back(make_quad({hi.x(), hi.y(), lo.z()}, -ex, ez, m, tex + Eigen::Vector2f(ly, 0), gain, bias));      // +y
    out.push_back(make_quad({lo.x(), lo.y(), lo.z()}, ex, ez, m, tex + Eigen::Vector2f(2 * ly + lx, 0), gain, bias));  // -y
    out.push_back(make_quad({lo.x(), lo.y(), hi.z()}, ex, ey, m, tex, gain, bias));                           // top
    if (bottom) out.push_back(make_quad(lo, ey, ex, m, tex, gain, bias));
}

/// An object model: its class and box size (the label box) and its primitives in the object frame,
/// every one inside the box.
struct ObjectModel {
    ObjectClass object_class = ObjectClass::Car;
    double length_m = 4.0, width_m = 1.8, height_m = 1.5;
    std::vector<Primitive> parts;
};

/// Builds the model of a class with the given size: cars and vans as a body and a glass cabin;
/// buses and trams as one box with a window band; trucks as a cab and a cargo box; pedestrians as legs, torso and head; cyclists
/// as a bicycle, a rider and a head. `rng` picks tones and texture offsets.
[[nodiscard]] inline ObjectModel make_object_model(ObjectClass c, double length_m, double width_m, double height_m,
                                                   Rng& rng) {
    ObjectModel o;
    o.object_class = c, o.length_m = length_m, o.width_m = width_m, o.height_m = height_m;
    const double l = 0.5 * length_m, w = 0.5 * width_m, h = height_m;
    const Eigen::Vector2f tex(static_cast<float>(rng.uniform(0, 8)), static_cast<float>(rng.uniform(0, 8)));
    const float gain = static_cast<float>(rng.uniform(0.55, 1.35)), bias = static_cast<float>(rng.uniform(-25, 25));
    switch (c) {
        case ObjectClass::Bus:
        case ObjectClass::Tram:
            add_box(o.parts, {-l, -w, 0.3}, {l, w, h}, Material::Metal, {tex.x(), 0.0f}, gain, bias);
            add_box(o.parts, {-l + 0.4, -w + 0.15, 0.0}, {l - 0.4, w - 0.15, 0.3}, Material::Glass, tex, 0.5f, 0.0f);
            break;
        case ObjectClass::Pedestrian:
        case ObjectClass::PersonSitting:
            add_box(o.parts, {-0.12, -0.2, 0.0}, {0.12, 0.2, 0.48 * h}, Material::Cloth, tex, gain * 0.7f, bias);
            add_box(o.parts, {-0.15, -0.25, 0.48 * h}, {0.15, 0.25, 0.86 * h}, Material::Cloth, tex + Eigen::Vector2f(0.5f, 0.3f),
                    gain, bias + 20.0f);
            add_box(o.parts, {-0.1, -0.09, 0.86 * h}, {0.1, 0.09, h}, Material::Bark, tex, 1.3f, 40.0f);
            break;
        case ObjectClass::Cyclist:
            add_box(o.parts, {-l, -0.05, 0.0}, {l, 0.05, 0.95}, Material::Bark, tex, 0.6f, -10.0f);
            add_box(o.parts, {-0.25, -0.22, 0.95}, {0.2, 0.22, 0.86 * h}, Material::Cloth, tex, gain, bias);
            add_box(o.parts, {-0.1, -0.1, 0.86 * h}, {0.1, 0.1, h}, Material::Bark, tex, 1.3f, 40.0f);
            break;
        case ObjectClass::Truck: {  // a cab (body and windscreen) and a cargo box, 2.2 m of cab
            const double cab = std::min(2.2, 0.4 * length_m);
            add_box(o.parts, {l - cab, -w, 0.3}, {l, w, 0.55 * h}, Material::CarBody, tex, gain, bias);
            add_box(o.parts, {l - cab + 0.2, -0.95 * w, 0.55 * h}, {l, 0.95 * w, 0.8 * h}, Material::Glass, tex, 1.0f, 0.0f);
            add_box(o.parts, {-l, -w, 0.3}, {l - cab - 0.2, w, h}, Material::CarBody, tex + Eigen::Vector2f(3.0f, 1.0f),
                    0.85f * gain, bias + 15.0f);
            add_box(o.parts, {-l + 0.3, -w + 0.2, 0.0}, {l - 0.3, w - 0.2, 0.3}, Material::Glass, tex, 0.35f, 0.0f);
            break;
        }
        default: {  // Car, Van, Misc
            const double body_top = (c == ObjectClass::Car ? 0.55 : 0.6) * h;
            add_box(o.parts, {-l, -w, 0.15}, {l, w, body_top}, Material::CarBody, tex, gain, bias);
            add_box(o.parts, {-l + 0.3, -w + 0.2, 0.0}, {l - 0.3, w - 0.2, 0.15}, Material::Glass, tex, 0.35f, 0.0f);
            const double front = c == ObjectClass::Car ? 0.25 : 0.4;
            add_box(o.parts, {-l + 0.1 * length_m, -0.92 * w, body_top}, {l - front * length_m + 0.1 * length_m, 0.92 * w, h},
                    Material::Glass, tex, 1.0f, 0.0f);
            break;
        }
    }
    return o;
}

/// The road's centre line as samples every `kStep` metres of arc length: position and heading,
/// built from a curvature profile; evaluated by linear interpolation and extrapolated straight.
class Centreline {
public:
    static constexpr double kStep = 1.0;

    Centreline() = default;
    /// From the curvature (1/m) of each step; the line starts at the origin heading east.
    explicit Centreline(const std::vector<double>& curvature) {
        xs_.push_back(0), ys_.push_back(0), headings_.push_back(0);
        for (double k : curvature) {
            const double h0 = headings_.back(), h1 = h0 + k * kStep, hm = 0.5 * (h0 + h1);
            xs_.push_back(xs_.back() + kStep * std::cos(hm));
            ys_.push_back(ys_.back() + kStep * std::sin(hm));
            headings_.push_back(h1);
        }
    }
    /// Arc length covered, metres.
    [[nodiscard]] double length_m() const noexcept { return kStep * static_cast<double>(xs_.size() - 1); }

    /// Point at arc length s and lateral offset d (positive to the left), height z.
    [[nodiscard]] Eigen::Vector3d point(double s, double d, double z = 0.0) const noexcept {
        double x, y, h;
        eval(s, x, y, h);
        return {x - d * std::sin(h), y + d * std::cos(h), z};
    }
    /// Heading (radians from east, counter-clockwise) at arc length s.
    [[nodiscard]] double heading(double s) const noexcept {
        double x, y, h;
        eval(s, x, y, h);
        return h;
    }

private:
    void eval(double s, double& x, double& y, double& h) const noexcept {
        const std::size_t n = xs_.size();
        if (s <= 0 || n < 2) {
            h = headings_.front(), x = xs_.front() + s * std::cos(h), y = ys_.front() + s * std::sin(h);
            return;
        }
        const double f = s / kStep;
        const std::size_t i = static_cast<std::size_t>(f);
        if (i + 1 >= n) {
            const double r = s - length_m();
            h = headings_.back(), x = xs_.back() + r * std::cos(h), y = ys_.back() + r * std::sin(h);
            return;
        }
        const double a = f - static_cast<double>(i);
        x = xs_[i] + a * (xs_[i + 1] - xs_[i]);
        y = ys_[i] + a * (ys_[i + 1] - ys_[i]);
        h = headings_[i] + a * (headings_[i + 1] - headings_[i]);
    }

    std::vector<double> xs_, ys_, headings_;
};

}  // namespace mlpslam::sim
