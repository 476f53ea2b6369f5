// Compiled with only include/ and Eigen on the include path: the core needs nothing else. Beside
// the umbrella, every other header that must stay free of OpenCV, pugixml, libsvm and Ceres is
// named here, so an include that pulls one in fails this test: the simulator, the KITTI text
// readers (calibration, poses, OXTS, timestamps, tracking labels), the labeller's objects and
// geometry, the live scores and the evidence suite.
#include <mlpslam/mlpslam.hpp>

#include <mlpslam/eval/live_score.hpp>
#include <mlpslam/eval/suite.hpp>
#include <mlpslam/kitti/odometry.hpp>
#include <mlpslam/kitti/raw.hpp>
#include <mlpslam/kitti/text.hpp>
#include <mlpslam/kitti/tracking_labels.hpp>
#include <mlpslam/label/geometry.hpp>
#include <mlpslam/label/objects.hpp>
#include <mlpslam/sim/sequence.hpp>

int main() {
    mlpslam::DepthFilter filter;
    mlpslam::ErrorFeatureGenerator generator;
    (void)filter;
    (void)generator;
    return 0;
}
