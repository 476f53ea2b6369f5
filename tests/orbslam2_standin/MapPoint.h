#pragma once
// A stand-in for ORB-SLAM2's MapPoint.h (see Frame.h here).
namespace ORB_SLAM2 {
class MapPoint {
public:
    long unsigned int mnId = 0;
};
}  // namespace ORB_SLAM2
