#pragma once
/// @file image.hpp
/// A non-owning 8-bit grey image view and bilinear sampling with border clamping.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace mlpslam {

/// Row-major 8-bit single-channel image owned elsewhere (a cv::Mat, a frontend's buffer).
struct GrayImageView {
    const std::uint8_t* data = nullptr;
    int width = 0;
    int height = 0;
    std::ptrdiff_t stride_bytes = 0;  ///< bytes between rows, >= width

    /// True when the view points at a non-empty image.
    [[nodiscard]] bool is_valid() const noexcept {
        return data != nullptr && width > 0 && height > 0 && stride_bytes >= width;
    }
    /// Pixel (x, y), no bounds check.
    [[nodiscard]] std::uint8_t at(int x, int y) const noexcept { return data[y * stride_bytes + x]; }

    /// Bilinear intensity at (u, v); coordinates outside [0, w-1] x [0, h-1] are clamped to the
    /// border (replicate), and `clamped` is set when that happened. Returns 0 for an invalid view
    /// or a non-finite coordinate.
    [[nodiscard]] float bilinear(float u, float v, bool& clamped) const noexcept {
        if (!is_valid() || !std::isfinite(u) || !std::isfinite(v)) {
            clamped = true;
            return 0.0f;
        }
        const float max_u = static_cast<float>(width - 1);
        const float max_v = static_cast<float>(height - 1);
        if (u < 0.0f || u > max_u || v < 0.0f || v > max_v) clamped = true;
        u = u < 0.0f ? 0.0f : (u > max_u ? max_u : u);
        v = v < 0.0f ? 0.0f : (v > max_v ? max_v : v);
        const int x0 = static_cast<int>(u);
        const int y0 = static_cast<int>(v);
        const int x1 = x0 + 1 < width ? x0 + 1 : x0;
        const int y1 = y0 + 1 < height ? y0 + 1 : y0;
        const float ax = u - static_cast<float>(x0);
        const float ay = v - static_cast<float>(y0);
        const float top = (1.0f - ax) * at(x0, y0) + ax * at(x1, y0);
        const float bottom = (1.0f - ax) * at(x0, y1) + ax * at(x1, y1);
        return (1.0f - ay) * top + ay * bottom;
    }
};

/// Where the two images of a stereo pair are, and the size they must have (0 x 0: any size,
/// the two the same). Sequence loaders hand this out; opencv::read_stereo_pair reads it.
struct StereoImageFiles {
    std::filesystem::path left;
    std::filesystem::path right;
    int width_px = 0;
    int height_px = 0;
};

}  // namespace mlpslam
