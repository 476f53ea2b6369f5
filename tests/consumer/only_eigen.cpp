// Compiled with only include/ and Eigen on the include path: the core needs nothing else.
#include <mlpslam/mlpslam.hpp>

int main() {
    mlpslam::DepthFilter filter;
    mlpslam::ErrorFeatureGenerator generator;
    (void)filter;
    (void)generator;
    return 0;
}
