#pragma once
/// @file opencv/box_plot.hpp
/// Box plots drawn with OpenCV alone, in the style of plot.hpp: one panel per scenario, one box
/// per mode (the median as a thick line, the quartiles as the box, whiskers to the minimum and
/// maximum, every replicate as a dot), a y axis from 0 with a grid (logarithmic when the values
/// span more than a factor of 30, as when one mode lost the track by metres beside runs of
/// centimetres), the mode names under the boxes and a title. What `mlpslam suite report` writes.
/// Part of mlpslam::opencv.

#include <mlpslam/error.hpp>
#include <mlpslam/opencv/plot.hpp>
#include <mlpslam/statistics.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace mlpslam::opencv {

/// One box: its name under the axis, its colour (BGR) and one value per replicate (NaN and
/// infinities are left out).
struct BoxSeries {
    std::string label;
    cv::Scalar colour{0, 0, 0};
    std::vector<double> values;
};

/// How a panel's y axis maps values: `Auto` is logarithmic when the largest value is more than
/// kBoxPlotLogRatio x the smallest positive one, else linear from 0.
enum class AxisScale : std::uint8_t { Auto, Linear, Log };

/// The spread of values above which an `Auto` axis is logarithmic.
inline constexpr double kBoxPlotLogRatio = 30.0;

/// One panel: a title, the y axis's name, its scale and its boxes, left to right.
struct BoxPanel {
    std::string title;
    std::string y_label = "ATE RMSE (m)";
    AxisScale y_scale = AxisScale::Auto;
    std::vector<BoxSeries> boxes;
};

namespace detail {
/// The smallest and largest finite positive values of `panel` (infinity and 0 when there is none).
struct PositiveRange {
    double lo = std::numeric_limits<double>::infinity();
    double hi = 0.0;
};
[[nodiscard]] inline PositiveRange positive_range(const BoxPanel& panel) {
    PositiveRange r;
    for (const BoxSeries& b : panel.boxes)
        for (double v : b.values)
            if (std::isfinite(v) && v > 0.0) r.lo = std::min(r.lo, v), r.hi = std::max(r.hi, v);
    return r;
}
}  // namespace detail

/// True when `panel`'s y axis is drawn logarithmic: `Log`, or `Auto` with the panel's finite
/// positive values spanning more than kBoxPlotLogRatio. Values at or below 0 sit on the bottom
/// of a logarithmic axis.
[[nodiscard]] inline bool box_plot_log_scale(const BoxPanel& panel) {
    if (panel.y_scale != AxisScale::Auto) return panel.y_scale == AxisScale::Log;
    const detail::PositiveRange r = detail::positive_range(panel);
    return r.hi > kBoxPlotLogRatio * r.lo;
}

/// The width box_plot_width gives a panel of `boxes` boxes: 84 px a box plus the margins, at least 360.
[[nodiscard]] inline int box_plot_width(std::size_t boxes) {
    return std::max(360, 72 + 84 * static_cast<int>(std::min<std::size_t>(boxes, 200)));
}

/// Draws the panels side by side, each `panel_width` x `panel_height` pixels, on white.
/// @throws InvalidArgument for no panel or a panel smaller than 200 x 200.
[[nodiscard]] inline cv::Mat draw_box_plots(std::span<const BoxPanel> panels, int panel_width, int panel_height = 420) {
    if (panels.empty()) throw InvalidArgument("draw_box_plots: no panel");
    if (panel_width < 200 || panel_height < 200) throw InvalidArgument("draw_box_plots: panels below 200 x 200 pixels");
    cv::Mat out(panel_height, panel_width * static_cast<int>(panels.size()), CV_8UC3, cv::Scalar(255, 255, 255));
    const int left = 56, right = 16, top = 40, bottom = 44;
    const cv::Scalar grid(225, 225, 225), ink(60, 60, 60), black(0, 0, 0);
    char text[64];
    for (std::size_t p = 0; p < panels.size(); ++p) {
        const BoxPanel& panel = panels[p];
        const int x0 = static_cast<int>(p) * panel_width;
        const detail::PositiveRange range = detail::positive_range(panel);
        double y_max = range.hi > 0.0 ? range.hi : 1.0;
        const bool log_y = box_plot_log_scale(panel);
        const double w = panel_width - left - right, h = panel_height - top - bottom;
        // linear: 0 to 1.15 x the highest value (room for the median's value above the highest
        // whisker); logarithmic: whole decades around the values, the same room above
        const double log_lo = log_y ? std::floor(std::log10(std::isfinite(range.lo) ? range.lo : 0.1 * y_max)) : 0.0;
        const double log_hi = log_y ? std::max(log_lo + 1.0, std::ceil(std::log10(1.6 * y_max))) : 0.0;
        if (!log_y) y_max *= 1.15;
        auto y_px = [&](double y) {
            const double f = log_y ? (y > 0.0 ? (std::clamp(std::log10(y), log_lo, log_hi) - log_lo) / (log_hi - log_lo) : 0.0)
                                   : std::max(y, 0.0) / y_max;
            return static_cast<int>(std::lround(top + h - f * h));
        };
        auto grid_line = [&](double y, bool labelled) {
            const int v = y_px(y);
            cv::line(out, {x0 + left, v}, {x0 + panel_width - right, v}, grid, 1);
            if (!labelled) return;
            std::snprintf(text, sizeof text, "%g", y);
            cv::putText(out, text, {x0 + 4, v + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
        };
        if (log_y) {
            const bool label_all = log_hi - log_lo <= 3.0;  // 1, 2 and 5 in each decade, or the decades alone
            for (double d = log_lo; d <= log_hi + 1e-9; d += 1.0)
                for (double m : {1.0, 2.0, 5.0})
                    if (d + std::log10(m) <= log_hi + 1e-9) grid_line(m * std::pow(10.0, d), m == 1.0 || label_all);
        } else {
            const double step = detail::nice_step(y_max, 6.0);
            for (double y = 0; y <= y_max + 1e-12; y += step) grid_line(y, true);
        }
        cv::rectangle(out, cv::Point(x0 + left, top), cv::Point(x0 + panel_width - right, top + static_cast<int>(h)), ink, 1);
        // the title, shrunk to fit the panel; the y axis's name above its numbers
        int baseline = 0;
        double title_scale = 0.55;
        while (title_scale > 0.3 &&
               cv::getTextSize(panel.title, cv::FONT_HERSHEY_SIMPLEX, title_scale, 1, &baseline).width > panel_width - left - 8)
            title_scale -= 0.05;
        cv::putText(out, panel.title, {x0 + left, 20}, cv::FONT_HERSHEY_SIMPLEX, title_scale, black, 1, cv::LINE_AA);
        cv::putText(out, log_y ? panel.y_label + ", log scale" : panel.y_label, {x0 + 6, top - 8}, cv::FONT_HERSHEY_SIMPLEX,
                    0.4, ink, 1, cv::LINE_AA);
        const std::size_t n = std::max<std::size_t>(panel.boxes.size(), 1);
        const double slot = w / static_cast<double>(n);
        const int half = static_cast<int>(std::clamp(0.3 * slot, 4.0, 30.0));
        for (std::size_t k = 0; k < panel.boxes.size(); ++k) {
            const BoxSeries& b = panel.boxes[k];
            const int cx = static_cast<int>(std::lround(x0 + left + (static_cast<double>(k) + 0.5) * slot));
            // the name under the axis, centred on the box
            const cv::Size size = cv::getTextSize(b.label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
            cv::putText(out, b.label, {cx - size.width / 2, panel_height - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                        black, 1, cv::LINE_AA);
            std::vector<double> v;
            for (double x : b.values)
                if (std::isfinite(x)) v.push_back(x);
            if (v.empty()) {
                cv::putText(out, "no runs", {cx - 24, top + static_cast<int>(h) - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink,
                            1, cv::LINE_AA);
                continue;
            }
            const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
            const double vmin = *lo, vmax = *hi;
            std::vector<double> work = v;
            const double q1 = quantile_in_place(std::span<double>(work), 0.25);
            const double q3 = quantile_in_place(std::span<double>(work), 0.75);
            const double med = median_in_place(std::span<double>(work));
            // whiskers to min and max with caps, the quartile box (light fill), the median
            cv::line(out, {cx, y_px(vmax)}, {cx, y_px(q3)}, b.colour, 1, cv::LINE_AA);
            cv::line(out, {cx, y_px(q1)}, {cx, y_px(vmin)}, b.colour, 1, cv::LINE_AA);
            cv::line(out, {cx - half / 2, y_px(vmax)}, {cx + half / 2, y_px(vmax)}, b.colour, 1, cv::LINE_AA);
            cv::line(out, {cx - half / 2, y_px(vmin)}, {cx + half / 2, y_px(vmin)}, b.colour, 1, cv::LINE_AA);
            const cv::Scalar fill = 0.25 * b.colour + 0.75 * cv::Scalar(255, 255, 255);
            cv::rectangle(out, cv::Point(cx - half, y_px(q3)), cv::Point(cx + half, y_px(q1)), fill, cv::FILLED);
            cv::rectangle(out, cv::Point(cx - half, y_px(q3)), cv::Point(cx + half, y_px(q1)), b.colour, 1);
            cv::line(out, {cx - half, y_px(med)}, {cx + half, y_px(med)}, b.colour, 3);
            // every replicate, spread across the box in a fixed pattern so equal values stay visible
            for (std::size_t i = 0; i < b.values.size(); ++i) {
                if (!std::isfinite(b.values[i])) continue;
                const double spread = b.values.size() > 1 ? static_cast<double>(i) / static_cast<double>(b.values.size() - 1) - 0.5 : 0.0;
                const int u = cx + static_cast<int>(std::lround(spread * 1.2 * half));
                cv::circle(out, {u, y_px(b.values[i])}, 3, black, cv::FILLED, cv::LINE_AA);
            }
            std::snprintf(text, sizeof text, "%.3g", med);
            const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.35, 1, &baseline);
            cv::putText(out, text, {cx - ts.width / 2, std::max(top + 12, y_px(vmax) - 7)}, cv::FONT_HERSHEY_SIMPLEX,
                        0.35, ink, 1, cv::LINE_AA);
        }
    }
    return out;
}

}  // namespace mlpslam::opencv
