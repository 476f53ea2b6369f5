#pragma once
/// @file features.hpp
/// Per-point error features and the structure-of-arrays batch every classifier reads.

#include <mlpslam/aligned.hpp>
#include <mlpslam/error.hpp>

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace mlpslam {

/// Row of each error in a feature batch: the paper's v = (e_I, e_D, e_Re).
/// @note The CSV stores them in another order (e_I, e_Re, e_D); readers map by name.
inline constexpr std::size_t kIntensityFeature = 0;
inline constexpr std::size_t kEpipolarFeature = 1;
inline constexpr std::size_t kReprojectionFeature = 2;
/// Number of error features per point.
inline constexpr std::size_t kErrorFeatureCount = 3;

/// Validity flags of one point's error features (bitwise or).
enum ErrorFlag : std::uint8_t {
    kErrorFlagNone = 0,
    kNoDepth = 1 << 0,            ///< depth missing or invalid: e_Re is 0 and means nothing
    kBehindCamera = 1 << 1,       ///< the moved point is not in front of the camera: e_Re is the cap
    kEpipolarUndefined = 1 << 2,  ///< translation near zero or degenerate line: e_D is 0
    kIntensityAtBorder = 1 << 3,  ///< an intensity sample was clamped at the image border
    kInvalidInput = 1 << 4,       ///< a pixel coordinate is not finite: every error is 0
};

/// The three geometric errors of one correspondence.
struct ErrorFeature {
    float intensity = 0.0f;         ///< e_I, squared grey-level difference (0..65025)
    float epipolar_px = 0.0f;       ///< e_D, distance of q to the epipolar line of p, pixels
    float reprojection_px2 = 0.0f;  ///< e_Re, squared reprojection error, pixels^2
    std::uint8_t flags = kErrorFlagNone;  ///< ErrorFlag bits
};

/// Non-owning view of `dims` x `count` floats, feature-major: feature d of point i is
/// data[d * stride + i], so the points of one feature are contiguous (points in SIMD lanes).
struct FeatureView {
    const float* data = nullptr;
    std::size_t dims = 0;
    std::size_t count = 0;
    std::size_t stride = 0;  ///< floats between consecutive feature rows, >= count

    /// The `count` values of feature `d`.
    [[nodiscard]] std::span<const float> row(std::size_t d) const noexcept {
        assert(d < dims);
        return {data + d * stride, count};
    }
    /// Feature `d` of point `i`.
    [[nodiscard]] float operator()(std::size_t d, std::size_t i) const noexcept { return data[d * stride + i]; }
};

/// Owning, 64-byte aligned feature-major batch; rows are padded to a multiple of 16 floats so
/// that every row starts aligned. Resizing reuses capacity: no allocation once warmed up.
class FeatureBatch {
public:
    /// Row padding in floats (one AVX-512 register).
    static constexpr std::size_t kRowAlignment = 16;

    FeatureBatch() = default;
    FeatureBatch(std::size_t dims, std::size_t count) { resize(dims, count); }

    /// Sets the shape; new values are zero, padding is zero.
    void resize(std::size_t dims, std::size_t count) {
        dims_ = dims;
        count_ = count;
        stride_ = round_up(count == 0 ? 1 : count, kRowAlignment);
        data_.assign(dims_ * stride_, 0.0f);
    }
    [[nodiscard]] std::size_t dims() const noexcept { return dims_; }
    [[nodiscard]] std::size_t count() const noexcept { return count_; }
    [[nodiscard]] std::size_t stride() const noexcept { return stride_; }
    [[nodiscard]] std::span<float> row(std::size_t d) noexcept { return {data_.data() + d * stride_, count_}; }
    [[nodiscard]] std::span<const float> row(std::size_t d) const noexcept {
        return {data_.data() + d * stride_, count_};
    }
    [[nodiscard]] float& operator()(std::size_t d, std::size_t i) noexcept { return data_[d * stride_ + i]; }
    [[nodiscard]] float operator()(std::size_t d, std::size_t i) const noexcept { return data_[d * stride_ + i]; }
    [[nodiscard]] float* data() noexcept { return data_.data(); }
    [[nodiscard]] const float* data() const noexcept { return data_.data(); }
    [[nodiscard]] FeatureView view() const noexcept { return {data_.data(), dims_, count_, stride_}; }
    operator FeatureView() const noexcept { return view(); }

private:
    AlignedVector<float> data_;
    std::size_t dims_ = 0;
    std::size_t count_ = 0;
    std::size_t stride_ = 0;
};

/// Writes error features into rows 0..2 of `out` in the paper's order (e_I, e_D, e_Re),
/// resizing it to 3 x errors.size().
inline void to_feature_batch(std::span<const ErrorFeature> errors, FeatureBatch& out) {
    out.resize(kErrorFeatureCount, errors.size());
    for (std::size_t i = 0; i < errors.size(); ++i) {
        out(kIntensityFeature, i) = errors[i].intensity;
        out(kEpipolarFeature, i) = errors[i].epipolar_px;
        out(kReprojectionFeature, i) = errors[i].reprojection_px2;
    }
}

/// The columns `points` of `in` (every row), in that order, into `out`.
/// @throws InvalidArgument for an index out of range.
inline void gather_points(FeatureView in, std::span<const std::size_t> points, FeatureBatch& out) {
    out.resize(in.dims, points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
        if (points[k] >= in.count) throw InvalidArgument("gather_points: index " + std::to_string(points[k]) + " out of range");
    for (std::size_t d = 0; d < in.dims; ++d) {
        const auto src = in.row(d);
        const auto dst = out.row(d);
        for (std::size_t k = 0; k < points.size(); ++k) dst[k] = src[points[k]];
    }
}

}  // namespace mlpslam
