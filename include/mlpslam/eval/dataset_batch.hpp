#pragma once
/// @file eval/dataset_batch.hpp
/// A labelled dataset as a PointBatch: its rows grouped into boxes by (id2, track) (the points of
/// one box in one frame), the box-context features computed over every row of each box, and the
/// depths each box's clustering sees. The same numbers come from a live frame
/// (PointBatchBuilder::build(FrameData, ...)), so a model trained on the CSV can be fed by the pipeline.

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/stages/box_context.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <numeric>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mlpslam {

/// Groups a labelled dataset's rows by (id2, track): the points of one box in one frame. The
/// depth is z1, the depth the errors were computed with (and the one DepthFilter uses).
/// @throws DataError naming the file when it has no `track` column (the grouping needs it).
[[nodiscard]] inline BoxGroups box_groups(const LabelledDataset& ds) {
    const auto track = ds.extra_index(kTrackColumn);
    if (!track)
        throw DataError(ds.source, 0,
                        "no column named 'track': box grouping (cfp, mlp+) needs the box's track id per row");
    BoxGroups g;
    g.group.resize(ds.size());
    g.depth_m.resize(ds.size());
    std::map<std::pair<int, std::string_view>, std::uint32_t> ids;
    for (std::size_t r = 0; r < ds.size(); ++r) {
        const auto [it, inserted] =
            ids.try_emplace({ds.rows[r].id2, ds.extra(r, *track)}, static_cast<std::uint32_t>(ids.size()));
        g.group[r] = it->second;
        g.depth_m[r] = ds.rows[r].z1;
    }
    g.group_count = ids.size();
    return g;
}

/// The three raw errors (e_I, e_D, e_Re) of every row of `ds`, in row order.
[[nodiscard]] inline FeatureBatch every_row_errors(const LabelledDataset& ds) {
    std::vector<std::size_t> all(ds.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    FeatureBatch errors;
    ds.error_features(all, errors);
    return errors;
}

/// The box-context rows of every row of a dataset, grouped by (id2, track).
/// @throws DataError as box_groups().
[[nodiscard]] inline FeatureBatch box_context_features(const LabelledDataset& ds) {
    const BoxGroups groups = box_groups(ds);
    std::vector<float> u2(ds.size()), v2(ds.size());
    for (std::size_t r = 0; r < ds.size(); ++r) u2[r] = ds.rows[r].u2, v2[r] = ds.rows[r].v2;
    const FeatureBatch errors = every_row_errors(ds);
    FeatureBatch out;
    BoxContextFeatures{}.compute(groups.view(), u2, v2, out, errors.view());
    return out;
}

/// Every row of `ds` as a PointBatch (source_index = row): the raw errors, and, when the file
/// has a `track` column, the box grouping, box context and clustering depths.
[[nodiscard]] inline PointBatch make_point_batch(const LabelledDataset& ds) {
    const FeatureBatch errors = every_row_errors(ds);
    std::vector<float> depth(ds.size()), u2(ds.size()), v2(ds.size());
    for (std::size_t r = 0; r < ds.size(); ++r) depth[r] = ds.rows[r].z1, u2[r] = ds.rows[r].u2, v2[r] = ds.rows[r].v2;
    PointBatch batch;
    PointBatchBuilder builder;
    if (ds.extra_index(kTrackColumn)) {
        const BoxGroups groups = box_groups(ds);
        builder.build(errors, groups.group, depth, u2, v2, batch);
    } else {
        builder.build(errors, {}, depth, u2, v2, batch);
    }
    return batch;
}

}  // namespace mlpslam
