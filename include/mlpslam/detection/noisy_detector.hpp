#pragma once
/// @file detection/noisy_detector.hpp
/// A seeded stand-in for a 2-D object detector (YOLO in the paper): ground-truth boxes in,
/// detections out, with misses, jittered boxes, class confusion, scores and false positives of
/// road-user classes placed on the ground plane.

#include <mlpslam/camera.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/types.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mlpslam {

/// What the detector stand-in does to each frame's ground-truth boxes.
struct DetectorNoiseConfig {
    double miss_rate = 0.10;            ///< probability that a ground-truth box gives no detection
    /// Standard deviation, pixels, of the detected box centre along each axis (the centre moves;
    /// the edges move with it and with the scale jitter).
    double jitter_px = 5.0;
    double scale_jitter = 0.05;         ///< relative sd of the detected width and of the height, each independent
    /// Expected false positives per frame per ground-truth box of the frame (a Poisson count
    /// with mean false_positive_rate x boxes): 0.05 gives as many false boxes as 5 % of the true
    /// ones. A frame without true boxes gets none.
    double false_positive_rate = 0.05;
    double class_confusion = 0.02;      ///< probability that a detection reports another class of its group
    double true_score_mean = 0.85;      ///< detection score of a true box: N(mean, score_sd) clamped to [0.05, 1]
    double false_score_mean = 0.45;     ///< the same for a false positive
    double score_sd = 0.10;
    /// False positives: depth of the imagined object, metres, uniform in [min, max]; its box
    /// stands on the ground plane (camera DetectorGeometry::camera_height_m above it).
    double false_positive_min_depth_m = 5.0;
    double false_positive_max_depth_m = 50.0;
    float min_side_px = 2.0f;           ///< a clipped detection narrower or lower than this is dropped

    /// @throws InvalidArgument naming the first bad field.
    void validate() const {
        auto require = [](bool ok, const char* what) {
            if (!ok) throw InvalidArgument(std::string("DetectorNoiseConfig: ") + what);
        };
        auto finite = [](double v) { return std::isfinite(v); };
        require(finite(miss_rate) && miss_rate >= 0.0 && miss_rate <= 1.0, "miss_rate must be in [0, 1]");
        require(finite(jitter_px) && jitter_px >= 0.0, "jitter_px must be finite and >= 0");
        require(finite(scale_jitter) && scale_jitter >= 0.0 && scale_jitter < 0.5, "scale_jitter must be in [0, 0.5)");
        require(finite(false_positive_rate) && false_positive_rate >= 0.0 && false_positive_rate <= 10.0,
                "false_positive_rate must be in [0, 10]");
        require(finite(class_confusion) && class_confusion >= 0.0 && class_confusion <= 1.0,
                "class_confusion must be in [0, 1]");
        require(finite(true_score_mean) && true_score_mean >= 0.0 && true_score_mean <= 1.0,
                "true_score_mean must be in [0, 1]");
        require(finite(false_score_mean) && false_score_mean >= 0.0 && false_score_mean <= 1.0,
                "false_score_mean must be in [0, 1]");
        require(finite(score_sd) && score_sd >= 0.0, "score_sd must be finite and >= 0");
        require(finite(false_positive_min_depth_m) && false_positive_min_depth_m > 0.0 &&
                    finite(false_positive_max_depth_m) && false_positive_max_depth_m >= false_positive_min_depth_m,
                "false_positive_min_depth_m must be > 0 and <= false_positive_max_depth_m");
        require(std::isfinite(min_side_px) && min_side_px >= 0.0f, "min_side_px must be finite and >= 0");
    }
};

/// The image and ground plane the detector works in (false positives are placed with it).
struct DetectorGeometry {
    int width_px = 0;
    int height_px = 0;
    double focal_px = 0.0;         ///< fy of the left camera
    double horizon_row_px = 0.0;   ///< row of the horizon of a level camera (cy)
    double camera_height_m = 1.65; ///< camera above the road (KITTI's rig: 1.65 m)

    /// From a camera with a known image size.
    /// @throws InvalidArgument when the camera's image size is unknown.
    [[nodiscard]] static DetectorGeometry from_camera(const StereoCamera& camera, double camera_height_m = 1.65) {
        DetectorGeometry g{camera.width_px, camera.height_px, camera.fy, camera.cy, camera_height_m};
        g.validate();
        return g;
    }
    /// @throws InvalidArgument naming the first bad field.
    void validate() const {
        if (width_px <= 0 || height_px <= 0)
            throw InvalidArgument("DetectorGeometry: width_px and height_px must be > 0 (image size unknown?)");
        if (!(std::isfinite(focal_px) && focal_px > 0.0)) throw InvalidArgument("DetectorGeometry: focal_px must be > 0");
        if (!std::isfinite(horizon_row_px)) throw InvalidArgument("DetectorGeometry: horizon_row_px must be finite");
        if (!(std::isfinite(camera_height_m) && camera_height_m > 0.0))
            throw InvalidArgument("DetectorGeometry: camera_height_m must be > 0");
    }
};

/// One detection, with where it came from (for the Oracle mode's moving flags and for tests).
struct Detection {
    ObjectBox object;               ///< track_id -1: a detector gives no identity
    int truth_index = -1;           ///< index of the ground-truth box in its frame; -1 = false positive
    std::uint8_t truth_moving = 0;  ///< that box's moving flag; 0 for a false positive
};

namespace detail {
/// SplitMix64's finaliser: a 64-bit mix with full avalanche.
[[nodiscard]] constexpr std::uint64_t mix64(std::uint64_t z) noexcept {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
/// A seed for stream (frame, item) of `seed`: the same triple gives the same stream whatever else was drawn.
[[nodiscard]] constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t frame, std::uint64_t item) noexcept {
    return mix64(mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ (frame + 0x632be59bd9b4e019ULL)) ^ (item + 0x85ebca77c2b2ae63ULL));
}
/// Poisson sample (Knuth's product of uniforms; the rates here are small).
[[nodiscard]] inline unsigned poisson(Rng& rng, double mean) noexcept {
    if (mean <= 0.0) return 0;
    const double limit = std::exp(-mean);
    unsigned k = 0;
    for (double p = rng.uniform(); p > limit && k < 1000; p *= rng.uniform()) ++k;
    return k;
}
}  // namespace detail

/// A seeded detector stand-in. Frame t's noise depends only on (seed, t), and each ground-truth
/// box's on (seed, t, its index): calls may come in any order, and a miss does not shift the
/// noise of the other boxes.
class NoisyDetector {
public:
    /// @throws InvalidArgument from the configs' validate().
    NoisyDetector(const DetectorNoiseConfig& noise, const DetectorGeometry& geometry, std::uint64_t seed)
        : noise_(noise), geometry_(geometry), seed_(seed) {
        noise_.validate();
        geometry_.validate();
    }

    /// The detections of frame `frame` from its ground-truth boxes (invalid ones ignored) and
    /// their moving flags (may be empty: all 0). The span is valid until the next call.
    /// @throws InvalidArgument when `truth_moving` is neither empty nor one flag per box.
    std::span<const Detection> detect(std::size_t frame, std::span<const ObjectBox> truth,
                                      std::span<const std::uint8_t> truth_moving = {}) {
        if (!truth_moving.empty() && truth_moving.size() != truth.size())
            throw InvalidArgument("NoisyDetector: " + std::to_string(truth_moving.size()) + " moving flags for " +
                                  std::to_string(truth.size()) + " boxes");
        out_.clear();
        std::size_t true_boxes = 0;
        for (std::size_t i = 0; i < truth.size(); ++i) {
            if (!truth[i].box.is_valid()) continue;
            ++true_boxes;
            Rng rng(detail::stream_seed(seed_, frame, i));
            // every draw happens whether or not the box is missed, so the streams stay aligned
            const bool missed = rng.uniform() < noise_.miss_rate;
            const double dx = rng.normal() * noise_.jitter_px, dy = rng.normal() * noise_.jitter_px;
            const double sw = 1.0 + rng.normal() * noise_.scale_jitter, sh = 1.0 + rng.normal() * noise_.scale_jitter;
            const bool confused = rng.uniform() < noise_.class_confusion;
            const double pick = rng.uniform();
            const double score = rng.normal();
            if (missed) continue;
            const BoundingBox& b = truth[i].box;
            const double cx = 0.5 * (b.x_min + b.x_max) + dx, cy = 0.5 * (b.y_min + b.y_max) + dy;
            const double w = b.width() * std::max(sw, 0.1), h = b.height() * std::max(sh, 0.1);
            ObjectBox o;
            o.object_class = confused ? confused_class(truth[i].object_class, pick) : truth[i].object_class;
            o.score = clamp_score(noise_.true_score_mean + noise_.score_sd * score);
            if (!place(o, cx, cy, w, h)) continue;
            out_.push_back({o, static_cast<int>(i), truth_moving.empty() ? std::uint8_t{0} : truth_moving[i]});
        }
        Rng rng(detail::stream_seed(seed_, frame, ~std::uint64_t{0}));
        const unsigned false_positives = detail::poisson(rng, noise_.false_positive_rate * static_cast<double>(true_boxes));
        for (unsigned k = 0; k < false_positives; ++k) add_false_positive(rng);
        return out_;
    }

    [[nodiscard]] const DetectorNoiseConfig& noise() const noexcept { return noise_; }
    [[nodiscard]] const DetectorGeometry& geometry() const noexcept { return geometry_; }

private:
    // Road users a false positive may be (KITTI's frequencies, roughly): class, weight, height m, width m.
    struct Shape {
        ObjectClass object_class;
        double weight, height_m, width_min_m, width_max_m;  // width: from behind to side-on
    };
    static constexpr std::array<Shape, 5> kShapes{{{ObjectClass::Car, 0.55, 1.5, 1.6, 4.2},
                                                   {ObjectClass::Pedestrian, 0.2, 1.75, 0.5, 0.9},
                                                   {ObjectClass::Cyclist, 0.1, 1.75, 0.6, 1.8},
                                                   {ObjectClass::Van, 0.1, 2.1, 1.9, 5.0},
                                                   {ObjectClass::Truck, 0.05, 3.2, 2.4, 8.0}}};

    // Another class of the same group (vehicles, people), chosen by `pick` in [0, 1).
    static ObjectClass confused_class(ObjectClass c, double pick) noexcept {
        static constexpr std::array<ObjectClass, 5> vehicles{ObjectClass::Car, ObjectClass::Van, ObjectClass::Truck,
                                                             ObjectClass::Bus, ObjectClass::Tram};
        static constexpr std::array<ObjectClass, 3> people{ObjectClass::Pedestrian, ObjectClass::PersonSitting,
                                                           ObjectClass::Cyclist};
        auto other = [&](const auto& group) {
            std::size_t k = static_cast<std::size_t>(pick * static_cast<double>(group.size() - 1));
            if (k >= group.size() - 1) k = group.size() - 2;
            for (std::size_t g = 0, seen = 0; g < group.size(); ++g) {
                if (group[g] == c) continue;
                if (seen++ == k) return group[g];
            }
            return c;
        };
        for (auto v : vehicles)
            if (v == c) return other(vehicles);
        for (auto p : people)
            if (p == c) return other(people);
        return c;  // Misc, Unknown: not confused
    }
    static float clamp_score(double s) noexcept { return static_cast<float>(std::min(1.0, std::max(0.05, s))); }

    // Sets o.box to the box of centre (cx, cy) and size (w, h), clipped; false when too small.
    bool place(ObjectBox& o, double cx, double cy, double w, double h) const noexcept {
        const BoundingBox raw{static_cast<float>(cx - 0.5 * w), static_cast<float>(cy - 0.5 * h),
                              static_cast<float>(cx + 0.5 * w), static_cast<float>(cy + 0.5 * h)};
        o.box = raw.clipped(static_cast<float>(geometry_.width_px), static_cast<float>(geometry_.height_px));
        return o.box.is_valid() && o.box.width() >= noise_.min_side_px && o.box.height() >= noise_.min_side_px;
    }

    void add_false_positive(Rng& rng) {
        double pick = rng.uniform(), total = 0.0;
        const Shape* shape = &kShapes.back();
        for (const auto& s : kShapes) {
            total += s.weight;
            if (pick < total) {
                shape = &s;
                break;
            }
        }
        const double z = rng.uniform(noise_.false_positive_min_depth_m, noise_.false_positive_max_depth_m);
        const double f = geometry_.focal_px;
        const double h = f * shape->height_m / z, w = f * rng.uniform(shape->width_min_m, shape->width_max_m) / z;
        const double bottom = geometry_.horizon_row_px + f * geometry_.camera_height_m / z;  // feet on the road
        const double cx = rng.uniform(0.0, static_cast<double>(geometry_.width_px));
        const double score = rng.normal();
        ObjectBox o;
        o.object_class = shape->object_class;
        o.score = clamp_score(noise_.false_score_mean + noise_.score_sd * score);
        if (place(o, cx, bottom - 0.5 * h, w, h)) out_.push_back({o, -1, 0});
    }

    DetectorNoiseConfig noise_;
    DetectorGeometry geometry_;
    std::uint64_t seed_;
    std::vector<Detection> out_;
};

}  // namespace mlpslam
