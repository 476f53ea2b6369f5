#pragma once
/// @file examples/orbslam2/orbslam2_adapter.hpp
/// mlpslam's view of two ORB-SLAM2 frames: `OrbFramePair` (the last frame, the current frame, their
/// correspondences, the boxes, both left images) with its `FrontendTraits`, and `FramePairer`,
/// which finds the correspondences. Compiled inside ORB-SLAM2 (examples/orbslam2/orbslam2_hooks.cpp)
/// and, against stand-ins of ORB-SLAM2's Frame and MapPoint, by tests/test_frontend_adapter.cpp.
///
/// A correspondence is
/// - a map point both frames hold in `mvpMapPoints` (what TrackWithMotionModel's
///   SearchByProjection or TrackReferenceKeyFrame's SearchByBoW matched), or
/// - for a current keypoint in an object box that no map point matched (a keypoint ORB-SLAM2
///   would make a new map point of), a match to the last frame's keypoints by projection with the
///   motion prior (TemporalMatcher::by_projection: the same search as TrackWithMotionModel's).
/// Without the second kind a new point on a parked car could never be judged, so in the modes
/// with boxes it could never enter the map: every in-box point would be refused as unjudged.

#include <mlpslam/concepts.hpp>
#include <mlpslam/frontend.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/opencv/orb/frame.hpp>
#include <mlpslam/opencv/orb/temporal_matcher.hpp>
#include <mlpslam/types.hpp>

#include "Frame.h"     // ORB-SLAM2
#include "MapPoint.h"  // ORB-SLAM2

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace mlpslam::orbslam2 {

/// What the tracker hands to mlpslam for one frame.
struct OrbFramePair {
    const ORB_SLAM2::Frame* last = nullptr;     ///< Tracking::mLastFrame
    const ORB_SLAM2::Frame* current = nullptr;  ///< Tracking::mCurrentFrame
    StereoCamera camera;
    std::vector<Correspondence> correspondences;
    std::vector<int> current_keypoint;          ///< per correspondence: its keypoint in `current`
    std::vector<std::uint8_t> by_map_point;     ///< per correspondence: 1 a shared map point, 0 a box match
    std::vector<ObjectBox> boxes;               ///< the current left image's boxes
    GrayImageView left;                         ///< the current left image (for e_I); may be empty
    GrayImageView previous_left;                ///< the last frame's left image; may be empty
};

/// The rectified camera of an ORB-SLAM2 frame: its intrinsics, baseline and undistorted image
/// bounds (Frame::mnMaxX, mnMaxY).
[[nodiscard]] inline StereoCamera camera_of(const ORB_SLAM2::Frame& f) {
    StereoCamera c;
    c.fx = f.fx, c.fy = f.fy, c.cx = f.cx, c.cy = f.cy;
    c.baseline_m = f.mb;
    c.width_px = static_cast<int>(std::lround(ORB_SLAM2::Frame::mnMaxX - ORB_SLAM2::Frame::mnMinX));
    c.height_px = static_cast<int>(std::lround(ORB_SLAM2::Frame::mnMaxY - ORB_SLAM2::Frame::mnMinY));
    return c;
}

/// T_{t<-t-1} from two world-to-camera poses (ORB-SLAM2's mTcw, 4x4 CV_32F); nullopt when either
/// is not set.
[[nodiscard]] inline std::optional<RigidMotion> motion_between(const cv::Mat& last_tcw, const cv::Mat& current_tcw) {
    if (last_tcw.rows != 4 || last_tcw.cols != 4 || current_tcw.rows != 4 || current_tcw.cols != 4) return std::nullopt;
    auto pose = [](const cv::Mat& t) {
        RigidMotion m;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) m.rotation(r, c) = t.at<float>(r, c);
            m.translation(r) = t.at<float>(r, 3);
        }
        return m;
    };
    return pose(current_tcw) * pose(last_tcw).inverse();
}

/// Finds the correspondences of an OrbFramePair (see the file comment). Keeps its scratch
/// between frames; not thread-safe.
class FramePairer {
public:
    /// Fills pair.correspondences, current_keypoint and by_map_point (cleared first) from
    /// pair.last, pair.current, pair.boxes and the motion prior T_{current<-last}.
    void pair(OrbFramePair& pair, const RigidMotion& prior) {
        const ORB_SLAM2::Frame& last = *pair.last;
        const ORB_SLAM2::Frame& cur = *pair.current;
        pair.correspondences.clear(), pair.current_keypoint.clear(), pair.by_map_point.clear();
        // 1. shared map points
        in_last_.clear();  // (map point, keypoint of the last frame), sorted: no allocation once warm
        last_used_.assign(static_cast<std::size_t>(last.N), 0);
        for (int j = 0; j < last.N; ++j)
            if (last.mvpMapPoints[j] != nullptr) in_last_.emplace_back(last.mvpMapPoints[j], j);
        const auto by_point = [](const auto& a, const auto& b) { return std::less<const ORB_SLAM2::MapPoint*>{}(a.first, b.first); };
        std::sort(in_last_.begin(), in_last_.end(), by_point);
        std::vector<std::uint8_t>& paired = current_used_;
        paired.assign(static_cast<std::size_t>(cur.N), 0);
        for (int i = 0; i < cur.N; ++i) {
            const ORB_SLAM2::MapPoint* mp = cur.mvpMapPoints[i];
            if (mp == nullptr) continue;
            const auto it = std::lower_bound(in_last_.begin(), in_last_.end(), std::make_pair(mp, -1), by_point);
            if (it == in_last_.end() || it->first != mp) continue;
            add(pair, it->second, i, 1);
            paired[static_cast<std::size_t>(i)] = 1;
            last_used_[static_cast<std::size_t>(it->second)] = 1;
        }
        // 2. in-box keypoints without a map point: matched by projection
        if (pair.boxes.empty()) return;
        collect(cur, pair.boxes, paired, 0.0f, to_, to_index_, to_descriptors_);
        if (to_.keypoints.empty()) return;
        collect(last, pair.boxes, last_used_, kLastFrameMarginPx, from_, from_index_, from_descriptors_);
        if (from_.keypoints.empty()) return;
        if (!matcher_) {
            opencv::OrbFrontendConfig config;
            config.levels = static_cast<int>(cur.mvScaleFactors.size());
            matcher_.emplace(pair.camera, config, cur.mvScaleFactors);
        }
        matches_.clear();
        matcher_->by_projection(from_, to_, prior, pair.camera.width_px, pair.camera.height_px, matches_);
        for (const auto& [ip, ic] : matches_)
            add(pair, from_index_[static_cast<std::size_t>(ip)], to_index_[static_cast<std::size_t>(ic)], 0);
    }

private:
    /// How far outside the current boxes a last-frame keypoint may be (the object moved).
    static constexpr float kLastFrameMarginPx = 40.0f;

    static void add(OrbFramePair& pair, int j, int i, std::uint8_t by_map_point) {
        const ORB_SLAM2::Frame& last = *pair.last;
        const ORB_SLAM2::Frame& cur = *pair.current;
        const cv::KeyPoint& k1 = last.mvKeysUn[static_cast<std::size_t>(j)];
        const cv::KeyPoint& k2 = cur.mvKeysUn[static_cast<std::size_t>(i)];
        Correspondence c;
        c.u1 = k1.pt.x;
        c.v1 = k1.pt.y;
        c.depth1_m = last.mvDepth[static_cast<std::size_t>(j)];  // -1 (none) reads as "no depth"
        c.u2 = k2.pt.x;
        c.v2 = k2.pt.y;
        c.octave = k2.octave;
        const float ur = cur.mvuRight[static_cast<std::size_t>(i)];
        c.right_u2 = ur >= 0 ? ur : std::numeric_limits<float>::quiet_NaN();
        pair.correspondences.push_back(c);
        pair.current_keypoint.push_back(i);
        pair.by_map_point.push_back(by_map_point);
    }

    // The keypoints of `f` not yet used, inside a box grown by `margin`, as a StereoFrame (with
    // the index of each in `f`; its descriptors are rows of `storage`, which only grows).
    static void collect(const ORB_SLAM2::Frame& f, std::span<const ObjectBox> boxes, const std::vector<std::uint8_t>& used,
                        float margin, opencv::StereoFrame& out, std::vector<int>& index, cv::Mat& storage) {
        index.clear();
        out.keypoints.clear(), out.right_u.clear(), out.depth_m.clear();
        for (int i = 0; i < f.N; ++i) {
            if (used[static_cast<std::size_t>(i)] != 0) continue;
            const cv::KeyPoint& k = f.mvKeysUn[static_cast<std::size_t>(i)];
            bool inside = false;
            for (const ObjectBox& b : boxes)
                inside = inside || (b.box.is_valid() && is_potentially_dynamic(b.object_class) &&
                                    k.pt.x >= b.box.x_min - margin && k.pt.x <= b.box.x_max + margin &&
                                    k.pt.y >= b.box.y_min - margin && k.pt.y <= b.box.y_max + margin);
            if (!inside) continue;
            index.push_back(i);
            out.keypoints.push_back(k);
            const float ur = f.mvuRight[static_cast<std::size_t>(i)];
            out.right_u.push_back(ur >= 0 ? ur : std::numeric_limits<float>::quiet_NaN());
            const float z = f.mvDepth[static_cast<std::size_t>(i)];
            out.depth_m.push_back(z > 0 ? z : 0.0f);
        }
        const int n = static_cast<int>(index.size());
        if (storage.rows < n) storage.create(std::max(n, 2 * storage.rows), 32, CV_8U);  // grows only
        out.descriptors = storage.rowRange(0, n);
        for (std::size_t k = 0; k < index.size(); ++k)
            std::memcpy(out.descriptors.ptr<std::uint8_t>(static_cast<int>(k)), f.mDescriptors.ptr<std::uint8_t>(index[k]), 32);
    }

    std::vector<std::pair<const ORB_SLAM2::MapPoint*, int>> in_last_;
    std::vector<std::uint8_t> last_used_, current_used_;
    opencv::StereoFrame from_, to_;
    cv::Mat from_descriptors_, to_descriptors_;  // the frames' descriptor rows point into these
    std::vector<int> from_index_, to_index_;
    std::vector<std::pair<int, int>> matches_;
    std::optional<opencv::TemporalMatcher> matcher_;
};

}  // namespace mlpslam::orbslam2

template <>
struct mlpslam::FrontendTraits<mlpslam::orbslam2::OrbFramePair> {
    static StereoCamera camera(const orbslam2::OrbFramePair& p) { return p.camera; }
    static void correspondences(const orbslam2::OrbFramePair& p, std::vector<Correspondence>& out) {
        out = p.correspondences;
    }
    static std::span<const Correspondence> correspondence_view(const orbslam2::OrbFramePair& p) {
        return p.correspondences;
    }
    static void boxes(const orbslam2::OrbFramePair& p, std::vector<ObjectBox>& out) { out = p.boxes; }
    static GrayImageView left_image(const orbslam2::OrbFramePair& p) { return p.left; }
    static GrayImageView previous_left_image(const orbslam2::OrbFramePair& p) { return p.previous_left; }
};

static_assert(mlpslam::FrontendFrameWithView<mlpslam::orbslam2::OrbFramePair>);
static_assert(mlpslam::FrontendFrameWithPreviousImage<mlpslam::orbslam2::OrbFramePair>);
