#pragma once
/// @file map/keypoint_grid.hpp
/// KeypointGrid: a frame's or a keyframe's keypoints binned into square cells, so that a search
/// around a projected point visits only the keypoints near it. Used by the projection search
/// (map points into the frame) and by point fusion (map points into neighbouring keyframes).
/// Eigen only.
/// @note ORB-SLAM2 Frame::AssignFeaturesToGrid and GetFeaturesInArea.

#include <mlpslam/map/types.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mlpslam {

/// Keypoints by grid cell. Keeps its vectors between calls: a warmed-up index allocates nothing.
class KeypointGrid {
public:
    explicit KeypointGrid(int cell_px = 16) : cell_px_(std::max(1, cell_px)) {}

    /// Bins `keypoints` of an image of width x height pixels (keypoints outside fall into the
    /// border cells).
    void index(std::span<const MapKeypoint> keypoints, int width, int height) {
        cols_ = std::max(1, (width + cell_px_ - 1) / cell_px_);
        rows_ = std::max(1, (height + cell_px_ - 1) / cell_px_);
        cell_start_.assign(static_cast<std::size_t>(cols_ * rows_) + 1, 0);
        for (const MapKeypoint& k : keypoints) ++cell_start_[cell_of(k.u, k.v) + 1];
        for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
        cell_items_.resize(keypoints.size());
        fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t i = 0; i < keypoints.size(); ++i)
            cell_items_[fill_[cell_of(keypoints[i].u, keypoints[i].v)]++] = static_cast<std::uint32_t>(i);
    }

    /// Calls visit(i) for every indexed keypoint i in the cells the square of half-size `radius`
    /// around (u, v) touches, row by row, cell by cell, in index order within a cell. The caller
    /// tests the exact distance.
    template <class Visit>
    void for_each_near(double u, double v, double radius, Visit&& visit) const {
        const int c0 = std::clamp(static_cast<int>(std::floor((u - radius) / cell_px_)), 0, cols_ - 1);
        const int c1 = std::clamp(static_cast<int>(std::floor((u + radius) / cell_px_)), 0, cols_ - 1);
        const int r0 = std::clamp(static_cast<int>(std::floor((v - radius) / cell_px_)), 0, rows_ - 1);
        const int r1 = std::clamp(static_cast<int>(std::floor((v + radius) / cell_px_)), 0, rows_ - 1);
        for (int r = r0; r <= r1; ++r)
            for (int c = c0; c <= c1; ++c) {
                const auto cell = static_cast<std::size_t>(r * cols_ + c);
                for (std::size_t j = cell_start_[cell]; j < cell_start_[cell + 1]; ++j) visit(cell_items_[j]);
            }
    }

private:
    [[nodiscard]] std::size_t cell_of(double u, double v) const noexcept {
        const int c = std::clamp(static_cast<int>(u) / cell_px_, 0, cols_ - 1);
        const int r = std::clamp(static_cast<int>(v) / cell_px_, 0, rows_ - 1);
        return static_cast<std::size_t>(r * cols_ + c);
    }

    int cell_px_ = 16;
    int cols_ = 1, rows_ = 1;
    std::vector<std::size_t> cell_start_, fill_;
    std::vector<std::uint32_t> cell_items_;
};

}  // namespace mlpslam
