// KITTI odometry calib.txt: the key-value parser, then the stereo camera from P0 and P1. Every
// camera accepted is usable: finite, inside the plausible ranges of limits.hpp.
#include "fuzz_common.hpp"

#include <mlpslam/camera.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/limits.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    try {
        const kitti::KeyValueFile f = kitti::parse_key_value_file(in, "calib.txt");
        for (const auto& [key, entry] : f.entries) {
            mlpslam_fuzz::require(!key.empty() && entry.line > 0, "empty key or no line");
            for (double v : entry.values) mlpslam_fuzz::require(std::isfinite(v), "a non-finite value");
        }
        const StereoCamera c = StereoCamera::from_projection_matrices(f.matrix<3, 4>("P0"), f.matrix<3, 4>("P1"), 1242, 375);
        mlpslam_fuzz::require(c.is_valid(), "an invalid camera accepted");
        mlpslam_fuzz::require(c.fx >= limits::kMinFocalPx && c.fx <= limits::kMaxFocalPx, "fx out of range");
        mlpslam_fuzz::require(c.baseline_m >= limits::kMinBaselineM && c.baseline_m <= limits::kMaxBaselineM,
                              "baseline out of range");
        mlpslam_fuzz::require(std::isfinite(c.bf()) && std::isfinite(c.depth_from_disparity(1e-3)), "non-finite depth");
    } catch (const DataError&) {
    } catch (const InvalidArgument&) {
    }
    return 0;
}
