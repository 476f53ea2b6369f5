// tracklet_labels.xml: every accepted tracklet has positive finite sizes, finite poses, a
// first frame and length within limits::kMaxFrames, and a rigid velo_from_object per pose.
#include "fuzz_common.hpp"

#include <mlpslam/kitti/tracklets.hpp>
#include <mlpslam/limits.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    const std::string text = mlpslam_fuzz::as_text(data, size);
    std::vector<kitti::Tracklet> tracks;
    try {
        tracks = kitti::parse_tracklets(text, "tracklet_labels.xml");
    } catch (const DataError&) {
        return 0;
    }
    for (const auto& t : tracks) {
        mlpslam_fuzz::require(t.height_m > 0 && t.width_m > 0 && t.length_m > 0, "non-positive size");
        mlpslam_fuzz::require(t.first_frame >= 0 && static_cast<std::size_t>(t.first_frame) + t.poses.size() <= limits::kMaxFrames,
                              "frames beyond the limit");
        for (std::size_t k = 0; k < t.poses.size(); ++k) {
            const RigidMotion m = t.velo_from_object(k);
            mlpslam_fuzz::require(m.rotation.allFinite() && m.translation.allFinite(), "non-finite tracklet pose");
        }
    }
    return 0;
}
