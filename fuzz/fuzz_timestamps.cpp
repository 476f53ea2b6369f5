// Timestamps: KITTI raw timestamps.txt (first byte even) or odometry times.txt (odd); every
// accepted list strictly increases and is finite; raw ones start at 0.
#include "fuzz_common.hpp"

#include <mlpslam/kitti/text.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    if (size == 0) return 0;
    const bool raw = (data[0] & 1) == 0;
    std::istringstream in(mlpslam_fuzz::as_text(data + 1, size - 1));
    std::vector<double> t;
    try {
        t = raw ? kitti::parse_raw_timestamps(in, "timestamps.txt") : kitti::parse_odometry_times(in, "times.txt");
    } catch (const DataError&) {
        return 0;
    }
    for (std::size_t i = 0; i < t.size(); ++i) {
        mlpslam_fuzz::require(std::isfinite(t[i]), "a non-finite time");
        mlpslam_fuzz::require(i == 0 || t[i] > t[i - 1], "times do not strictly increase");
    }
    if (raw && !t.empty()) mlpslam_fuzz::require(t[0] == 0.0, "raw times do not start at 0");
    return 0;
}
