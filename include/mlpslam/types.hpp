#pragma once
/// @file types.hpp
/// Plain data handed between a frontend and the stages: correspondences, object boxes,
/// per-point labels. All pixel coordinates are in the rectified left image, (0, 0) at the
/// centre of the top-left pixel.

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

namespace mlpslam {

/// True for a usable stereo depth: finite and positive (0, negative, NaN and infinity are not).
/// The one depth test of the library.
[[nodiscard]] constexpr bool is_valid_depth(float z_m) noexcept {
    return z_m > 0.0f && z_m < std::numeric_limits<float>::infinity();
}

/// One feature matched between the previous frame t-1 and the current frame t.
/// @note The paper's notation (Eq. (3)-(5)): p = (u1, v1) with stereo depth z1 in t-1, q = (u2, v2) in t.
struct Correspondence {
    float u1 = 0.0f;       ///< previous-frame pixel column
    float v1 = 0.0f;       ///< previous-frame pixel row
    float depth1_m = 0.0f; ///< stereo depth of the previous point along the optical axis; <= 0 or non-finite = none
    float u2 = 0.0f;       ///< current-frame pixel column
    float v2 = 0.0f;       ///< current-frame pixel row
    int octave = 0;        ///< pyramid level of the current keypoint (ORB-SLAM2's octave)
    /// Column of the current point in the right image; NaN when it has no stereo match.
    float right_u2 = std::numeric_limits<float>::quiet_NaN();

    /// True when depth1_m is a usable depth (is_valid_depth).
    [[nodiscard]] constexpr bool has_depth1() const noexcept { return is_valid_depth(depth1_m); }
    /// True when the current point has a right-image observation.
    [[nodiscard]] constexpr bool has_right_u2() const noexcept { return right_u2 == right_u2; }
};

/// "No identity" of a feature over time (FrameData::point_ids, stages/dynamic_belief.hpp).
inline constexpr std::uint64_t kNoPointId = 0;

/// Detector / tracker object class (KITTI's names, plus Unknown).
enum class ObjectClass : std::uint8_t {
    Car,
    Van,
    Truck,
    Bus,
    Tram,
    Pedestrian,
    PersonSitting,
    Cyclist,
    Misc,
    Unknown,
};

/// True for the classes the paper treats as potentially dynamic (car, van, truck, bus, tram,
/// pedestrian, person sitting, cyclist).
[[nodiscard]] constexpr bool is_potentially_dynamic(ObjectClass c) noexcept {
    return c != ObjectClass::Misc && c != ObjectClass::Unknown;
}

/// KITTI spelling of a class ("Car", "Person_sitting", ...).
[[nodiscard]] constexpr std::string_view to_string(ObjectClass c) noexcept {
    constexpr std::array<std::string_view, 10> names{"Car",     "Van",      "Truck",   "Bus",  "Tram",
                                                     "Pedestrian", "Person_sitting", "Cyclist", "Misc", "Unknown"};
    return names[static_cast<std::size_t>(c)];
}

/// Parses a class name, case-insensitively, in KITTI's spelling or snake_case
/// ("Person_sitting", "person_sitting", "personsitting"); COCO's "person", "bicycle" and "bus"
/// map to Pedestrian, Cyclist and Bus. Returns nullopt for anything else.
[[nodiscard]] constexpr std::optional<ObjectClass> parse_object_class(std::string_view s) noexcept {
    auto lower = [](char ch) { return (ch >= 'A' && ch <= 'Z') ? static_cast<char>(ch - 'A' + 'a') : ch; };
    auto equals = [&](std::string_view a, std::string_view b) {
        std::size_t i = 0, j = 0;
        while (true) {
            while (i < a.size() && (a[i] == '_' || a[i] == ' ')) ++i;
            while (j < b.size() && (b[j] == '_' || b[j] == ' ')) ++j;
            if (i == a.size() || j == b.size()) return i == a.size() && j == b.size();
            if (lower(a[i]) != lower(b[j])) return false;
            ++i;
            ++j;
        }
    };
    constexpr std::array<std::pair<std::string_view, ObjectClass>, 14> table{{
        {"car", ObjectClass::Car},
        {"van", ObjectClass::Van},
        {"truck", ObjectClass::Truck},
        {"bus", ObjectClass::Bus},
        {"tram", ObjectClass::Tram},
        {"pedestrian", ObjectClass::Pedestrian},
        {"person", ObjectClass::Pedestrian},
        {"personsitting", ObjectClass::PersonSitting},
        {"cyclist", ObjectClass::Cyclist},
        {"bicycle", ObjectClass::Cyclist},
        {"misc", ObjectClass::Misc},
        {"dontcare", ObjectClass::Unknown},
        {"unknown", ObjectClass::Unknown},
        {"motorcycle", ObjectClass::Cyclist},
    }};
    for (const auto& [name, cls] : table)
        if (equals(s, name)) return cls;
    return std::nullopt;
}

/// Axis-aligned image rectangle in pixels, [x_min, x_max] x [y_min, y_max] (inclusive).
struct BoundingBox {
    float x_min = 0.0f;
    float y_min = 0.0f;
    float x_max = 0.0f;
    float y_max = 0.0f;

    /// True when all four values are finite and the box has positive width and height.
    [[nodiscard]] bool is_valid() const noexcept {
        return std::isfinite(x_min) && std::isfinite(y_min) && std::isfinite(x_max) && std::isfinite(y_max) &&
               x_max > x_min && y_max > y_min;
    }
    /// True when (u, v) lies inside; false for an invalid box or a non-finite point.
    [[nodiscard]] constexpr bool contains(float u, float v) const noexcept {
        return u >= x_min && u <= x_max && v >= y_min && v <= y_max;
    }
    [[nodiscard]] constexpr float width() const noexcept { return x_max - x_min; }
    [[nodiscard]] constexpr float height() const noexcept { return y_max - y_min; }
    [[nodiscard]] constexpr float area() const noexcept { return width() * height(); }
    /// The box intersected with an image of `width_px` x `height_px` pixels; may become invalid
    /// (empty) when the box lies wholly outside.
    [[nodiscard]] constexpr BoundingBox clipped(float width_px, float height_px) const noexcept {
        auto clamp = [](float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); };
        return {clamp(x_min, 0.0f, width_px - 1.0f), clamp(y_min, 0.0f, height_px - 1.0f),
                clamp(x_max, 0.0f, width_px - 1.0f), clamp(y_max, 0.0f, height_px - 1.0f)};
    }
};

/// One detected (or ground-truth) object in the current left image.
struct ObjectBox {
    ObjectClass object_class = ObjectClass::Unknown;
    int track_id = -1;      ///< tracker identity, -1 when untracked
    float score = 1.0f;     ///< detector confidence in [0, 1]
    BoundingBox box;        ///< rectangle in the current left image
};

/// What the pipeline decided about one correspondence.
enum class PointLabel : std::uint8_t {
    Outside,     ///< not inside any box: static by assumption, used by the coarse pose
    Background,  ///< inside a box but far from the box's depth (DepthFilter): static
    Candidate,   ///< inside a box, not yet decided: goes to the classifier
    Static,      ///< classified static
    Dynamic,     ///< classified dynamic: excluded from the fine pose
};

/// Short lowercase name ("outside", "background", "candidate", "static", "dynamic").
[[nodiscard]] constexpr std::string_view to_string(PointLabel l) noexcept {
    constexpr std::array<std::string_view, 5> names{"outside", "background", "candidate", "static", "dynamic"};
    return names[static_cast<std::size_t>(l)];
}

/// True for the labels whose points the fine pose may use.
[[nodiscard]] constexpr bool is_static(PointLabel l) noexcept {
    return l == PointLabel::Outside || l == PointLabel::Background || l == PointLabel::Static;
}

/// Class index stored in datasets and returned by classifiers.
inline constexpr std::uint8_t kStaticClass = 0;
inline constexpr std::uint8_t kDynamicClass = 1;

}  // namespace mlpslam
