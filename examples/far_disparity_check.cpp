// Checks the example frontend's stereo disparities against depths triangulated over time with
// the ground-truth motion: for each left keypoint with a stereo depth in frame t, the keypoint of
// frame t + K on its epipolar line (ground-truth relative pose, within 1.5 px) with the best ORB
// distance (<= 40, ratio 0.7 to the second best, octaves within one) is triangulated from the two
// left views; pairs with at least MIN_PARALLAX degrees of parallax are kept. It prints, per
// triangulated depth, the median of (stereo disparity - disparity of the triangulated depth), for
// the left and the right half of the image and their mean: a rotation error of the ground truth
// moves the two halves in opposite directions, a disparity bias moves both the same way.
// This is the measurement behind LocalMapConfig::far_observations_mono (docs/local_map.md).
//
//   example_far_disparity_check DATE_DIR DRIVE [K=3] [MIN_PARALLAX_DEG=2]
//
// Moving objects are kept out: keypoints inside the boxes of objects the tracklets mark moving.

#include <mlpslam/opencv/stereo_orb_frontend.hpp>
#include <mlpslam/vo/sequence.hpp>
#include <mlpslam/statistics.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct Sample {
    double triangulated_m;
    double disparity_error_px;  // stereo - bf / triangulated
    bool left_half;
};

double median(std::vector<double> v) {
    return v.empty() ? std::nan("") : mlpslam::upper_median_in_place(std::span<double>(v));
}

bool in_moving_box(const mlpslam::vo::StereoSequence& s, std::size_t frame, float u, float v) {
    if (!s.has_boxes()) return false;
    for (std::size_t b = 0; b < s.boxes[frame].size(); ++b) {
        if (s.box_is_moving[frame][b] != 0 && s.boxes[frame][b].box.contains(u, v)) return true;
    }
    return false;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3 || argc > 5) {
        std::cerr << "usage: " << argv[0] << " DATE_DIR DRIVE [K=3] [MIN_PARALLAX_DEG=2]\n";
        return 2;
    }
    try {
        using namespace mlpslam;
        const vo::StereoSequence seq = vo::raw_sequence(argv[1], argv[2]);
        const std::size_t gap = argc > 3 ? static_cast<std::size_t>(std::stoul(argv[3])) : 3;
        const double min_parallax_deg = argc > 4 ? std::stod(argv[4]) : 2.0;
        if (gap < 1 || gap >= seq.size()) throw InvalidArgument("K must be in [1, frames)");
        const StereoCamera& c = seq.camera;
        opencv::StereoOrbFrontend frontend(c);
        std::vector<opencv::StereoFrame> frames;
        for (std::size_t i = 0; i < seq.size(); ++i) {
            const auto images = seq.load_images(i);
            frames.push_back(frontend.process(images.left, images.right));
        }
        const auto& truth = seq.ground_truth_at_image_times.empty() ? seq.ground_truth : seq.ground_truth_at_image_times;
        auto ray = [&](const cv::KeyPoint& k) { return c.back_project(k.pt.x, k.pt.y, 1.0); };  // z = 1
        std::vector<Sample> samples;
        for (std::size_t t = 0; t + gap < seq.size(); ++t) {
            const opencv::StereoFrame& a = frames[t];
            const opencv::StereoFrame& b = frames[t + gap];
            const RigidMotion motion = truth[t + gap].inverse() * truth[t];  // frame t -> frame t + K
            const Eigen::Matrix3d& r = motion.rotation;
            const Eigen::Vector3d& tr = motion.translation;
            for (std::size_t i = 0; i < a.size(); ++i) {
                if (!(a.depth_m[i] > 0) || in_moving_box(seq, t, a.keypoints[i].pt.x, a.keypoints[i].pt.y)) continue;
                const Eigen::Vector3d r1 = ray(a.keypoints[i]);
                const Eigen::Vector3d normal = tr.cross(r * r1);  // epipolar plane in frame t + K
                const double line = std::hypot(normal.x(), normal.y());
                int best = 256, second = 256, best_j = -1;
                for (std::size_t j = 0; j < b.size(); ++j) {
                    if (std::abs(b.keypoints[j].octave - a.keypoints[i].octave) > 1) continue;
                    if (std::abs(normal.dot(ray(b.keypoints[j]))) / line * c.fx > 1.5) continue;
                    const int d = detail::hamming256(a.descriptors.ptr<std::uint8_t>(static_cast<int>(i)),
                                                     b.descriptors.ptr<std::uint8_t>(static_cast<int>(j)));
                    if (d < best) second = best, best = d, best_j = static_cast<int>(j);
                    else if (d < second) second = d;
                }
                if (best_j < 0 || best > 40 || best > 0.7 * second) continue;
                // s1 r1 = s2 R^T r2 - R^T t, least squares over (s1, s2).
                const Eigen::Vector3d d2 = r.transpose() * ray(b.keypoints[static_cast<std::size_t>(best_j)]);
                Eigen::Matrix<double, 3, 2> m;
                m << r1, -d2;
                const Eigen::Vector2d s = m.colPivHouseholderQr().solve(-r.transpose() * tr);
                if (!(s(0) > 0 && s(1) > 0)) continue;
                const double parallax_deg = std::acos(std::clamp(r1.normalized().dot(d2.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
                if (parallax_deg < min_parallax_deg) continue;
                const double error = c.bf() / a.depth_m[i] - c.bf() / s(0);
                if (std::abs(error) > 3.0) continue;  // a wrong match, not a bias
                samples.push_back({s(0), error, a.keypoints[i].pt.x < c.cx});
            }
        }
        std::printf("%s, K = %zu, parallax >= %.1f deg: %zu samples\n", seq.name.c_str(), gap, min_parallax_deg, samples.size());
        std::printf("%-12s %6s %6s %10s %10s %10s\n", "depth m", "n left", "n right", "left px", "right px", "mean px");
        const double edges[] = {0, 10, 19, 25, 35, 50, 80};
        for (int e = 0; e + 1 < static_cast<int>(std::size(edges)); ++e) {
            std::vector<double> left, right;
            for (const Sample& s : samples)
                if (s.triangulated_m >= edges[e] && s.triangulated_m < edges[e + 1])
                    (s.left_half ? left : right).push_back(s.disparity_error_px);
            const double l = median(left), r = median(right);
            std::printf("%4.0f - %-5.0f %6zu %6zu %+10.3f %+10.3f %+10.3f\n", edges[e], edges[e + 1], left.size(), right.size(),
                        l, r, 0.5 * (l + r));
        }
        return 0;
    } catch (const std::exception& e) {
        std::cerr << argv[0] << ": " << e.what() << "\n";
        return 1;
    }
}
