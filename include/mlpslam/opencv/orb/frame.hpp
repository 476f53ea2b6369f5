#pragma once
/// @file opencv/orb/frame.hpp
/// The example frontend's settings, one stereo frame of keypoints, and its timings. Part of
/// mlpslam::opencv.

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace mlpslam::opencv {

/// Settings of StereoOrbFrontend; the defaults are ORB-SLAM2's KITTI settings.
struct OrbFrontendConfig {
    int features = 2000;            ///< target keypoints per image, over all levels
    int levels = 8;                 ///< pyramid levels
    float scale_factor = 1.2f;      ///< scale between consecutive levels
    int fast_threshold = 20;        ///< FAST threshold tried first in each grid cell (ORB-SLAM2 iniThFAST)
    int min_fast_threshold = 7;     ///< fallback FAST threshold for cells with no corner (minThFAST)
    int stereo_hamming_high = 100;  ///< ORB-SLAM2 TH_HIGH: maximum Hamming distance of a temporal match
    int stereo_hamming_low = 50;    ///< ORB-SLAM2 TH_LOW; stereo matches need distance < (high + low) / 2
    float ratio = 0.8f;             ///< temporal matching without prediction: best < ratio * second best
    bool mutual_check = true;       ///< temporal matching without prediction: best in both directions
    int sad_window = 5;             ///< half-window of the SAD patch (5 gives ORB-SLAM2's 11x11)
    /// Nearest accepted stereo depth; the largest disparity searched is bf / min_depth_m.
    float min_depth_m = 0.1f;
    /// Farthest accepted stereo depth; 0 means bf / 1 px, i.e. a disparity of at least one pixel
    /// (ORB-SLAM2 accepts any positive disparity, which gives meaningless depths of kilometres).
    float max_depth_m = 0.0f;
    /// Extract the left and the right image at once, the right on a second thread (each image has
    /// its own extractor, so the keypoints are the same either way; off: one after the other).
    bool parallel_extraction = true;
};

/// One stereo frame: left keypoints with descriptors and, where a stereo match was found, the
/// right-image column and the depth.
struct StereoFrame {
    std::vector<cv::KeyPoint> keypoints;  ///< left image keypoints, level-0 pixels, octave = pyramid level
    cv::Mat descriptors;                  ///< CV_8U, 32 bytes (256-bit ORB) per keypoint, row i for keypoint i
    std::vector<float> right_u;           ///< right-image column; NaN when no stereo match
    std::vector<float> depth_m;           ///< z = bf / (u_left - u_right); 0 when no stereo match

    /// Number of keypoints.
    [[nodiscard]] std::size_t size() const noexcept { return keypoints.size(); }
    /// Number of keypoints with a stereo depth.
    [[nodiscard]] std::size_t stereo_count() const noexcept {
        return static_cast<std::size_t>(std::count_if(depth_m.begin(), depth_m.end(), [](float z) { return z > 0; }));
    }
};

/// Wall-clock time of the last process() (extraction of both images, stereo matching) and the
/// last match() call, milliseconds.
struct FrontendTimings {
    double extraction_ms = 0;
    double stereo_ms = 0;
    double temporal_ms = 0;
};

}  // namespace mlpslam::opencv
