#pragma once
// A stand-in for ORB-SLAM2's KeyFrame.h (see Frame.h here).
namespace ORB_SLAM2 {
class KeyFrame {
public:
    long unsigned int mnId = 0;
};
}  // namespace ORB_SLAM2
