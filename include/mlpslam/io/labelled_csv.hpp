#pragma once
/// @file io/labelled_csv.hpp
/// Over 300 lines: the paper's CSV reader, writer and balanced split share the row type and its validation.
/// The labelled feature-point CSV (the paper's eleven columns, extra columns kept), its seeded
/// balanced 70/20/10 split, and conversion to feature batches.

#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/types.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace mlpslam {

/// The eleven columns of the paper's CSV, in file order.
inline constexpr std::array<std::string_view, 11> kLabelledCsvColumns{
    "u1", "v1", "z1", "id1", "u2", "v2", "id2", "class", "e_I", "e_Re", "e_D"};

/// Names of the optional extra columns that mlpslam writes (`mlpslam label`) and reads
/// (box grouping, filters): defined here once.
inline constexpr std::string_view kTrackColumn = "track";          ///< the box's track id: rows grouped by (id2, track)
inline constexpr std::string_view kObjectColumn = "object";        ///< the object's class name
inline constexpr std::string_view kAmbiguousColumn = "ambiguous";  ///< 1 in the uncertain shell of a box
inline constexpr std::string_view kMotionPxColumn = "motion_px";   ///< image motion of the point by its object's own motion
inline constexpr std::string_view kInObjectColumn = "in_object";   ///< 1 inside the object's 3-D box
/// The extra columns the labelled-dataset builder writes after the paper's eleven, in order.
inline constexpr std::array<std::string_view, 5> kLabelExtraColumns{kTrackColumn, kObjectColumn, kAmbiguousColumn,
                                                                    kMotionPxColumn, kInObjectColumn};

/// One row of the paper's eleven columns.
struct LabelledPoint {
    float u1 = 0, v1 = 0;      ///< pixel in frame id1
    float z1 = 0;              ///< stereo depth in frame id1, metres
    int id1 = 0;               ///< index of the earlier frame
    float u2 = 0, v2 = 0;      ///< pixel in frame id2
    int id2 = 0;               ///< index of the later frame
    std::uint8_t label = 0;    ///< 0 static, 1 dynamic
    float e_intensity = 0;     ///< e_I
    float e_reprojection_px2 = 0;  ///< e_Re
    float e_epipolar_px = 0;   ///< e_D
};

/// Rows of a labelled CSV plus its extra columns (kept as text, converted on request).
class LabelledDataset {
public:
    std::vector<LabelledPoint> rows;
    std::vector<std::string> extra_columns;  ///< names of the columns after the eleventh
    std::vector<std::string> extra_values;   ///< rows.size() x extra_columns.size(), row-major
    std::vector<std::size_t> source_lines;   ///< 1-based line of each row in its file (0 when built in memory)
    std::string source;                      ///< file the rows came from, for messages

    [[nodiscard]] std::size_t size() const noexcept { return rows.size(); }
    [[nodiscard]] bool empty() const noexcept { return rows.empty(); }

    /// Index of an extra column by name.
    [[nodiscard]] std::optional<std::size_t> extra_index(std::string_view name) const noexcept {
        for (std::size_t c = 0; c < extra_columns.size(); ++c)
            if (extra_columns[c] == name) return c;
        return std::nullopt;
    }
    /// Text of extra column `column` in row `row`.
    [[nodiscard]] std::string_view extra(std::size_t row, std::size_t column) const noexcept {
        return extra_values[row * extra_columns.size() + column];
    }
    /// The extra column `name` as numbers.
    /// @throws DataError naming the column when it is missing, or the line of a value that is not a finite number.
    [[nodiscard]] std::vector<double> extra_numbers(std::string_view name) const {
        const auto c = extra_index(name);
        if (!c) throw DataError(source, 0, "no column named '" + std::string(name) + "'");
        std::vector<double> out(rows.size());
        for (std::size_t r = 0; r < rows.size(); ++r) {
            const std::string_view s = extra(r, *c);
            double v = 0;
            if (!parse_finite(s, v))
                throw DataError(source, line_of(r), kLabelledCsvColumns.size() + *c + 1,
                                "column '" + std::string(name) + "': expected a finite number, got '" + std::string(s) + "'");
            out[r] = v;
        }
        return out;
    }

    /// Appends a row; `extras` must have one value per extra column.
    /// @throws InvalidArgument when it does not.
    void append(const LabelledPoint& row, std::span<const std::string> extras = {}) {
        if (extras.size() != extra_columns.size())
            throw InvalidArgument("LabelledDataset::append: " + std::to_string(extras.size()) + " extra values for " +
                                  std::to_string(extra_columns.size()) + " extra columns");
        rows.push_back(row);
        extra_values.insert(extra_values.end(), extras.begin(), extras.end());
        source_lines.push_back(0);
    }

    /// The rows at `indices`, in that order, extras included.
    [[nodiscard]] LabelledDataset subset(std::span<const std::size_t> indices) const {
        LabelledDataset out;
        out.extra_columns = extra_columns;
        out.source = source;
        out.rows.reserve(indices.size());
        const std::size_t e = extra_columns.size();
        for (auto i : indices) {
            out.rows.push_back(rows.at(i));
            out.source_lines.push_back(line_of(i));
            for (std::size_t c = 0; c < e; ++c) out.extra_values.push_back(extra_values[i * e + c]);
        }
        return out;
    }

    /// Class labels (0/1) of all rows.
    [[nodiscard]] std::vector<std::uint8_t> labels() const {
        std::vector<std::uint8_t> out(rows.size());
        for (std::size_t i = 0; i < rows.size(); ++i) out[i] = rows[i].label;
        return out;
    }

    /// Writes (e_I, e_D, e_Re) of the rows at `indices` (all rows when empty is not wanted: pass
    /// every index) into a 3 x indices.size() batch, in the paper's feature order.
    void error_features(std::span<const std::size_t> indices, FeatureBatch& out) const {
        out.resize(kErrorFeatureCount, indices.size());
        for (std::size_t k = 0; k < indices.size(); ++k) {
            const auto& r = rows.at(indices[k]);
            out(kIntensityFeature, k) = r.e_intensity;
            out(kEpipolarFeature, k) = r.e_epipolar_px;
            out(kReprojectionFeature, k) = r.e_reprojection_px2;
        }
    }

    /// 1-based source line of row r, 0 when unknown.
    [[nodiscard]] std::size_t line_of(std::size_t r) const noexcept {
        return r < source_lines.size() ? source_lines[r] : 0;
    }
};

namespace detail {

inline bool iequals(std::string_view a, std::string_view b) noexcept {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        auto l = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
        if (l(a[i]) != l(b[i])) return false;
    }
    return true;
}

/// Shortest text that reads back to the same float.
inline void append_number(std::string& out, float v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}

}  // namespace detail

/// Parses a labelled CSV from a stream (LineReader: any line end, a leading UTF-8 BOM dropped,
/// lines capped at limits::kMaxLineBytes). A first line whose first field is not a number is the
/// header: its first eleven names must be the paper's (any case); later names become extra
/// columns. Without a header, extra columns are named extra1, extra2, ... Empty lines are
/// skipped. `class` is 0, 1, static or dynamic; the float columns must be finite floats (|v| <=
/// 3.4e38), the frame ids integers in int's range.
/// @throws DataError naming `name`, the line and the column for a wrong header, a missing or
/// surplus field, a value that is not a finite float, a non-integral frame id, an unknown class,
/// or more than limits::kMaxDatasetRows rows.
[[nodiscard]] inline LabelledDataset parse_labelled_csv(std::istream& in, const std::string& name) {
    LabelledDataset ds;
    ds.source = name;
    LineReader reader(in, name);
    std::string_view line;
    std::vector<std::string_view> fields;
    std::size_t expected_fields = 0;
    bool first = true;
    while (reader.next(line)) {
        const std::size_t line_no = reader.line_number();
        split_fields(line, ",", false, fields);
        if (fields.size() == 1 && fields[0].empty()) continue;  // empty or blank line
        if (first) {
            first = false;
            double probe = 0;
            if (!parse_finite(fields[0], probe)) {  // header line
                if (fields.size() < kLabelledCsvColumns.size())
                    throw DataError(name, line_no, "header has " + std::to_string(fields.size()) +
                                                       " columns, expected at least the 11 columns u1,v1,z1,id1,u2,v2,id2,class,e_I,e_Re,e_D");
                for (std::size_t c = 0; c < kLabelledCsvColumns.size(); ++c)
                    if (!detail::iequals(fields[c], kLabelledCsvColumns[c]))
                        throw DataError(name, line_no, c + 1, "header column " + std::to_string(c + 1) + " is '" +
                                                           std::string(fields[c]) + "', expected '" +
                                                           std::string(kLabelledCsvColumns[c]) + "'");
                for (std::size_t c = kLabelledCsvColumns.size(); c < fields.size(); ++c) {
                    if (fields[c].empty()) throw DataError(name, line_no, c + 1, "header column " + std::to_string(c + 1) + " has no name");
                    ds.extra_columns.emplace_back(fields[c]);
                }
                expected_fields = fields.size();
                continue;
            }
            if (fields.size() < kLabelledCsvColumns.size())
                throw DataError(name, line_no, "has " + std::to_string(fields.size()) + " fields, expected at least 11");
            for (std::size_t c = kLabelledCsvColumns.size(); c < fields.size(); ++c)
                ds.extra_columns.push_back("extra" + std::to_string(c - kLabelledCsvColumns.size() + 1));
            expected_fields = fields.size();
        }
        if (fields.size() != expected_fields)
            throw DataError(name, line_no, "has " + std::to_string(fields.size()) + " fields, expected " +
                                               std::to_string(expected_fields));
        if (ds.rows.size() >= limits::kMaxDatasetRows)
            throw DataError(name, line_no, "more than " + std::to_string(limits::kMaxDatasetRows) +
                                               " rows (limits::kMaxDatasetRows)");
        auto column_error = [&](std::size_t c, const std::string& what) {
            return DataError(name, line_no, c + 1, "column '" + std::string(kLabelledCsvColumns[c]) + "': " + what);
        };
        std::array<float, 11> v{};
        for (std::size_t c = 0; c < kLabelledCsvColumns.size(); ++c) {
            if (c == 3 || c == 6 || c == 7) continue;  // frame ids, class
            switch (parse_finite_float(fields[c], v[c])) {
                case FloatParse::Ok: break;
                case FloatParse::NotANumber:
                    throw column_error(c, "expected a finite number, got '" + std::string(fields[c]) + "'");
                case FloatParse::OutOfRange:
                    throw column_error(c, "'" + std::string(fields[c]) + "' is beyond the float range (|v| <= 3.4e38)");
            }
        }
        std::array<int, 2> ids{};
        for (std::size_t k = 0; k < 2; ++k) {
            const std::size_t c = k == 0 ? 3 : 6;
            double d = 0;
            if (!parse_finite(fields[c], d) || d != std::floor(d) || d < std::numeric_limits<int>::min() ||
                d > std::numeric_limits<int>::max())
                throw column_error(c, "expected an integer frame index, got '" + std::string(fields[c]) + "'");
            ids[k] = static_cast<int>(d);
        }
        LabelledPoint p;
        const std::string_view cls = fields[7];
        if (cls == "0" || detail::iequals(cls, "static")) p.label = kStaticClass;
        else if (cls == "1" || detail::iequals(cls, "dynamic")) p.label = kDynamicClass;
        else throw column_error(7, "expected 0, 1, static or dynamic, got '" + std::string(cls) + "'");
        p.u1 = v[0];
        p.v1 = v[1];
        p.z1 = v[2];
        p.id1 = ids[0];
        p.u2 = v[4];
        p.v2 = v[5];
        p.id2 = ids[1];
        p.e_intensity = v[8];
        p.e_reprojection_px2 = v[9];
        p.e_epipolar_px = v[10];
        ds.rows.push_back(p);
        ds.source_lines.push_back(line_no);
        for (std::size_t c = kLabelledCsvColumns.size(); c < fields.size(); ++c) ds.extra_values.emplace_back(fields[c]);
    }
    return ds;
}

/// Reads a labelled CSV file.
/// @throws DataError naming the file when it cannot be opened, and as parse_labelled_csv.
[[nodiscard]] inline LabelledDataset read_labelled_csv(const std::filesystem::path& path) {
    std::ifstream in = open_text_file(path, "labelled CSV");
    return parse_labelled_csv(in, path.string());
}

/// Writes the header and rows (class as 0/1, floats in shortest round-trip form, extras as
/// stored). Whatever it writes, parse_labelled_csv reads back to the same rows, columns and extras.
/// @throws InvalidArgument, before writing anything, when the extras do not fill rows x extra
/// columns, a float is not finite, a name or value could not be read back as written (a comma, a
/// line break, leading or trailing blanks, an empty name), a line would exceed
/// limits::kMaxLineBytes, or there are more than limits::kMaxDatasetRows rows.
inline void write_labelled_csv(std::ostream& out, const LabelledDataset& ds) {
    if (ds.extra_values.size() != ds.rows.size() * ds.extra_columns.size())
        throw InvalidArgument("write_labelled_csv: " + std::to_string(ds.extra_values.size()) + " extra values for " +
                              std::to_string(ds.rows.size()) + " rows x " + std::to_string(ds.extra_columns.size()) +
                              " extra columns");
    if (ds.rows.size() > limits::kMaxDatasetRows)
        throw InvalidArgument("write_labelled_csv: " + std::to_string(ds.rows.size()) + " rows, more than limits::kMaxDatasetRows");
    auto readable = [](const std::string& v) {
        if (v.find_first_of(",\r\n") != std::string::npos) return false;
        return v.empty() || (v.front() != ' ' && v.front() != '\t' && v.back() != ' ' && v.back() != '\t');
    };
    std::size_t header_bytes = 64;
    for (std::size_t c = 0; c < ds.extra_columns.size(); ++c) {
        const std::string& name = ds.extra_columns[c];
        if (name.empty() || !readable(name))
            throw InvalidArgument("write_labelled_csv: extra column name '" + name +
                                  "' is empty or holds a comma, a line break or leading or trailing blanks");
        header_bytes += name.size() + 1;
    }
    if (header_bytes > limits::kMaxLineBytes)
        throw InvalidArgument("write_labelled_csv: the header would be longer than limits::kMaxLineBytes");
    const std::size_t e = ds.extra_columns.size();
    for (std::size_t r = 0; r < ds.rows.size(); ++r) {
        const auto& p = ds.rows[r];
        for (float f : {p.u1, p.v1, p.z1, p.u2, p.v2, p.e_intensity, p.e_reprojection_px2, p.e_epipolar_px})
            if (!std::isfinite(f))
                throw InvalidArgument("write_labelled_csv: row " + std::to_string(r + 1) + " holds a non-finite value");
        std::size_t bytes = 11 * 16;
        for (std::size_t c = 0; c < e; ++c) {
            const std::string& v = ds.extra_values[r * e + c];
            if (!readable(v))
                throw InvalidArgument("write_labelled_csv: extra value '" + v + "' (row " + std::to_string(r + 1) +
                                      ") holds a comma, a line break or leading or trailing blanks");
            bytes += v.size() + 1;
        }
        if (bytes > limits::kMaxLineBytes)
            throw InvalidArgument("write_labelled_csv: row " + std::to_string(r + 1) + " would be longer than limits::kMaxLineBytes");
    }
    std::string line;
    for (std::size_t c = 0; c < kLabelledCsvColumns.size(); ++c) {
        if (c) line += ',';
        line += kLabelledCsvColumns[c];
    }
    for (const auto& x : ds.extra_columns) (line += ',') += x;
    line += '\n';
    out << line;
    for (std::size_t r = 0; r < ds.rows.size(); ++r) {
        const auto& p = ds.rows[r];
        line.clear();
        detail::append_number(line, p.u1), line += ',';
        detail::append_number(line, p.v1), line += ',';
        detail::append_number(line, p.z1), line += ',';
        line += std::to_string(p.id1), line += ',';
        detail::append_number(line, p.u2), line += ',';
        detail::append_number(line, p.v2), line += ',';
        line += std::to_string(p.id2), line += ',';
        line += p.label ? '1' : '0', line += ',';
        detail::append_number(line, p.e_intensity), line += ',';
        detail::append_number(line, p.e_reprojection_px2), line += ',';
        detail::append_number(line, p.e_epipolar_px);
        for (std::size_t c = 0; c < e; ++c) (line += ',') += ds.extra_values[r * e + c];
        line += '\n';
        out << line;
    }
}

/// Writes a labelled CSV file atomically (temporary file, then rename).
inline void write_labelled_csv(const std::filesystem::path& path, const LabelledDataset& ds) {
    write_file_atomically(path, [&](std::ostream& out) { write_labelled_csv(out, ds); });
}

/// Fractions of the balanced split.
struct SplitFractions {
    double train = 0.7;
    double test = 0.2;
    double validation = 0.1;
};

/// Row indices of the three parts of a split.
struct DatasetSplit {
    std::vector<std::size_t> train;
    std::vector<std::size_t> test;
    std::vector<std::size_t> validation;
};

/// Seeded balanced split: each class is shuffled, the larger one is cut to the size n of the
/// smaller, and each class gives floor(train * n) rows to train, floor(test * n) to test and the
/// rest of its n to validation, so every part holds the two classes 1:1. Each part is then
/// shuffled. The same seed gives the same split on every platform (mlpslam::Rng).
/// @throws InvalidArgument when the fractions are negative, non-finite or do not sum to 1.
[[nodiscard]] inline DatasetSplit balanced_split(std::span<const std::uint8_t> labels, std::uint64_t seed,
                                                 SplitFractions fractions = {}) {
    const double sum = fractions.train + fractions.test + fractions.validation;
    if (!(fractions.train >= 0) || !(fractions.test >= 0) || !(fractions.validation >= 0) || !(std::abs(sum - 1.0) < 1e-9))
        throw InvalidArgument("balanced_split: fractions must be >= 0 and sum to 1");
    std::vector<std::size_t> by_class[2];
    for (std::size_t i = 0; i < labels.size(); ++i) by_class[labels[i] != 0 ? 1 : 0].push_back(i);
    Rng rng(seed);
    rng.shuffle(std::span<std::size_t>(by_class[0]));
    rng.shuffle(std::span<std::size_t>(by_class[1]));
    const std::size_t n = std::min(by_class[0].size(), by_class[1].size());
    const auto n_train = static_cast<std::size_t>(std::floor(fractions.train * static_cast<double>(n)));
    const auto n_test = static_cast<std::size_t>(std::floor(fractions.test * static_cast<double>(n)));
    DatasetSplit split;
    for (const auto& cls : by_class) {
        split.train.insert(split.train.end(), cls.begin(), cls.begin() + static_cast<std::ptrdiff_t>(n_train));
        split.test.insert(split.test.end(), cls.begin() + static_cast<std::ptrdiff_t>(n_train),
                          cls.begin() + static_cast<std::ptrdiff_t>(n_train + n_test));
        split.validation.insert(split.validation.end(), cls.begin() + static_cast<std::ptrdiff_t>(n_train + n_test),
                                cls.begin() + static_cast<std::ptrdiff_t>(n));
    }
    rng.shuffle(std::span<std::size_t>(split.train));
    rng.shuffle(std::span<std::size_t>(split.test));
    rng.shuffle(std::span<std::size_t>(split.validation));
    return split;
}

}  // namespace mlpslam
