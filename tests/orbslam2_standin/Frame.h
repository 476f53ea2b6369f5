#pragma once
// A stand-in for ORB-SLAM2's Frame.h: only the members examples/orbslam2/orbslam2_adapter.hpp
// and orbslam2_hooks.cpp read, with ORB-SLAM2's names and meanings, so that the tests compile the
// real adapter and filters without ORB-SLAM2.
#include <opencv2/core.hpp>
#include <vector>

namespace ORB_SLAM2 {
class MapPoint;
class Frame {
public:
    static inline float fx = 0, fy = 0, cx = 0, cy = 0;        // calibration (static in ORB-SLAM2)
    static inline float mnMinX = 0, mnMaxX = 0, mnMinY = 0, mnMaxY = 0;  // undistorted image bounds
    float mb = 0, mbf = 0;                   // baseline, baseline * fx
    int N = 0;                               // keypoints
    std::vector<cv::KeyPoint> mvKeysUn;      // undistorted left keypoints
    std::vector<float> mvuRight;             // right u, -1 when none
    std::vector<float> mvDepth;              // depth, -1 when none
    cv::Mat mDescriptors;                    // one 32-byte row per keypoint
    std::vector<MapPoint*> mvpMapPoints;     // nullptr when the keypoint has no map point
    std::vector<float> mvScaleFactors;       // 1.2^level
    std::vector<bool> mvbOutlier;            // set by the pose optimisation
    cv::Mat mTcw;                            // world-to-camera pose, 4x4 CV_32F
    long unsigned int mnId = 0;
};
}  // namespace ORB_SLAM2
