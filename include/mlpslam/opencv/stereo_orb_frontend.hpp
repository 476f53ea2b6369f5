#pragma once
/// @file opencv/stereo_orb_frontend.hpp
/// The example stereo frontend (part of mlpslam::opencv): ORB features spread over the image the
/// way ORB-SLAM2 spreads them, stereo matching on rectified rows as ORB-SLAM2's
/// Frame::ComputeStereoMatches, and temporal matching between two frames (guided by a motion
/// prediction, or by descriptor with a ratio test and a mutual check). It produces the core's
/// Correspondence values and plugs into the core through FrontendTraits (StereoFramePair).
///
/// Written from the published behaviour of ORB-SLAM2 (Mur-Artal and Tardos, 2017); no code of it
/// is copied.
///
/// The parts live in opencv/orb/: the extractor, the stereo row matcher, the temporal matcher,
/// the Hamming kernels and the frame type.

#include <mlpslam/camera.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/frontend.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/opencv/image.hpp>
#include <mlpslam/opencv/orb/extractor.hpp>
#include <mlpslam/opencv/orb/frame.hpp>
#include <mlpslam/opencv/orb/hamming.hpp>
#include <mlpslam/opencv/orb/stereo_matcher.hpp>
#include <mlpslam/opencv/orb/temporal_matcher.hpp>
#include <mlpslam/opencv/worker_thread.hpp>
#include <mlpslam/types.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <exception>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace mlpslam::opencv {

/// Stereo ORB frontend: ORB-SLAM2-like extraction, stereo matching and frame-to-frame matching.
/// Not thread-safe to call from several threads (it keeps pyramids and scratch buffers between
/// calls, so a warmed-up frontend reuses their memory); process() itself extracts the right image
/// on a second thread (OrbFrontendConfig::parallel_extraction), one that lives as long as the
/// frontend (opencv/worker_thread.hpp). Links Threads::Threads.
class StereoOrbFrontend {
public:
    /// @throws InvalidArgument when the camera or the configuration cannot be used.
    explicit StereoOrbFrontend(StereoCamera camera, OrbFrontendConfig config = {})
        : camera_(camera), config_(checked(camera, config)), extractor_(config_), right_extractor_(config_),
          stereo_(camera_, config_, extractor_.scales()), temporal_(camera_, config_, extractor_.scales()) {}

    /// Extracts ORB features from both rectified images (8-bit grey or BGR, same size) and matches
    /// left to right. Returns the left keypoints with their stereo depth.
    /// @throws InvalidArgument for empty images, different sizes, a side outside
    /// limits::kMinImageSidePx..kMaxImageSidePx, or an unsupported type.
    StereoFrame process(const cv::Mat& left, const cv::Mat& right) {
        using clock = std::chrono::steady_clock;
        if (left.empty() || right.empty()) throw InvalidArgument("StereoOrbFrontend::process: empty image");
        if (left.size() != right.size())
            throw InvalidArgument("StereoOrbFrontend::process: left and right images differ in size");
        if (left.cols < limits::kMinImageSidePx || left.rows < limits::kMinImageSidePx ||
            left.cols > limits::kMaxImageSidePx || left.rows > limits::kMaxImageSidePx)
            throw InvalidArgument("StereoOrbFrontend::process: image is " + std::to_string(left.cols) + "x" +
                                  std::to_string(left.rows) + " px; each side must be " +
                                  std::to_string(limits::kMinImageSidePx) + " to " +
                                  std::to_string(limits::kMaxImageSidePx) + " px (limits::kMinImageSidePx, kMaxImageSidePx)");
        const auto t0 = clock::now();
        StereoFrame frame;
        cv::Mat right_descriptors;
        const cv::Mat& left_gray = to_gray(left, gray_left_);
        const cv::Mat& right_gray = to_gray(right, gray_right_);
        RightJob right_job{this, &right_gray, &right_descriptors};
        if (config_.parallel_extraction) {
            if (!right_worker_) right_worker_ = std::make_unique<WorkerThread>();
            right_worker_->start(&RightJob::run, &right_job);
            try {
                extractor_.extract(left_gray, left_pyramid_, frame.keypoints, frame.descriptors);
            } catch (...) {
                try {
                    right_worker_->wait();
                } catch (...) {  // the left image's error is the one reported
                }
                throw;
            }
            right_worker_->wait();  // rethrows the right image's error
        } else {
            extractor_.extract(left_gray, left_pyramid_, frame.keypoints, frame.descriptors);
            RightJob::run(&right_job);
        }
        const auto t1 = clock::now();
        stereo_.match(frame, left_pyramid_, right_keypoints_, right_descriptors, right_pyramid_);
        const auto t2 = clock::now();
        timings_.extraction_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
        timings_.stereo_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
        return frame;
    }

    /// Matches `previous` to `current` and writes one Correspondence per match into `out` (cleared
    /// first); `keypoint_indices`, when given, receives the (previous, current) keypoint indices.
    /// With `prediction` = T_{cur<-prev}, each previous keypoint with stereo depth is projected
    /// into the current image and matched within a window of 7 * scale^octave pixels, octaves
    /// +-1, Hamming <= stereo_hamming_high, consistent right u, one previous point per current
    /// keypoint and a rotation-consistency histogram (ORB-SLAM2's SearchByProjection for
    /// TrackWithMotionModel); previous keypoints without depth are not matched then. Without a
    /// prediction every previous keypoint is matched by brute-force Hamming distance with the
    /// ratio test and, if configured, the mutual check.
    void match(const StereoFrame& previous, const StereoFrame& current, const RigidMotion* prediction,
               std::vector<Correspondence>& out, std::vector<std::pair<int, int>>* keypoint_indices = nullptr) {
        const auto t0 = std::chrono::steady_clock::now();
        pairs_.clear();
        if (!previous.keypoints.empty() && !current.keypoints.empty()) {
            if (prediction != nullptr)
                temporal_.by_projection(previous, current, *prediction, left_pyramid_.empty() ? 0 : left_pyramid_[0].cols,
                                        left_pyramid_.empty() ? 0 : left_pyramid_[0].rows, pairs_);
            else
                temporal_.by_descriptor(previous, current, pairs_);
        }
        out.clear();
        out.reserve(pairs_.size());
        for (const auto& [ip, ic] : pairs_) {
            const cv::KeyPoint& kp = previous.keypoints[static_cast<std::size_t>(ip)];
            const cv::KeyPoint& kc = current.keypoints[static_cast<std::size_t>(ic)];
            Correspondence c;
            c.u1 = kp.pt.x;
            c.v1 = kp.pt.y;
            c.depth1_m = previous.depth_m[static_cast<std::size_t>(ip)];
            c.u2 = kc.pt.x;
            c.v2 = kc.pt.y;
            c.octave = kc.octave;
            c.right_u2 = current.right_u[static_cast<std::size_t>(ic)];
            out.push_back(c);
        }
        if (keypoint_indices != nullptr) *keypoint_indices = pairs_;
        timings_.temporal_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }

    /// Timings of the last process() and match() calls.
    [[nodiscard]] const FrontendTimings& last_timings() const noexcept { return timings_; }
    /// The stereo camera.
    [[nodiscard]] const StereoCamera& camera() const noexcept { return camera_; }
    /// The configuration.
    [[nodiscard]] const OrbFrontendConfig& config() const noexcept { return config_; }

private:
    struct RightJob {  // the right image's extraction, as a job for the worker thread
        StereoOrbFrontend* self;
        const cv::Mat* gray;
        cv::Mat* descriptors;
        static void run(void* p) {
            auto* j = static_cast<RightJob*>(p);
            j->self->right_extractor_.extract(*j->gray, j->self->right_pyramid_, j->self->right_keypoints_, *j->descriptors);
        }
    };

    static const cv::Mat& to_gray(const cv::Mat& image, cv::Mat& buffer) {
        if (image.type() == CV_8UC1) return image;
        if (image.type() == CV_8UC3) {
            cv::cvtColor(image, buffer, cv::COLOR_BGR2GRAY);
            return buffer;
        }
        throw InvalidArgument("StereoOrbFrontend: expected an 8-bit grey or BGR image, got OpenCV type " +
                              std::to_string(image.type()));
    }

    StereoCamera camera_;
    OrbFrontendConfig config_;
    OrbExtractor extractor_;        ///< the left image's (its scales are the matchers')
    OrbExtractor right_extractor_;  ///< the right image's: its own state, so both can run at once
    /// Extracts the right image while process() extracts the left (parallel_extraction): started
    /// on first use and kept, so a frame does not pay for starting a thread.
    std::unique_ptr<WorkerThread> right_worker_;
    StereoRowMatcher stereo_;
    TemporalMatcher temporal_;
    FrontendTimings timings_;
    // Buffers reused between calls.
    cv::Mat gray_left_, gray_right_;
    std::vector<cv::Mat> left_pyramid_, right_pyramid_;
    std::vector<cv::KeyPoint> right_keypoints_;
    std::vector<std::pair<int, int>> pairs_;

    static const OrbFrontendConfig& checked(const StereoCamera& camera, const OrbFrontendConfig& config) {
        if (!camera.is_valid()) throw InvalidArgument("StereoOrbFrontend: invalid stereo camera");
        if (config.features <= 0 || config.levels <= 0 || !(config.scale_factor > 1.0f) ||
            config.fast_threshold <= 0 || config.min_fast_threshold <= 0 || config.sad_window < 1 ||
            !(config.min_depth_m > 0.0f) || !(config.max_depth_m >= 0.0f) || !(config.ratio > 0.0f) ||
            (config.max_depth_m > 0.0f && config.max_depth_m <= config.min_depth_m))
            throw InvalidArgument("StereoOrbFrontend: invalid configuration (features, levels > 0, scale_factor > 1, "
                                  "thresholds > 0, sad_window >= 1, 0 < min_depth_m < max_depth_m or max_depth_m = 0)");
        return config;
    }
};

/// Two consecutive frames of StereoOrbFrontend with their correspondences and the object boxes of
/// the current frame: the unit the core's pipeline consumes through FrontendTraits.
struct StereoFramePair {
    const StereoFrame* previous = nullptr;     ///< frame t-1 (owned elsewhere)
    const StereoFrame* current = nullptr;      ///< frame t (owned elsewhere)
    std::vector<Correspondence> correspondences;  ///< from StereoOrbFrontend::match
    std::vector<ObjectBox> boxes;              ///< detections in the current left image
    StereoCamera camera;                       ///< the rectified stereo camera
    GrayImageView current_left;                ///< current left image (for e_I); may be empty
    GrayImageView previous_left;               ///< previous left image (for e_I); may be empty
};

}  // namespace mlpslam::opencv

namespace mlpslam {

/// StereoFramePair through the core's frontend concept.
template <>
struct FrontendTraits<opencv::StereoFramePair> {
    /// The pair's camera.
    static StereoCamera camera(const opencv::StereoFramePair& f) { return f.camera; }
    /// Copies the correspondences.
    static void correspondences(const opencv::StereoFramePair& f, std::vector<Correspondence>& out) {
        out.assign(f.correspondences.begin(), f.correspondences.end());
    }
    /// Copies the boxes.
    static void boxes(const opencv::StereoFramePair& f, std::vector<ObjectBox>& out) {
        out.assign(f.boxes.begin(), f.boxes.end());
    }
    /// The correspondences in place (no copy).
    static std::span<const Correspondence> correspondence_view(const opencv::StereoFramePair& f) {
        return f.correspondences;
    }
    /// The current left image view.
    static GrayImageView left_image(const opencv::StereoFramePair& f) { return f.current_left; }
    /// The previous left image view.
    static GrayImageView previous_left_image(const opencv::StereoFramePair& f) { return f.previous_left; }
};

static_assert(FrontendFrame<opencv::StereoFramePair>);
static_assert(FrontendFrameWithImage<opencv::StereoFramePair>);
static_assert(FrontendFrameWithView<opencv::StereoFramePair>);
static_assert(FrontendFrameWithPreviousImage<opencv::StereoFramePair>);

}  // namespace mlpslam
