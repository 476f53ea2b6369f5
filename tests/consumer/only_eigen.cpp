// Compiled with only include/ and Eigen on the include path: the core needs nothing else.
#include <mlpslam/mlpslam.hpp>
// The simulator is core too (Eigen only) but not in the umbrella: most users never need it.
#include <mlpslam/sim/sequence.hpp>
#include <mlpslam/kitti/tracking_labels.hpp>

int main() {
    mlpslam::DepthFilter filter;
    mlpslam::ErrorFeatureGenerator generator;
    (void)filter;
    (void)generator;
    return 0;
}
