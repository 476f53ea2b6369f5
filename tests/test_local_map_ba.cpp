// The local map with Ceres local BA on the synthetic street of map_world.hpp: far disparities
// read short (as single-pair disparities of far points do on the shared drive) must not stretch
// the trajectory when far keypoints are mono observations (LocalMapConfig::far_observations_mono).
#include "map_world.hpp"

// Ceres' headers bring glog, whose CHECK macro would replace Catch's: include them first and
// let Catch define CHECK (docs/local_ba.md).
#include <mlpslam/ceres/local_ba.hpp>
#undef CHECK

#include <catch2/catch.hpp>

#include <vector>

using namespace mlpslam;
using namespace mlpslam::test;

namespace {

struct DriveError {
    double final_m = 0;   ///< position error of the last frame
    double scale = 0;     ///< estimated / true distance travelled
    bool far_stereo = false;        ///< far keypoints were stereo observations at the end
    std::size_t trusted_frames = 0; ///< frames after which they were (MapTrackReport::far_stereo)
};

enum class Far { Mono, Checked, Stereo };

DriveError drive(Far far, double bias_px) {
    const SyntheticWorld world(1500, 11);
    const double close_m = LocalMapConfig{}.close_depth_baselines * kCamera.baseline_m;
    LocalMapTrackerConfig config;
    config.map.far_observations_mono = far != Far::Stereo;
    config.far_check.enabled = far == Far::Checked;
    // Keyframes every few frames, as on a real street (the drive has one every 2 frames): BA
    // refines the far points from their keyframes' views before the motion leans on them long.
    config.keyframes.reference_ratio_first = config.keyframes.reference_ratio = 0.9;
    LocalMapTracker tracker(kCamera, config);
    CeresLocalBundleAdjuster ba;
    std::vector<std::size_t> previous, current;
    MapFrame f;
    std::size_t trusted = 0;
    constexpr std::size_t kFrames = 30;
    for (std::size_t t = 0; t < kFrames; ++t) {
        f = with_far_disparity_bias(world.frame(t, SyntheticWorld::pose(t), current), close_m, bias_px);
        // The prediction: the truth disturbed, as a frame-to-frame pose would be.
        RigidMotion predicted = SyntheticWorld::pose(t);
        if (t > 0) predicted.translation += Eigen::Vector3d(0.02, -0.01, 0.05);
        CHECK(tracker.track(f, pairs_of(previous, current), predicted, ba).ok);
        trusted += tracker.last_report().far_stereo;
        previous = current;
    }
    const Eigen::Vector3d estimated = f.camera_from_world.inverse().translation;
    const Eigen::Vector3d truth = SyntheticWorld::pose(kFrames - 1).inverse().translation;
    REQUIRE(tracker.last_report().far_stereo == tracker.map().far_stereo_trusted());
    return {(estimated - truth).norm(), estimated.norm() / truth.norm(), tracker.map().far_stereo_trusted(), trusted};
}

}  // namespace

TEST_CASE("far keypoints as mono observations: a far disparity bias does not stretch the trajectory", "[map][local_ba]") {
    const DriveError unbiased = drive(Far::Mono, 0.0);
    const DriveError mono = drive(Far::Mono, 0.3);
    const DriveError stereo = drive(Far::Stereo, 0.3);
    INFO("final position error over 23 m (scale): unbiased " << unbiased.final_m << " m (" << unbiased.scale
                                                             << "), far mono " << mono.final_m << " m (" << mono.scale
                                                             << "), far stereo " << stereo.final_m << " m ("
                                                             << stereo.scale << ")");
    CHECK(unbiased.final_m < 0.01);
    CHECK(mono.final_m < 0.5 * stereo.final_m);
    CHECK(std::abs(mono.scale - 1.0) < 0.5 * std::abs(stereo.scale - 1.0));
    CHECK(stereo.scale > 1.0);  // far depths read long stretch the stereo-observed drive
}

TEST_CASE("far keypoints checked per run: stereo again where the map finds them unbiased, mono where they read short", "[map][local_ba][far_stereo]") {
    const DriveError unbiased = drive(Far::Checked, 0.0);
    const DriveError biased = drive(Far::Checked, 0.3);
    const DriveError mono = drive(Far::Mono, 0.3);
    INFO("unbiased: far stereo at the end " << unbiased.far_stereo << " (" << unbiased.trusted_frames
                                            << " frames), error " << unbiased.final_m << " m; 0.3 px short: far stereo "
                                            << biased.far_stereo << " (" << biased.trusted_frames << " frames), error "
                                            << biased.final_m << " m, mono all run " << mono.final_m << " m");
    CHECK(unbiased.far_stereo);
    CHECK(unbiased.trusted_frames >= 10);
    CHECK(unbiased.final_m < 0.01);
    CHECK_FALSE(biased.far_stereo);
    CHECK(biased.trusted_frames == 0);
    CHECK(biased.final_m == mono.final_m);  // never trusted: the mono run, to the last bit
}
