#pragma once
/// @file eval/filters.hpp
/// Which rows of a labelled dataset an evaluation keeps: without the ambiguous shell, and without
/// dynamic rows whose object barely moves them (motion_px below a cut: invisible to any two-frame
/// test, docs/results.md).

#include <mlpslam/error.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/types.hpp>

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace mlpslam::eval {

/// The row filters of an evaluation.
struct RowFilter {
    bool drop_ambiguous = false;          ///< drop rows with ambiguous != 0
    std::optional<double> min_motion_px;  ///< drop dynamic rows with motion_px below this (finite, >= 0)
};

/// The rows of `ds` that pass `filter`, ascending.
/// @throws InvalidArgument for a min_motion_px that is negative or not finite; DataError naming
/// the file when a filter's column is missing or holds a non-number, or when the rows left do not
/// hold both classes.
[[nodiscard]] inline std::vector<std::size_t> filter_rows(const LabelledDataset& ds, const RowFilter& filter) {
    if (filter.min_motion_px && !(std::isfinite(*filter.min_motion_px) && *filter.min_motion_px >= 0.0))
        throw InvalidArgument("the motion_px cut must be a finite number >= 0");
    std::vector<double> ambiguous, motion;
    if (filter.drop_ambiguous) {
        if (!ds.extra_index(kAmbiguousColumn))
            throw DataError(ds.source, 0, "dropping ambiguous rows needs a column named 'ambiguous', which this file lacks");
        ambiguous = ds.extra_numbers(kAmbiguousColumn);
    }
    if (filter.min_motion_px) {
        if (!ds.extra_index(kMotionPxColumn))
            throw DataError(ds.source, 0, "the motion_px cut needs a column named 'motion_px', which this file lacks");
        motion = ds.extra_numbers(kMotionPxColumn);
    }
    std::vector<std::size_t> kept;
    std::size_t dynamic = 0;
    for (std::size_t r = 0; r < ds.size(); ++r) {
        if (!ambiguous.empty() && ambiguous[r] != 0.0) continue;
        if (!motion.empty() && ds.rows[r].label == kDynamicClass && motion[r] < *filter.min_motion_px) continue;
        kept.push_back(r);
        dynamic += ds.rows[r].label == kDynamicClass;
    }
    if (dynamic == 0 || dynamic == kept.size())
        throw DataError(ds.source, 0, "after the filters " + std::to_string(kept.size()) + " rows remain, " +
                                          std::to_string(dynamic) + " dynamic: both classes are needed");
    return kept;
}

}  // namespace mlpslam::eval
