#pragma once
/// @file eval/data.hpp
/// What the evaluation protocol reads: a labelled file (or several pooled into one source) with
/// every row as a PointBatch, and the parts (train, validation, test) cut from such sources.

#include <mlpslam/error.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam::eval {

/// One labelled source with everything the methods read about every row. Filters do not remove
/// rows here: the box context of a point is computed from all points of its box, as in a live frame.
struct EvalData {
    LabelledDataset data;
    PointBatch points;                 ///< every row (source_index = row)
    std::vector<std::uint8_t> labels;  ///< every row's class

    /// @throws DataError naming the file when it has no rows.
    [[nodiscard]] static EvalData from(LabelledDataset ds) {
        if (ds.empty()) throw DataError(ds.source, 0, "no data rows");
        EvalData d;
        d.points = make_point_batch(ds);
        d.labels = ds.labels();
        d.data = std::move(ds);
        return d;
    }
    /// Reads a labelled CSV. @throws DataError from the reader, or when it has no rows.
    [[nodiscard]] static EvalData load(const std::filesystem::path& path) { return from(read_labelled_csv(path)); }

    /// Several files as one source (their rows one after the other, in order): each file's box
    /// context and box grouping are computed within that file, so boxes of different sequences
    /// never merge even where their frame indices and track ids coincide. `source` names them all,
    /// joined by " + ".
    /// @throws InvalidArgument for no files; DataError naming the file that has no rows or whose
    /// extra columns differ from the first file's.
    [[nodiscard]] static EvalData pool(std::vector<LabelledDataset> files) {
        if (files.empty()) throw InvalidArgument("EvalData::pool: no files");
        if (files.size() == 1) return from(std::move(files.front()));
        EvalData d;
        d.data.extra_columns = files.front().extra_columns;
        for (std::size_t f = 0; f < files.size(); ++f) {
            LabelledDataset& ds = files[f];
            if (ds.empty()) throw DataError(ds.source, 0, "no data rows");
            if (ds.extra_columns != d.data.extra_columns)
                throw DataError(ds.source, 0, "its columns differ from those of " + files.front().source +
                                                  ": files pooled into one source need the same columns");
            PointBatchBuilder::append(make_point_batch(ds), d.points);
            d.data.source += (f ? " + " : "") + ds.source;
            d.data.rows.insert(d.data.rows.end(), ds.rows.begin(), ds.rows.end());
            d.data.extra_values.insert(d.data.extra_values.end(), ds.extra_values.begin(), ds.extra_values.end());
            d.data.source_lines.insert(d.data.source_lines.end(), ds.source_lines.begin(), ds.source_lines.end());
        }
        std::iota(d.points.source_index.begin(), d.points.source_index.end(), std::size_t{0});
        d.labels = d.data.labels();
        return d;
    }
    /// Reads labelled CSVs and pools them into one source (see pool()).
    /// @throws as read_labelled_csv and pool().
    [[nodiscard]] static EvalData load_pool(std::span<const std::filesystem::path> paths) {
        std::vector<LabelledDataset> files;
        for (const auto& p : paths) files.push_back(read_labelled_csv(p));
        return pool(std::move(files));
    }

    /// Whether the source has the `track` column (box grouping and box context).
    [[nodiscard]] bool has_box_context() const noexcept { return points.has_box_context; }
};

/// A subset of a source's rows as a batch (clustering depths of the whole source kept) with its
/// labels; a training part drawn from several sources holds their subsets one after the other.
struct EvalPart {
    PointBatch points;
    std::vector<std::uint8_t> labels;
    std::vector<std::size_t> rows;  ///< 0-based data rows, each of the source it came from

    [[nodiscard]] std::size_t size() const noexcept { return rows.size(); }

    /// Appends another part (PointBatchBuilder::append: the boxes of the two stay apart).
    void append(const EvalPart& more) {
        PointBatchBuilder::append(more.points, points);
        labels.insert(labels.end(), more.labels.begin(), more.labels.end());
        rows.insert(rows.end(), more.rows.begin(), more.rows.end());
    }
};

}  // namespace mlpslam::eval
