#pragma once
/// @file sim/raster.hpp
/// Z-buffer rasterisation of textured planar primitives into float radiance, float depth and
/// 16-bit object-id buffers. Each primitive is solved in closed form per pixel ray: with the
/// pixel's ray d = K^-1 (u, v, 1) and the primitive P = o + a e_a + b e_b in camera
/// coordinates, n = e_a x e_b, the hit has depth z = (o . n) / (d . n),
/// a = d . (e_b x o) / (d . n), b = d . (o x e_a) / (d . n) (Cramer's rule). Every inside
/// condition (a, b in range, in front of the near plane) is linear in the pixel column for a
/// given row, so each row's span is found exactly before any pixel is touched: no edge tests
/// and no wasted pixels. Back-face and frustum culling (projected bounds of the near-clipped
/// corners) skip whole primitives.

#include <mlpslam/camera.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/sim/scene.hpp>
#include <mlpslam/sim/texture.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace mlpslam::sim {

/// The buffers of one rendered view.
struct RenderTarget {
    int width = 0, height = 0;
    std::vector<float> radiance;         ///< grey level before the sensor model, row-major
    std::vector<float> depth_m;          ///< z of the nearest surface; +inf for sky
    std::vector<std::uint16_t> object_id;  ///< 0 static world / sky, else track id + 1
    std::vector<std::uint32_t> coverage;   ///< per object id: pixels its primitives cover before the depth test

    /// Sizes the buffers (no allocation when the size is unchanged) and clears them to sky.
    void clear(int w, int h, std::size_t max_object_id) {
        width = w, height = h;
        const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
        radiance.resize(n), depth_m.resize(n), object_id.resize(n);
        coverage.assign(max_object_id + 1, 0);
        std::fill(depth_m.begin(), depth_m.end(), std::numeric_limits<float>::infinity());
        std::fill(object_id.begin(), object_id.end(), std::uint16_t{0});
        for (int y = 0; y < h; ++y) {
            const float sky = 236.0f - 40.0f * static_cast<float>(y) / static_cast<float>(h);
            std::fill_n(radiance.begin() + static_cast<std::ptrdiff_t>(y) * w, w, sky);
        }
    }
};

/// Rasteriser settings.
struct RasterOptions {
    double near_m = 0.3;   ///< near plane
    bool culling = true;   ///< back-face and frustum culling; off = every primitive over every row (the benchmark's baseline)
};

/// Draws primitives into a RenderTarget through one pinhole camera.
class Rasterizer {
public:
    Rasterizer(const StereoCamera& camera, const TextureBank& textures, RasterOptions options = {})
        : camera_(camera), textures_(&textures), options_(options) {}

    /// Draws `p` (given in the frame that `camera_from_frame` maps into the camera) with object id `id`.
    void draw(RenderTarget& target, const Primitive& p, const RigidMotion& camera_from_frame, std::uint16_t id) const noexcept {
        const Eigen::Vector3d od = camera_from_frame.rotation * p.origin + camera_from_frame.translation;
        const Eigen::Vector3d ad = camera_from_frame.rotation * p.edge_a, bd = camera_from_frame.rotation * p.edge_b;
        const Eigen::Vector3d nd = ad.cross(bd);
        const double c = od.dot(nd);
        if (std::abs(c) < 1e-12 * nd.norm()) return;  // edge-on or through the camera centre
        if (options_.culling && c > 0 && !p.two_sided) return;  // back face
        int row0 = 0, row1 = target.height - 1;
        double col0 = 0, col1 = target.width - 1;
        if (options_.culling && !screen_bounds(od, ad, bd, p.triangle, target, row0, row1, col0, col1)) return;
        const double s = c < 0 ? -1.0 : 1.0;
        const Eigen::Vector3d A = bd.cross(od), B = od.cross(ad);
        const double fx = camera_.fx, fy = camera_.fy, cx = camera_.cx, cy = camera_.cy;
        const double eps = 1e-6, inv_near = std::abs(c) / options_.near_m;
        const TextureTile& tile = textures_->tile(p.material, p.variant);
        // footprint^2 in texels^2 ~ (z |d| / fx)^2 * tpm^2 / cos(theta), cos(theta) = |d.n| / (|n| |d|),
        // times the texture's area per area of surface (1 unless the primitive's texture is scaled).
        const double tex_area = std::abs(static_cast<double>(p.tex_a.x()) * p.tex_b.y() - static_cast<double>(p.tex_a.y()) * p.tex_b.x());
        const float k_fp = static_cast<float>(tile.texels_per_m() * tile.texels_per_m() / (fx * fx) * tex_area);
        const float nx = static_cast<float>(nd.x()), ax = static_cast<float>(A.x()), bx = static_cast<float>(B.x());
        const float cf = static_cast<float>(c);
        const float inv_fx = static_cast<float>(1.0 / fx), cxf = static_cast<float>(cx);
        std::uint32_t covered = 0;
        for (int v = row0; v <= row1; ++v) {
            const double y = (v - cy) / fy;
            // Linear forms L . d = L.x * x + (L.y * y + L.z), x = (u - cx) / fx.
            const double n0 = nd.y() * y + nd.z(), a0 = A.y() * y + A.z(), b0 = B.y() * y + B.z();
            double lo = col0, hi = col1;
            bool empty = false;
            // p + q * x >= 0 on x = (u - cx) / fx  ->  bound on u.
            auto constrain = [&](double p0, double q) {
                if (std::abs(q) < 1e-30) {
                    empty |= p0 < 0;
                    return;
                }
                const double u = cx - fx * p0 / q;
                if (q > 0) lo = std::max(lo, u);
                else hi = std::min(hi, u);
            };
            const double gq = s * nd.x(), g0 = s * n0, aq = s * A.x(), a0s = s * a0, bq = s * B.x(), b0s = s * b0;
            constrain(g0 - 1e-12 * nd.norm(), gq);
            constrain(inv_near - g0, -gq);
            constrain(a0s + eps * g0, aq + eps * gq);
            constrain(b0s + eps * g0, bq + eps * gq);
            if (p.triangle) {
                constrain((1 + eps) * g0 - a0s - b0s, (1 + eps) * gq - aq - bq);
            } else {
                constrain((1 + eps) * g0 - a0s, (1 + eps) * gq - aq);
                constrain((1 + eps) * g0 - b0s, (1 + eps) * gq - bq);
            }
            if (empty || lo > hi) continue;
            const int u0 = static_cast<int>(std::ceil(lo)), u1 = static_cast<int>(std::floor(hi));
            if (u0 > u1) continue;
            covered += static_cast<std::uint32_t>(u1 - u0 + 1);
            const float n0f = static_cast<float>(n0), a0f = static_cast<float>(a0), b0f = static_cast<float>(b0);
            const float yy1 = static_cast<float>(y * y + 1.0);
            const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(target.width);
            float* depth = target.depth_m.data() + row;
            float* rad = target.radiance.data() + row;
            std::uint16_t* ids = target.object_id.data() + row;
            for (int u = u0; u <= u1; ++u) {
                const float x = (static_cast<float>(u) - cxf) * inv_fx;
                const float den = nx * x + n0f;
                const float inv = 1.0f / den;
                const float z = cf * inv;
                if (!(z < depth[u])) continue;
                const float a = (ax * x + a0f) * inv, b = (bx * x + b0f) * inv;
                const float tx = p.tex0.x() + a * p.tex_a.x() + b * p.tex_b.x();
                const float ty = p.tex0.y() + a * p.tex_a.y() + b * p.tex_b.y();
                const float fp2 = k_fp * z * z * (x * x + yy1) / std::abs(den);
                depth[u] = z;
                ids[u] = id;
                rad[u] = tile.sample(tx, ty, fp2) * p.gain + p.bias;
            }
        }
        if (id != 0 && id < target.coverage.size()) target.coverage[id] += covered;
    }

private:
    /// Rows and columns of the primitive's near-clipped corners projected and clipped to the
    /// image; false when nothing of it is in front of the near plane and inside the image.
    bool screen_bounds(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool triangle,
                       const RenderTarget& t, int& row0, int& row1, double& col0, double& col1) const noexcept {
        const Eigen::Vector3d ab = o + a + b;
        const Eigen::Vector3d c[4] = {o, o + a, triangle ? Eigen::Vector3d(o + b) : ab, o + b};
        const int n = triangle ? 3 : 4;
        double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
        bool any = false;
        const double near = options_.near_m;
        auto add = [&](const Eigen::Vector3d& q) {
            const double u = camera_.fx * q.x() / q.z() + camera_.cx, v = camera_.fy * q.y() / q.z() + camera_.cy;
            x0 = std::min(x0, u), x1 = std::max(x1, u), y0 = std::min(y0, v), y1 = std::max(y1, v);
            any = true;
        };
        for (int i = 0; i < n; ++i) {
            const Eigen::Vector3d& p = c[i];
            const Eigen::Vector3d& q = c[(i + 1) % n];
            if (p.z() >= near) add(p);
            if ((p.z() < near) != (q.z() < near)) add(p + (q - p) * ((near - p.z()) / (q.z() - p.z())));
        }
        if (!any || x1 < 0 || y1 < 0 || x0 > t.width - 1 || y0 > t.height - 1) return false;
        row0 = std::max(0, static_cast<int>(std::floor(y0)));
        row1 = std::min(t.height - 1, static_cast<int>(std::ceil(y1)));
        col0 = std::max(0.0, std::floor(x0)), col1 = std::min(static_cast<double>(t.width - 1), std::ceil(x1));
        return row0 <= row1;
    }

    StereoCamera camera_;
    const TextureBank* textures_;
    RasterOptions options_;
};

}  // namespace mlpslam::sim
