#pragma once
/// @file opencv/draw.hpp
/// Figures of classified features, as the paper's Figure 1 draws them: static points blue,
/// dynamic yellow, undecided grey, object boxes red when the object truly moves and green
/// otherwise (white when unknown); and PNG output written atomically. Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/types.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace mlpslam::opencv {

/// Point counts of a drawn figure, by colour.
struct FigureCounts {
    std::size_t static_points = 0;
    std::size_t dynamic_points = 0;
    std::size_t undecided_points = 0;
};

/// A BGR copy of `image` (grey or BGR) with the boxes and the labelled current pixels drawn, and
/// a legend line. `box_is_moving` may be empty (boxes white).
[[nodiscard]] inline cv::Mat draw_labelled_points(const cv::Mat& image, std::span<const Correspondence> points,
                                                  std::span<const PointLabel> labels, std::span<const ObjectBox> boxes,
                                                  std::span<const std::uint8_t> box_is_moving = {},
                                                  const std::string& title = {}, FigureCounts* counts = nullptr) {
    cv::Mat out;
    if (image.type() == CV_8UC1)
        cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
    else if (image.type() == CV_8UC3)
        out = image.clone();
    else
        throw InvalidArgument("draw_labelled_points: expected an 8-bit grey or BGR image");
    for (std::size_t b = 0; b < boxes.size(); ++b) {
        if (!boxes[b].box.is_valid()) continue;
        const cv::Scalar colour = box_is_moving.size() == boxes.size()
                                      ? (box_is_moving[b] ? cv::Scalar(40, 40, 230) : cv::Scalar(60, 200, 60))
                                      : cv::Scalar(255, 255, 255);
        const cv::Rect r(cv::Point(static_cast<int>(boxes[b].box.x_min), static_cast<int>(boxes[b].box.y_min)),
                         cv::Point(static_cast<int>(boxes[b].box.x_max), static_cast<int>(boxes[b].box.y_max)));
        cv::rectangle(out, r, colour, 2, cv::LINE_AA);
        const std::string text = std::to_string(boxes[b].track_id) + " " + std::string(to_string(boxes[b].object_class));
        cv::putText(out, text, r.tl() + cv::Point(2, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv::LINE_AA);
    }
    FigureCounts c;
    const std::size_t n = points.size() < labels.size() ? points.size() : labels.size();
    for (std::size_t i = 0; i < n; ++i) {
        cv::Scalar colour;
        if (labels[i] == PointLabel::Dynamic) {
            colour = cv::Scalar(0, 230, 255);
            ++c.dynamic_points;
        } else if (is_static(labels[i])) {
            colour = cv::Scalar(255, 120, 0);
            ++c.static_points;
        } else {
            colour = cv::Scalar(160, 160, 160);
            ++c.undecided_points;
        }
        cv::circle(out, cv::Point2f(points[i].u2, points[i].v2), 3, colour, cv::FILLED, cv::LINE_AA);
    }
    const std::string legend = (title.empty() ? std::string() : title + ": ") + "static " +
                               std::to_string(c.static_points) + " (blue), dynamic " + std::to_string(c.dynamic_points) +
                               " (yellow)";
    cv::putText(out, legend, cv::Point(8, out.rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 2,
                cv::LINE_AA);
    if (counts != nullptr) *counts = c;
    return out;
}

/// Encodes `image` as PNG and writes it atomically (temporary file, then rename).
/// @throws Error when encoding fails; the atomic writer's errors when the file cannot be written.
inline void write_png(const std::filesystem::path& path, const cv::Mat& image) {
    std::vector<unsigned char> png;
    if (image.empty() || !cv::imencode(".png", image, png)) throw Error("PNG encoding failed for " + path.string());
    write_file_atomically(path, [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    });
}

}  // namespace mlpslam::opencv
