#pragma once
/// @file opencv/image.hpp
/// Bridges between OpenCV images and the core's GrayImageView (part of mlpslam::opencv).

#include <mlpslam/error.hpp>
#include <mlpslam/image.hpp>

#include <opencv2/core.hpp>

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

}  // namespace mlpslam::opencv
