#pragma once
/// @file detection/assignment.hpp
/// Minimum-cost assignment on a rectangular cost matrix (Hungarian method with potentials and
/// shortest augmenting paths, O(n^2 m) for n <= m), and box IoU: what SORT associates with.

#include <mlpslam/error.hpp>
#include <mlpslam/types.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace mlpslam {

/// Intersection over union of two boxes (inclusive pixel rectangles measured as continuous
/// [x_min, x_max] x [y_min, y_max]); 0 when either is invalid or they do not overlap.
[[nodiscard]] inline double box_iou(const BoundingBox& a, const BoundingBox& b) noexcept {
    if (!a.is_valid() || !b.is_valid()) return 0.0;
    const double w = std::min<double>(a.x_max, b.x_max) - std::max<double>(a.x_min, b.x_min);
    const double h = std::min<double>(a.y_max, b.y_max) - std::max<double>(a.y_min, b.y_min);
    if (w <= 0.0 || h <= 0.0) return 0.0;
    const double inter = w * h;
    return inter / (static_cast<double>(a.area()) + static_cast<double>(b.area()) - inter);
}

/// Solves min sum cost(i, assignment[i]) over one-to-one assignments of rows to columns. With
/// rows <= cols every row gets a column; with rows > cols every column gets a row and the rest
/// of the rows stay unassigned (-1). Scratch is kept between calls (no allocation once warm for
/// matrices no larger than before).
/// @note Kuhn-Munkres in the shortest-augmenting-path form with row and column potentials
/// (Jonker and Volgenant 1987 use the same augmentation step): n augmentations of O(n m) each.
class AssignmentSolver {
public:
    /// Assigns rows to columns; returns one column index (or -1) per row, valid until the next call.
    /// @throws InvalidArgument when a cost is not finite.
    std::span<const int> solve(const Eigen::Ref<const Eigen::MatrixXd>& cost) {
        const auto rows = static_cast<std::size_t>(cost.rows());
        const auto cols = static_cast<std::size_t>(cost.cols());
        if (!cost.allFinite()) throw InvalidArgument("AssignmentSolver: every cost must be finite");
        row_to_col_.assign(rows, -1);
        total_cost_ = 0.0;
        if (rows == 0 || cols == 0) return row_to_col_;
        const bool transposed = rows > cols;  // the method needs n <= m
        const std::size_t n = transposed ? cols : rows;
        const std::size_t m = transposed ? rows : cols;
        auto c = [&](std::size_t i, std::size_t j) {  // i < n, j < m
            return transposed ? cost(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i))
                              : cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        };
        constexpr double inf = std::numeric_limits<double>::infinity();
        u_.assign(n + 1, 0.0);
        v_.assign(m + 1, 0.0);
        owner_.assign(m + 1, 0);  // owner_[j]: 1-based small-side index holding column j, 0 = free
        way_.assign(m + 1, 0);
        for (std::size_t i = 1; i <= n; ++i) {
            owner_[0] = i;
            std::size_t j0 = 0;
            min_reduced_.assign(m + 1, inf);
            used_.assign(m + 1, 0);
            do {  // Dijkstra on reduced costs until a free column is reached
                used_[j0] = 1;
                const std::size_t i0 = owner_[j0];
                double delta = inf;
                std::size_t j1 = 0;
                for (std::size_t j = 1; j <= m; ++j) {
                    if (used_[j]) continue;
                    const double reduced = c(i0 - 1, j - 1) - u_[i0] - v_[j];
                    if (reduced < min_reduced_[j]) min_reduced_[j] = reduced, way_[j] = j0;
                    if (min_reduced_[j] < delta) delta = min_reduced_[j], j1 = j;
                }
                for (std::size_t j = 0; j <= m; ++j) {
                    if (used_[j]) {
                        u_[owner_[j]] += delta;
                        v_[j] -= delta;
                    } else {
                        min_reduced_[j] -= delta;
                    }
                }
                j0 = j1;
            } while (owner_[j0] != 0);
            do {  // flip the augmenting path
                const std::size_t j1 = way_[j0];
                owner_[j0] = owner_[j1];
                j0 = j1;
            } while (j0 != 0);
        }
        for (std::size_t j = 1; j <= m; ++j) {
            if (owner_[j] == 0) continue;
            const std::size_t small = owner_[j] - 1, large = j - 1;
            const std::size_t row = transposed ? large : small, col = transposed ? small : large;
            row_to_col_[row] = static_cast<int>(col);
            total_cost_ += cost(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(col));
        }
        return row_to_col_;
    }

    /// Sum of the assigned costs of the last solve.
    [[nodiscard]] double total_cost() const noexcept { return total_cost_; }

private:
    std::vector<double> u_, v_, min_reduced_;
    std::vector<std::size_t> owner_, way_;
    std::vector<unsigned char> used_;
    std::vector<int> row_to_col_;
    double total_cost_ = 0.0;
};

}  // namespace mlpslam
