#pragma once
/// @file io/png_size.hpp
/// The size of a PNG image from its header, without decoding it (no image library): what a
/// sequence loader needs to build the camera before any image is read.

#include <mlpslam/error.hpp>
#include <mlpslam/limits.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace mlpslam {

/// Width and height of an image, pixels.
struct ImageSize {
    int width_px = 0;
    int height_px = 0;
};

/// Throws unless both sides of a width x height image lie within limits::kMinImageSidePx and
/// limits::kMaxImageSidePx; `file` names the image in the message.
inline void check_image_side_limits(int width_px, int height_px, const std::string& file) {
    if (width_px < limits::kMinImageSidePx || height_px < limits::kMinImageSidePx || width_px > limits::kMaxImageSidePx ||
        height_px > limits::kMaxImageSidePx)
        throw DataError(file, 0, "image is " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                     " px; each side must be " + std::to_string(limits::kMinImageSidePx) + " to " +
                                     std::to_string(limits::kMaxImageSidePx) +
                                     " px (limits::kMinImageSidePx, kMaxImageSidePx)");
}

/// Reads the size from a PNG file's IHDR chunk (the first 24 bytes) and checks it with
/// check_image_side_limits.
/// @throws DataError naming the file when it is missing, not a PNG, or of a size out of limits.
[[nodiscard]] inline ImageSize read_png_size(const std::filesystem::path& path) {
    const std::string file = path.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(file, 0, "missing image (no such file)");
    std::ifstream in(path, std::ios::binary);
    std::array<unsigned char, 24> h{};
    if (!in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size())))
        throw DataError(file, 0, "cannot decode image (shorter than a PNG header)");
    static constexpr std::array<unsigned char, 8> kSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    for (std::size_t i = 0; i < kSignature.size(); ++i)
        if (h[i] != kSignature[i]) throw DataError(file, 0, "cannot decode image (not a PNG file)");
    if (h[12] != 'I' || h[13] != 'H' || h[14] != 'D' || h[15] != 'R')
        throw DataError(file, 0, "cannot decode image (PNG without an IHDR chunk first)");
    auto be32 = [&](std::size_t at) {
        return (std::uint32_t{h[at]} << 24) | (std::uint32_t{h[at + 1]} << 16) | (std::uint32_t{h[at + 2]} << 8) |
               std::uint32_t{h[at + 3]};
    };
    const std::uint32_t w = be32(16), hh = be32(20);
    const auto clamp = [](std::uint32_t v) { return v > 0x7fffffffu ? 0x7fffffff : static_cast<int>(v); };
    const ImageSize size{clamp(w), clamp(hh)};
    check_image_side_limits(size.width_px, size.height_px, file);
    return size;
}

}  // namespace mlpslam
