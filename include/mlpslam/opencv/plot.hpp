#pragma once
/// @file opencv/plot.hpp
/// Trajectory plots drawn with OpenCV alone (no Python): a top view (x right, z forward, the
/// camera-0 frame of a KITTI pose file) per panel, equal scale on both axes, a metre grid, the
/// ground truth in black and each estimate in its own colour, with a legend; and line plots of a
/// value per frame (the position error). What `mlpslam demo` writes. Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/geometry.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mlpslam::opencv {

/// One path of a panel: its legend text, its colour (BGR) and the positions of its poses.
struct TrajectoryCurve {
    std::string label;
    cv::Scalar colour{0, 0, 0};
    std::vector<Eigen::Vector3d> positions;
    int thickness = 2;
};

/// One panel: a title and its curves (drawn in order, the first at the bottom).
struct TrajectoryPanel {
    std::string title;
    std::vector<TrajectoryCurve> curves;
};

/// The positions of camera-to-world poses.
[[nodiscard]] inline std::vector<Eigen::Vector3d> positions_of(std::span<const RigidMotion> poses) {
    std::vector<Eigen::Vector3d> out;
    out.reserve(poses.size());
    for (const auto& p : poses) out.push_back(p.translation);
    return out;
}

/// A colour per estimate, distinguishable on white (BGR; cycles after eight).
[[nodiscard]] inline cv::Scalar plot_colour(std::size_t k) {
    static const cv::Scalar colours[8] = {{200, 120, 30}, {40, 40, 220}, {40, 160, 40},  {170, 60, 170},
                                          {0, 140, 230},  {140, 140, 0}, {90, 90, 90},   {60, 20, 120}};
    return colours[k % 8];
}

namespace detail {
// A grid step of 1, 2 or 5 times a power of ten giving about `lines` lines over `span`.
[[nodiscard]] inline double nice_step(double span, double lines) {
    const double raw = std::max(span / lines, 1e-6);
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * p >= raw) return m * p;
    return 10.0 * p;
}
}  // namespace detail

/// Draws the panels side by side, each `panel_width` x `panel_height` pixels, on white.
/// @throws InvalidArgument for no panel or a panel smaller than 200 x 200.
[[nodiscard]] inline cv::Mat draw_trajectories(std::span<const TrajectoryPanel> panels, int panel_width = 640,
                                               int panel_height = 560) {
    if (panels.empty()) throw InvalidArgument("draw_trajectories: no panel");
    if (panel_width < 200 || panel_height < 200) throw InvalidArgument("draw_trajectories: panels below 200 x 200 pixels");
    cv::Mat out(panel_height, panel_width * static_cast<int>(panels.size()), CV_8UC3, cv::Scalar(255, 255, 255));
    const int left = 56, right = 16, top = 40, bottom = 44;
    for (std::size_t p = 0; p < panels.size(); ++p) {
        const TrajectoryPanel& panel = panels[p];
        const int x0 = static_cast<int>(p) * panel_width;
        double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min, z_min = x_min, z_max = -x_min;
        for (const auto& c : panel.curves)
            for (const auto& v : c.positions)
                if (std::isfinite(v.x()) && std::isfinite(v.z())) {
                    x_min = std::min(x_min, v.x()), x_max = std::max(x_max, v.x());
                    z_min = std::min(z_min, v.z()), z_max = std::max(z_max, v.z());
                }
        if (!(x_min <= x_max)) x_min = -1, x_max = 1, z_min = -1, z_max = 1;
        // equal scale on both axes, at least 2 m across, 5 % margin
        const double w = panel_width - left - right, h = panel_height - top - bottom;
        const double span = std::max({(x_max - x_min) / w, (z_max - z_min) / h, 2.0 / std::min(w, h)}) * 1.1;
        const double cx = 0.5 * (x_min + x_max), cz = 0.5 * (z_min + z_max);
        auto to_px = [&](double x, double z) {
            return cv::Point2d(x0 + left + 0.5 * w + (x - cx) / span, top + 0.5 * h - (z - cz) / span);
        };
        const cv::Scalar grid(225, 225, 225), ink(60, 60, 60);
        const double step = detail::nice_step(std::max(w, h) * span, 8.0);
        char text[64];
        for (double x = std::ceil((cx - 0.5 * w * span) / step) * step; x <= cx + 0.5 * w * span; x += step) {
            const int u = static_cast<int>(std::lround(to_px(x, cz).x));
            cv::line(out, {u, top}, {u, panel_height - bottom}, grid, 1);
            std::snprintf(text, sizeof text, "%g", std::abs(x) < 1e-9 ? 0.0 : x);
            cv::putText(out, text, {u - 10, panel_height - bottom + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
        }
        for (double z = std::ceil((cz - 0.5 * h * span) / step) * step; z <= cz + 0.5 * h * span; z += step) {
            const int v = static_cast<int>(std::lround(to_px(cx, z).y));
            cv::line(out, {x0 + left, v}, {x0 + panel_width - right, v}, grid, 1);
            std::snprintf(text, sizeof text, "%g", std::abs(z) < 1e-9 ? 0.0 : z);
            cv::putText(out, text, {x0 + 6, v + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
        }
        cv::rectangle(out, cv::Point(x0 + left, top), cv::Point(x0 + panel_width - right, panel_height - bottom), ink, 1);
        cv::putText(out, "x (m)", {x0 + panel_width / 2 - 16, panel_height - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
                    cv::LINE_AA);
        cv::putText(out, "z (m)", {x0 + 6, top - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
        cv::putText(out, panel.title, {x0 + left, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        // the curves (fixed-point polylines for sub-pixel accuracy), then the legend
        constexpr int kShift = 4;
        for (const auto& c : panel.curves) {
            std::vector<cv::Point> pts;
            for (const auto& v : c.positions) {
                if (!std::isfinite(v.x()) || !std::isfinite(v.z())) continue;
                const cv::Point2d q = to_px(v.x(), v.z()) * double(1 << kShift);
                pts.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
            }
            if (pts.size() >= 2) cv::polylines(out, pts, false, c.colour, c.thickness, cv::LINE_AA, kShift);
        }
        for (std::size_t k = 0; k < panel.curves.size(); ++k) {
            const int v = top + 16 + 18 * static_cast<int>(k);
            const int u = x0 + panel_width - right - 190;
            cv::line(out, {u, v - 4}, {u + 22, v - 4}, panel.curves[k].colour, 3, cv::LINE_AA);
            cv::putText(out, panel.curves[k].label, {u + 28, v}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                        cv::LINE_AA);
        }
    }
    return out;
}

/// One series of a line plot: its legend text, its colour (BGR) and one value per x = 0, 1, ...
struct SeriesCurve {
    std::string label;
    cv::Scalar colour{0, 0, 0};
    std::vector<double> values;
};

/// One line-plot panel: a title, the y axis's name and its curves.
struct SeriesPanel {
    std::string title;
    std::string y_label;
    std::vector<SeriesCurve> curves;
};

/// Draws the panels side by side, each `panel_width` x `panel_height` pixels, on white: x is the
/// index (frame), y from 0 to the largest finite value, a grid, a legend.
/// @throws InvalidArgument for no panel or a panel smaller than 200 x 150.
[[nodiscard]] inline cv::Mat draw_series(std::span<const SeriesPanel> panels, int panel_width = 640,
                                         int panel_height = 260) {
    if (panels.empty()) throw InvalidArgument("draw_series: no panel");
    if (panel_width < 200 || panel_height < 150) throw InvalidArgument("draw_series: panels below 200 x 150 pixels");
    cv::Mat out(panel_height, panel_width * static_cast<int>(panels.size()), CV_8UC3, cv::Scalar(255, 255, 255));
    const int left = 56, right = 16, top = 34, bottom = 40;
    const cv::Scalar grid(225, 225, 225), ink(60, 60, 60);
    char text[64];
    for (std::size_t p = 0; p < panels.size(); ++p) {
        const SeriesPanel& panel = panels[p];
        const int x0 = static_cast<int>(p) * panel_width;
        std::size_t n = 2;
        double y_max = 0.0;
        for (const auto& c : panel.curves) {
            n = std::max(n, c.values.size());
            for (double v : c.values)
                if (std::isfinite(v)) y_max = std::max(y_max, v);
        }
        if (!(y_max > 0.0)) y_max = 1.0;
        y_max *= 1.05;
        const double w = panel_width - left - right, h = panel_height - top - bottom;
        auto to_px = [&](double x, double y) {
            return cv::Point2d(x0 + left + x / static_cast<double>(n - 1) * w, top + h - y / y_max * h);
        };
        const double x_step = detail::nice_step(static_cast<double>(n - 1), 8.0), y_step = detail::nice_step(y_max, 5.0);
        for (double x = 0; x <= static_cast<double>(n - 1) + 1e-9; x += x_step) {
            const int u = static_cast<int>(std::lround(to_px(x, 0).x));
            cv::line(out, {u, top}, {u, top + static_cast<int>(h)}, grid, 1);
            std::snprintf(text, sizeof text, "%g", x);
            cv::putText(out, text, {u - 8, panel_height - bottom + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
        }
        for (double y = 0; y <= y_max + 1e-12; y += y_step) {
            const int v = static_cast<int>(std::lround(to_px(0, y).y));
            cv::line(out, {x0 + left, v}, {x0 + panel_width - right, v}, grid, 1);
            std::snprintf(text, sizeof text, "%g", y);
            cv::putText(out, text, {x0 + 4, v + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
        }
        cv::rectangle(out, cv::Point(x0 + left, top), cv::Point(x0 + panel_width - right, top + static_cast<int>(h)), ink, 1);
        cv::putText(out, "frame", {x0 + panel_width / 2 - 16, panel_height - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
                    cv::LINE_AA);
        cv::putText(out, panel.title + (panel.y_label.empty() ? "" : " (" + panel.y_label + ")"), {x0 + left, 20},
                    cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        constexpr int kShift = 4;
        for (std::size_t k = 0; k < panel.curves.size(); ++k) {
            const auto& c = panel.curves[k];
            std::vector<cv::Point> pts;
            for (std::size_t i = 0; i < c.values.size(); ++i) {
                if (!std::isfinite(c.values[i])) continue;
                const cv::Point2d q = to_px(static_cast<double>(i), c.values[i]) * double(1 << kShift);
                pts.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
            }
            if (pts.size() >= 2) cv::polylines(out, pts, false, c.colour, 2, cv::LINE_AA, kShift);
            const int v = top + 16 + 18 * static_cast<int>(k), u = x0 + left + 10;
            cv::line(out, {u, v - 4}, {u + 22, v - 4}, c.colour, 3, cv::LINE_AA);
            cv::putText(out, c.label, {u + 28, v}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        }
    }
    return out;
}

}  // namespace mlpslam::opencv
