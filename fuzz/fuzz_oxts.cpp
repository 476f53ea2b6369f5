// OXTS packets: every packet accepted converts to a finite pose (KITTI's Mercator conversion).
#include "fuzz_common.hpp"

#include <mlpslam/kitti/raw.hpp>

#include <numbers>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    std::istringstream in(mlpslam_fuzz::as_text(data, size));
    kitti::OxtsPacket p;
    try {
        p = kitti::parse_oxts_packet(in, "0000000000.txt");
    } catch (const DataError&) {
        return 0;
    }
    const double scale = std::cos(p.lat_deg() * std::numbers::pi / 180.0);
    const RigidMotion m = kitti::oxts_to_world_from_imu(p, scale);
    mlpslam_fuzz::require(m.rotation.allFinite() && m.translation.allFinite(), "non-finite OXTS pose");
    mlpslam_fuzz::require(m.is_valid(1e-6), "OXTS rotation is not a rotation");
    return 0;
}
