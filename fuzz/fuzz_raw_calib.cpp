// KITTI raw calibration: calib_cam_to_cam, calib_velo_to_cam and calib_imu_to_velo, given as
// up to three parts separated by "\n--\n" (missing parts are the valid defaults below). Every
// calibration accepted gives finite, rigid transforms and a usable camera.
#include "fuzz_common.hpp"

#include <mlpslam/kitti/raw.hpp>

namespace {
const char* const kDefaults[3] = {
    "S_rect_00: 1.242000e+03 3.750000e+02\n"
    "R_rect_00: 1 0 0 0 1 0 0 0 1\n"
    "P_rect_00: 7.215377e+02 0 6.095593e+02 0 0 7.215377e+02 1.728540e+02 0 0 0 1 0\n"
    "P_rect_01: 7.215377e+02 0 6.095593e+02 -3.875744e+02 0 7.215377e+02 1.728540e+02 0 0 0 1 0\n",
    "calib_time: 15-Mar-2012 11:37:16\nR: 0 -1 0 0 0 -1 1 0 0\nT: -4.069766e-03 -7.631618e-02 -2.717806e-01\n",
    "calib_time: 25-May-2012 16:24:27\nR: 1 0 0 0 1 0 0 0 1\nT: -8.086759e-01 3.195559e-01 -7.997231e-01\n",
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace mlpslam;
    const auto parts = mlpslam_fuzz::split_parts(mlpslam_fuzz::as_text(data, size), 3);
    try {
        kitti::KeyValueFile files[3];
        const char* names[3] = {"calib_cam_to_cam.txt", "calib_velo_to_cam.txt", "calib_imu_to_velo.txt"};
        for (std::size_t i = 0; i < 3; ++i) {
            std::istringstream in(i < parts.size() ? parts[i] : std::string(kDefaults[i]));
            files[i] = kitti::parse_key_value_file(in, names[i]);
        }
        const kitti::RawCalibration c = kitti::raw_calibration_from(files[0], files[1], files[2]);
        const RigidMotion m = c.rect_from_imu();
        mlpslam_fuzz::require(m.rotation.allFinite() && m.translation.allFinite(), "non-finite rect_from_imu");
        mlpslam_fuzz::require(c.camera.is_valid() && c.camera.width_px > 0 && c.camera.height_px > 0, "unusable camera");
    } catch (const DataError&) {
    }
    return 0;
}
