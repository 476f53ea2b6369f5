#pragma once
// Two ORB-SLAM2-like frames (the stand-ins of this folder) for the tests of examples/orbslam2/.
#include "Frame.h"
#include "KeyFrame.h"
#include "MapPoint.h"

#include <mlpslam/types.hpp>

#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

namespace mlpslam::test {

// Two ORB-SLAM2-like frames: map points 0..9 seen in the last frame; 2..11 in the current one, in
// another order; points 0..7 lie in a box at 10 m, except 3 at 30 m (background of the box).
// Plus, in the current frame, a keypoint without a map point in the box (its twin in the last
// frame, same descriptor, 3 px away, has depth) and one outside every box.
struct TwoFrames {
    std::vector<ORB_SLAM2::MapPoint> map = std::vector<ORB_SLAM2::MapPoint>(12);
    ORB_SLAM2::Frame last, cur;
    mlpslam::ObjectBox box;

    TwoFrames() {
        for (std::size_t i = 0; i < map.size(); ++i) map[i].mnId = i;
        ORB_SLAM2::Frame::fx = ORB_SLAM2::Frame::fy = 718.856f;
        ORB_SLAM2::Frame::cx = 607.19f;
        ORB_SLAM2::Frame::cy = 185.22f;
        ORB_SLAM2::Frame::mnMaxX = 1241, ORB_SLAM2::Frame::mnMaxY = 376;
        cv::RNG rng(5);
        for (ORB_SLAM2::Frame* f : {&last, &cur}) {
            f->mb = 0.537f;
            f->mbf = f->mb * f->fx;
            for (int l = 0; l < 8; ++l) f->mvScaleFactors.push_back(std::pow(1.2f, static_cast<float>(l)));
            f->mTcw = cv::Mat::eye(4, 4, CV_32F);
        }
        last.mnId = 7, cur.mnId = 8;
        auto add = [&](ORB_SLAM2::Frame& f, cv::Point2f p, int octave, float depth, ORB_SLAM2::MapPoint* mp, const cv::Mat& d) {
            cv::KeyPoint k(p, 31.0f);
            k.octave = octave;
            f.mvKeysUn.push_back(k);
            f.mvDepth.push_back(depth);
            f.mvuRight.push_back(depth > 0 ? p.x - f.mbf / depth : -1.0f);
            f.mvpMapPoints.push_back(mp);
            f.mDescriptors.push_back(d);
            f.mvbOutlier.push_back(false);
            ++f.N;
        };
        auto descriptor = [&] {
            cv::Mat d(1, 32, CV_8U);
            rng.fill(d, cv::RNG::UNIFORM, 0, 256);
            return d;
        };
        for (int i = 0; i < 10; ++i)
            add(last, {100.0f + 10 * i, 50.0f}, 0, i == 3 ? 30.0f : (i == 9 ? -1.0f : 10.0f + 0.05f * i), &map[i], descriptor());
        for (int i = 11; i >= 2; --i) add(cur, {102.0f + 10 * i, 51.0f}, i % 3, i == 5 ? -1.0f : 10.0f, &map[i], descriptor());
        const cv::Mat twin = descriptor();
        add(last, {150.0f, 57.0f}, 0, 11.0f, nullptr, twin);
        add(cur, {152.0f, 55.0f}, 0, 11.0f, nullptr, twin);          // in the box, no map point
        add(cur, {5.0f, 5.0f}, 0, -1.0f, nullptr, descriptor());     // outside every box
        box.object_class = mlpslam::ObjectClass::Car;
        box.box = {110.0f, 40.0f, 175.0f, 60.0f};  // holds the current pixels of map points 2..7 and the twin
    }
};

}  // namespace mlpslam::test
