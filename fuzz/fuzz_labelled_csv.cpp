// Labelled CSV: parse; whatever parses is written and read back to the same rows, columns and
// extras (bit for bit), and writing that again gives the same text. The writer may refuse (a
// line that grows past the cap when numbers are spelt out), but only before writing anything.
#include "fuzz_common.hpp"

#include <mlpslam/io/labelled_csv.hpp>

#include <bit>

namespace {
/// Field by field, floats bit for bit (-0 differs from 0); padding ignored.
inline bool same_row(const mlpslam::LabelledPoint& a, const mlpslam::LabelledPoint& b) {
    auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
    return bits(a.u1) == bits(b.u1) && bits(a.v1) == bits(b.v1) && bits(a.z1) == bits(b.z1) && a.id1 == b.id1 &&
           bits(a.u2) == bits(b.u2) && bits(a.v2) == bits(b.v2) && a.id2 == b.id2 && a.label == b.label &&
           bits(a.e_intensity) == bits(b.e_intensity) && bits(a.e_reprojection_px2) == bits(b.e_reprojection_px2) &&
           bits(a.e_epipolar_px) == bits(b.e_epipolar_px);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    LabelledDataset ds;
    try {
        ds = parse_labelled_csv(in, "fuzz.csv");
    } catch (const DataError&) {
        return 0;
    }
    std::ostringstream first;
    try {
        write_labelled_csv(first, ds);
    } catch (const InvalidArgument&) {
        mlpslam_fuzz::require(first.str().empty(), "the writer refused after writing");
        return 0;
    }
    std::istringstream back_in(first.str());
    LabelledDataset back;
    try {
        back = parse_labelled_csv(back_in, "written.csv");
    } catch (const DataError& e) {
        std::fprintf(stderr, "%s\n", e.what());
        mlpslam_fuzz::require(false, "the reader refused what the writer wrote");
    }
    mlpslam_fuzz::require(back.size() == ds.size(), "row count changed");
    mlpslam_fuzz::require(back.extra_columns == ds.extra_columns, "extra columns changed");
    mlpslam_fuzz::require(back.extra_values == ds.extra_values, "extra values changed");
    for (std::size_t r = 0; r < ds.size(); ++r)
        mlpslam_fuzz::require(same_row(back.rows[r], ds.rows[r]), "a row changed");
    std::ostringstream second;
    write_labelled_csv(second, back);
    mlpslam_fuzz::require(second.str() == first.str(), "write-read-write is not stable");
    return 0;
}
