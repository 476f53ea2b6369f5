#pragma once
/// @file sim/texture.hpp
/// Over 300 lines: one generator per texture family of the street, all sharing one seeded noise core.
/// Procedural texture tiles of the street simulator: kTextureVariants periodic 256 x 256 tiles
/// per material (multi-octave value noise, bricks, paving, windows, random blobs), each with a
/// mip chain so that distant surfaces do not alias, sampled bilinearly between two mip levels.
/// Every primitive shows one variant (texture_variant: a hash of where it lies on the surface, or
/// one per building), so a street does not repeat itself every tile and a place-recognition
/// system is not fooled into closing false loops. Built once per seed; sampling costs a few
/// nanoseconds, so the per-pixel cost of the renderer stays small.

#include <mlpslam/random.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace mlpslam::sim {

/// Surface materials of the simulated street.
enum class Material : std::uint8_t {
    Asphalt, Paving, Marking, Kerb, Brick, Plaster, Shopfront, CarBody, Glass, Foliage, Bark, Cloth, Metal,
    Render,  ///< plain rendered wall: faint noise, no windows (a facade that gives a tracker little)
    Count
};

inline constexpr int kMaterialCount = static_cast<int>(Material::Count);

/// The facade materials whose tiles carry windows (a building of one keeps one tile variant).
[[nodiscard]] constexpr bool has_windows(Material m) noexcept {
    return m == Material::Brick || m == Material::Plaster || m == Material::Shopfront;
}
inline constexpr int kTileBits = 8;
inline constexpr int kTileSize = 1 << kTileBits;  ///< texels per tile side at mip level 0
inline constexpr int kTileLevels = kTileBits - 2;  ///< mip levels 0..5 (256 .. 8 texels)
inline constexpr int kTextureVariants = 8;  ///< tiles per material, drawn from the same recipe with their own seeds

/// Metres covered by one tile of `m` (its period on the surface).
[[nodiscard]] constexpr float tile_metres(Material m) noexcept {
    constexpr std::array<float, kMaterialCount> metres{4.0f, 2.0f, 2.0f, 2.0f, 6.4f, 6.4f, 6.4f,
                                                       4.0f, 2.0f, 2.0f, 1.0f, 1.0f, 6.4f, 6.4f};
    return metres[static_cast<std::size_t>(m)];
}

/// One periodic tile with its mip chain (8-bit texels).
class TextureTile {
public:
    /// From level-0 texels (kTileSize^2, row-major, row = the surface's second coordinate).
    explicit TextureTile(const std::vector<float>& level0, float metres) : texels_per_m_(kTileSize / metres) {
        std::vector<float> cur = level0;
        for (int l = 0; l < kTileLevels; ++l) {
            const int n = kTileSize >> l;
            auto& out = levels_[static_cast<std::size_t>(l)];
            out.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
            for (std::size_t i = 0; i < out.size(); ++i)
                out[i] = static_cast<std::uint8_t>(std::clamp(std::lround(cur[i]), 0L, 255L));
            if (l + 1 == kTileLevels) break;
            const int m = n / 2;
            std::vector<float> next(static_cast<std::size_t>(m) * static_cast<std::size_t>(m));
            for (int y = 0; y < m; ++y)
                for (int x = 0; x < m; ++x) {
                    auto at = [&](int xx, int yy) { return cur[static_cast<std::size_t>(yy * n + xx)]; };
                    next[static_cast<std::size_t>(y * m + x)] =
                        0.25f * (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) + at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1));
                }
            cur = std::move(next);
        }
    }

    /// Texels per metre at level 0.
    [[nodiscard]] float texels_per_m() const noexcept { return texels_per_m_; }

    /// Trilinear sample at surface coordinates (x_m, y_m) in metres (any value: the tile wraps),
    /// for a pixel whose footprint is sqrt(`footprint_sq`) level-0 texels wide (the square is
    /// what the renderer has without a square root).
    [[nodiscard]] float sample(float x_m, float y_m, float footprint_sq) const noexcept {
        // log2 of the footprint from the float's exponent and mantissa (linear in the mantissa:
        // within 0.09 of the true value, smooth enough to blend levels), halved for the square.
        const float r = std::max(footprint_sq, 1e-12f);
        const auto bits = std::bit_cast<std::uint32_t>(r);
        const float lod = 0.5f * (static_cast<float>(static_cast<int>(bits >> 23) - 127) +
                                  static_cast<float>(bits & 0x7fffffu) * (1.0f / 8388608.0f));
        if (lod <= 0.0f) return bilinear(0, x_m * texels_per_m_, y_m * texels_per_m_);
        if (lod >= static_cast<float>(kTileLevels - 1)) {
            const float s = texels_per_m_ / static_cast<float>(1 << (kTileLevels - 1));
            return bilinear(kTileLevels - 1, x_m * s, y_m * s);
        }
        const int l = static_cast<int>(lod);
        const float f = lod - static_cast<float>(l);
        const float s0 = texels_per_m_ / static_cast<float>(1 << l);
        // Blend two levels only in the middle of the transition: a third of the cost of full
        // trilinear filtering, and still no visible band where the level changes.
        if (f < 0.2f) return bilinear(l, x_m * s0, y_m * s0);
        if (f > 0.8f) return bilinear(l + 1, x_m * s0 * 0.5f, y_m * s0 * 0.5f);
        const float w = (f - 0.2f) * (1.0f / 0.6f);
        const float a = bilinear(l, x_m * s0, y_m * s0);
        const float b = bilinear(l + 1, x_m * s0 * 0.5f, y_m * s0 * 0.5f);
        return a + w * (b - a);
    }

private:
    [[nodiscard, gnu::always_inline]] inline float bilinear(int level, float x, float y) const noexcept {
        const int n = kTileSize >> level;
        const int mask = n - 1;
        // Surface coordinates are kept within a few tiles of 0 by the scene (tile-reduced origins),
        // so an offset of 1024 tiles makes them positive and truncation is a floor.
        const float bias = static_cast<float>(1024 * n);
        const float xs = x - 0.5f + bias, ys = y - 0.5f + bias;
        const int xi = static_cast<int>(xs), yi = static_cast<int>(ys);
        const float fx = xs - static_cast<float>(xi), fy = ys - static_cast<float>(yi);
        const std::uint8_t* t = levels_[static_cast<std::size_t>(level)].data();
        const int x0 = xi & mask, x1 = (xi + 1) & mask, y0 = (yi & mask) * n, y1 = ((yi + 1) & mask) * n;
        const float top = static_cast<float>(t[y0 + x0]) + fx * (static_cast<float>(t[y0 + x1]) - static_cast<float>(t[y0 + x0]));
        const float bot = static_cast<float>(t[y1 + x0]) + fx * (static_cast<float>(t[y1 + x1]) - static_cast<float>(t[y1 + x0]));
        return top + fy * (bot - top);
    }

    float texels_per_m_;
    std::array<std::vector<std::uint8_t>, kTileLevels> levels_;
};

namespace detail {

/// Periodic value noise on a `cells` x `cells` lattice over the tile, smoothstep-interpolated, in [-1, 1].
inline void add_value_noise(std::vector<float>& tile, Rng& rng, int cells, float amplitude) {
    std::vector<float> lattice(static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells));
    for (auto& v : lattice) v = static_cast<float>(rng.uniform(-1.0, 1.0));
    const float scale = static_cast<float>(cells) / kTileSize;
    // The lattice columns and smoothstep weights of every texel column, computed once per tile.
    std::array<int, kTileSize> c0{}, c1{};
    std::array<float, kTileSize> wx{};
    auto axis = [&](int x, int& i0, int& i1, float& w) {
        const float f = static_cast<float>(x) * scale;
        const int i = static_cast<int>(f);
        const float a = f - static_cast<float>(i);
        i0 = i % cells, i1 = (i + 1) % cells, w = a * a * (3 - 2 * a);
    };
    for (int x = 0; x < kTileSize; ++x) axis(x, c0[static_cast<std::size_t>(x)], c1[static_cast<std::size_t>(x)], wx[static_cast<std::size_t>(x)]);
    for (int y = 0; y < kTileSize; ++y) {
        int r0 = 0, r1 = 0;
        float ay = 0;
        axis(y, r0, r1, ay);
        const float* top_row = lattice.data() + static_cast<std::size_t>(r0 * cells);
        const float* bot_row = lattice.data() + static_cast<std::size_t>(r1 * cells);
        float* out = tile.data() + static_cast<std::size_t>(y * kTileSize);
        for (std::size_t x = 0; x < static_cast<std::size_t>(kTileSize); ++x) {
            const auto i0 = static_cast<std::size_t>(c0[x]), i1 = static_cast<std::size_t>(c1[x]);
            const float top = top_row[i0] + wx[x] * (top_row[i1] - top_row[i0]);
            const float bot = bot_row[i0] + wx[x] * (bot_row[i1] - bot_row[i0]);
            out[x] += amplitude * (top + ay * (bot - top));
        }
    }
}

/// Octaves of value noise from `first_cells` up to the texel scale, amplitude falling by `gain` per octave.
inline void add_octaves(std::vector<float>& tile, Rng& rng, int first_cells, float amplitude, float gain) {
    for (int cells = first_cells; cells <= kTileSize; cells *= 2, amplitude *= gain) add_value_noise(tile, rng, cells, amplitude);
}

/// Sets the periodic rectangle [x0, x0 + w) x [y0, y0 + h) (texels, wrapping) to `value`.
inline void fill_rect(std::vector<float>& tile, int x0, int y0, int w, int h, float value, bool add = false) {
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x) {
            float& t = tile[static_cast<std::size_t>(((y + kTileSize) % kTileSize) * kTileSize + (x + kTileSize) % kTileSize)];
            t = add ? t + value : value;
        }
}

/// Adds `count` soft-edged discs of random radius in [r0, r1] texels and tone in [-amp, amp].
inline void add_blobs(std::vector<float>& tile, Rng& rng, int count, float r0, float r1, float amp) {
    for (int i = 0; i < count; ++i) {
        const float cx = static_cast<float>(rng.uniform(0, kTileSize)), cy = static_cast<float>(rng.uniform(0, kTileSize));
        const float r = static_cast<float>(rng.uniform(r0, r1)), tone = static_cast<float>(rng.uniform(-amp, amp));
        const int ri = static_cast<int>(r) + 2;
        for (int dy = -ri; dy <= ri; ++dy)
            for (int dx = -ri; dx <= ri; ++dx) {
                const float d = std::sqrt(static_cast<float>(dx * dx + dy * dy));
                const float w = std::clamp(r + 0.5f - d, 0.0f, 1.0f);
                if (w <= 0) continue;
                const int x = (static_cast<int>(cx) + dx + kTileSize) % kTileSize, y = (static_cast<int>(cy) + dy + kTileSize) % kTileSize;
                tile[static_cast<std::size_t>(y * kTileSize + x)] += w * tone;
            }
    }
}

/// Reflections in a glass rectangle: a few light diagonal streaks.
inline void add_glass_streaks(std::vector<float>& tile, Rng& rng, int x0, int y0, int w, int h) {
    const int streaks = 1 + static_cast<int>(rng.uniform_index(3));
    for (int s = 0; s < streaks; ++s) {
        const float pos = static_cast<float>(rng.uniform(0, w)), width = static_cast<float>(rng.uniform(2, 7));
        const float tone = static_cast<float>(rng.uniform(30, 90));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (std::abs(static_cast<float>(x) - pos - 0.5f * static_cast<float>(y)) < width)
                    tile[static_cast<std::size_t>(((y0 + y) % kTileSize) * kTileSize + (x0 + x) % kTileSize)] += tone;
    }
}

/// Windows on a facade tile: `columns` x `rows` per tile, each w x h texels with a light frame.
inline void add_windows(std::vector<float>& tile, Rng& rng, int columns, int rows, int w, int h, int sill_y, bool cross) {
    const int cw = kTileSize / columns, rh = kTileSize / rows;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < columns; ++c) {
            const int x0 = c * cw + (cw - w) / 2, y0 = r * rh + sill_y;
            fill_rect(tile, x0 - 3, y0 - 3, w + 6, h + 6, 225.0f);
            const float glass = static_cast<float>(rng.uniform(25, 80));
            fill_rect(tile, x0, y0, w, h, glass);
            add_glass_streaks(tile, rng, x0, y0, w, h);
            if (cross) {
                fill_rect(tile, x0 + w / 2 - 1, y0, 3, h, 210.0f);
                fill_rect(tile, x0, y0 + (2 * h) / 3, w, 3, 210.0f);
            }
            fill_rect(tile, x0 - 5, y0 - 7, w + 10, 4, 240.0f);  // sill
        }
}

/// Windows of one variant of a facade tile, their layout drawn: 2-4 columns per tile, width 30-55 %
/// of a column, height in [h_lo, h_hi] and sill row in [sill_lo, sill_hi] texels, with a cross bar in
/// `cross_share` of the variants. Buildings of one material then differ in more than their grain.
inline void add_drawn_windows(std::vector<float>& tile, Rng& rng, int rows, int sill_lo, int sill_hi, int h_lo, int h_hi,
                              double cross_share) {
    const int columns = 2 + static_cast<int>(rng.uniform_index(3));
    const int w = static_cast<int>(static_cast<double>(kTileSize / columns) * rng.uniform(0.3, 0.55));
    const int h = static_cast<int>(rng.uniform(h_lo, h_hi + 1)), sill = static_cast<int>(rng.uniform(sill_lo, sill_hi + 1));
    add_windows(tile, rng, columns, rows, w, h, sill, rng.uniform() < cross_share);
}

}  // namespace detail

/// A hash of where a surface's texture starts: its origin (u_m, v_m) metres before reduction to
/// one tile, quantised to 1/64 m, and its material. Pieces of one surface laid along a street
/// hash independently, and the same piece always hashes the same.
[[nodiscard]] inline std::uint64_t texture_hash(double u_m, double v_m, Material m) noexcept {
    auto q = [](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::llround(x * 64.0))); };
    std::uint64_t h = q(u_m) * 0x9E3779B97F4A7C15ULL ^ (q(v_m) + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
    h ^= static_cast<std::uint64_t>(m) * 0x165667B19E3779F9ULL;
    h ^= h >> 29, h *= 0xBF58476D1CE4E5B9ULL, h ^= h >> 32;
    return h;
}

/// The tile variant (0 .. kTextureVariants - 1) a surface with that texture origin shows.
[[nodiscard]] inline std::uint8_t texture_variant(double u_m, double v_m, Material m) noexcept {
    return static_cast<std::uint8_t>(texture_hash(u_m, v_m, m) % kTextureVariants);
}

/// A texture scale in [0.8, 1.25] for a surface with that texture origin (a building's windows
/// 0.8-1.25 times the tile's spacing), independent of its variant.
[[nodiscard]] inline float texture_scale(double u_m, double v_m, Material m) noexcept {
    const auto bits = (texture_hash(u_m, v_m, m) >> 40) & 0xFFFFu;
    return 0.8f + 0.45f * static_cast<float>(bits) * (1.0f / 65535.0f);
}

/// The tiles of every material, kTextureVariants each, built from `seed`.
class TextureBank {
public:
    explicit TextureBank(std::uint64_t seed) {
        using namespace detail;
        tiles_.reserve(static_cast<std::size_t>(kMaterialCount) * kTextureVariants);
        for (int k = 0; k < kMaterialCount * kTextureVariants; ++k) {
            const int m = k / kTextureVariants, variant = k % kTextureVariants;
            Rng rng(seed * 1315423911ULL + static_cast<std::uint64_t>(m) * 2654435761ULL + 17 +
                    static_cast<std::uint64_t>(variant) * 0x9E3779B97F4A7C15ULL);
            std::vector<float> t(static_cast<std::size_t>(kTileSize) * kTileSize, 0.0f);
            switch (static_cast<Material>(m)) {
                case Material::Asphalt:
                    std::fill(t.begin(), t.end(), 92.0f);
                    add_octaves(t, rng, 4, 10.0f, 1.25f);
                    add_blobs(t, rng, 900, 0.6f, 2.2f, 45.0f);
                    break;
                case Material::Paving: {
                    std::fill(t.begin(), t.end(), 150.0f);
                    for (int by = 0; by < 4; ++by)
                        for (int bx = 0; bx < 4; ++bx)
                            fill_rect(t, bx * 64 + (by % 2) * 32, by * 64, 64, 64, static_cast<float>(rng.uniform(-22, 22)), true);
                    for (int k = 0; k < 4; ++k) {
                        fill_rect(t, 0, k * 64, kTileSize, 3, -60.0f, true);
                        for (int j = 0; j < 4; ++j) fill_rect(t, j * 64 + (k % 2) * 32, k * 64, 3, 64, -60.0f, true);
                    }
                    add_octaves(t, rng, 8, 6.0f, 1.2f);
                    add_blobs(t, rng, 150, 1.0f, 4.0f, 30.0f);
                    break;
                }
                case Material::Marking:
                    std::fill(t.begin(), t.end(), 205.0f);
                    add_octaves(t, rng, 8, 6.0f, 1.0f);
                    add_blobs(t, rng, 60, 2.0f, 9.0f, 40.0f);
                    break;
                case Material::Kerb:
                    std::fill(t.begin(), t.end(), 165.0f);
                    for (int k = 0; k < 2; ++k) fill_rect(t, k * 128, 0, 3, kTileSize, -70.0f, true);
                    add_octaves(t, rng, 8, 9.0f, 1.1f);
                    add_blobs(t, rng, 120, 1.0f, 3.0f, 35.0f);
                    break;
                case Material::Brick:
                    std::fill(t.begin(), t.end(), 120.0f);
                    for (int row = 0; row < kTileSize / 4; ++row)
                        for (int b = 0; b < kTileSize / 10 + 1; ++b) {
                            fill_rect(t, b * 10 + (row % 2) * 5, row * 4, 9, 3, static_cast<float>(rng.uniform(-25, 25)), true);
                        }
                    add_octaves(t, rng, 4, 12.0f, 0.9f);
                    add_drawn_windows(t, rng, 2, 12, 36, 50, 80, 0.4);
                    break;
                case Material::Plaster:
                    std::fill(t.begin(), t.end(), 175.0f);
                    add_octaves(t, rng, 4, 14.0f, 0.8f);
                    add_blobs(t, rng, 40, 3.0f, 12.0f, 25.0f);
                    add_drawn_windows(t, rng, 2, 12, 36, 50, 80, 0.7);
                    break;
                case Material::Shopfront:
                    std::fill(t.begin(), t.end(), 140.0f);
                    add_octaves(t, rng, 4, 12.0f, 0.9f);
                    fill_rect(t, 10, 6, 236, 78, 55.0f);  // display window, lower 2 m
                    add_glass_streaks(t, rng, 10, 6, 236, 78);
                    for (int k = 0; k < 5; ++k)  // sign lettering blocks
                        fill_rect(t, 20 + k * 44, 92, 30, 14, static_cast<float>(rng.uniform(20, 250)));
                    add_drawn_windows(t, rng, 1, 140, 140, 44, 70, 0.7);
                    break;
                case Material::CarBody:
                    std::fill(t.begin(), t.end(), 150.0f);
                    add_octaves(t, rng, 4, 10.0f, 1.0f);
                    add_blobs(t, rng, 140, 2.0f, 12.0f, 55.0f);
                    for (int k = 0; k < 4; ++k) fill_rect(t, k * 64, 0, 2, kTileSize, -50.0f, true);  // panel seams
                    break;
                case Material::Glass:
                    std::fill(t.begin(), t.end(), 45.0f);
                    add_octaves(t, rng, 4, 8.0f, 1.0f);
                    for (int k = 0; k < 6; ++k) add_glass_streaks(t, rng, k * 43, 0, 40, kTileSize);
                    break;
                case Material::Foliage:
                    std::fill(t.begin(), t.end(), 85.0f);
                    add_octaves(t, rng, 4, 15.0f, 0.9f);
                    add_blobs(t, rng, 1400, 1.0f, 4.5f, 60.0f);
                    break;
                case Material::Bark:
                    std::fill(t.begin(), t.end(), 90.0f);
                    for (int x = 0; x < kTileSize; x += 6) fill_rect(t, x, 0, 2, kTileSize, static_cast<float>(rng.uniform(-35, 35)), true);
                    add_octaves(t, rng, 8, 10.0f, 1.0f);
                    add_blobs(t, rng, 80, 2.0f, 6.0f, 40.0f);
                    break;
                case Material::Cloth:
                    std::fill(t.begin(), t.end(), 110.0f);
                    for (int y = 0; y < kTileSize; y += 32) fill_rect(t, 0, y, kTileSize, 12, static_cast<float>(rng.uniform(-60, 60)), true);
                    add_octaves(t, rng, 8, 12.0f, 1.0f);
                    add_blobs(t, rng, 60, 4.0f, 16.0f, 60.0f);
                    break;
                case Material::Metal:
                    std::fill(t.begin(), t.end(), 185.0f);
                    add_octaves(t, rng, 4, 8.0f, 1.0f);
                    fill_rect(t, 0, 44, kTileSize, 60, 50.0f);  // window band 1.1 - 2.6 m
                    add_glass_streaks(t, rng, 0, 44, kTileSize, 60);
                    for (int k = 0; k < 4; ++k) fill_rect(t, k * 60, 44, 5, 60, 200.0f);  // window pillars
                    add_blobs(t, rng, 50, 3.0f, 14.0f, 60.0f);
                    fill_rect(t, 0, 12, kTileSize, 4, 60.0f);  // trim line
                    break;
                case Material::Render:
                    std::fill(t.begin(), t.end(), 170.0f);
                    add_octaves(t, rng, 2, 6.0f, 0.6f);
                    add_blobs(t, rng, 12, 10.0f, 30.0f, 6.0f);
                    break;
                case Material::Count: break;
            }
            tiles_.emplace_back(t, tile_metres(static_cast<Material>(m)));
        }
    }

    /// Variant `variant` (taken modulo kTextureVariants) of material `m`'s tile.
    [[nodiscard]] const TextureTile& tile(Material m, std::uint8_t variant = 0) const noexcept {
        return tiles_[static_cast<std::size_t>(m) * kTextureVariants + variant % kTextureVariants];
    }

private:
    std::vector<TextureTile> tiles_;
};

}  // namespace mlpslam::sim
