#pragma once
/// @file opencv/image.hpp
/// Images through OpenCV: reading grey images and stereo pairs (with the size checks of
/// io/png_size.hpp), and views of cv::Mat as the core's GrayImageView (part of mlpslam::opencv).

#include <mlpslam/error.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/io/png_size.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>

namespace mlpslam::opencv {

/// A view of an 8-bit single-channel cv::Mat (no copy; the Mat must outlive the view).
/// @throws InvalidArgument for any other type.
[[nodiscard]] inline GrayImageView gray_view(const cv::Mat& image) {
    if (image.empty()) return {};
    if (image.type() != CV_8UC1)
        throw InvalidArgument("gray_view: expected an 8-bit single-channel image, got OpenCV type " +
                              std::to_string(image.type()));
    return {image.ptr<std::uint8_t>(0), image.cols, image.rows, static_cast<std::ptrdiff_t>(image.step[0])};
}

/// A rectified grey stereo pair.
struct StereoImages {
    cv::Mat left;   ///< CV_8UC1
    cv::Mat right;  ///< CV_8UC1, same size as left
};

/// Reads an 8-bit grey image whose sides lie within the limits of limits.hpp.
/// @throws DataError naming the file when it is missing, not decodable, or too small or too large.
[[nodiscard]] inline cv::Mat read_gray_image(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw DataError(path.string(), 0, "missing image (no such file)");
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw DataError(path.string(), 0, "cannot decode image");
    check_image_side_limits(image.cols, image.rows, path.string());
    return image;
}

/// Reads both images of a pair and checks they have the same size, and the size `files` gives
/// when it gives one (> 0).
/// @throws DataError naming the image that is missing, undecodable, or of another size.
[[nodiscard]] inline StereoImages read_stereo_pair(const StereoImageFiles& files) {
    const std::filesystem::path& left = files.left;
    const std::filesystem::path& right = files.right;
    const int width_px = files.width_px, height_px = files.height_px;
    StereoImages p{read_gray_image(left), read_gray_image(right)};
    if (width_px > 0 && height_px > 0 && (p.left.cols != width_px || p.left.rows != height_px))
        throw DataError(left.string(), 0, "image is " + std::to_string(p.left.cols) + "x" + std::to_string(p.left.rows) +
                                              " px but the calibration says " + std::to_string(width_px) + "x" +
                                              std::to_string(height_px));
    if (p.left.size() != p.right.size())
        throw DataError(right.string(), 0, "image is " + std::to_string(p.right.cols) + "x" + std::to_string(p.right.rows) +
                                               " px but the left image " + left.string() + " is " +
                                               std::to_string(p.left.cols) + "x" + std::to_string(p.left.rows));
    return p;
}

}  // namespace mlpslam::opencv
