#pragma once
/// @file map.hpp
/// The local map (Eigen only): keyframes and map points (map/types.hpp, map/local_map.hpp),
/// covisibility and the local window (map/local_window.hpp), the projection search
/// (map/projection_search.hpp) over a keypoint grid (map/keypoint_grid.hpp), point fusion
/// (map/point_fusion.hpp), keyframe culling (map/keyframe_culling.hpp), the keyframe rules (map/keyframe_policy.hpp), the local BA window
/// (map/bundle.hpp, map/bundle_window.hpp) and the tracker that ties them (map/tracker.hpp).
/// See docs/local_map.md.

#include <mlpslam/map/bundle.hpp>
#include <mlpslam/map/bundle_window.hpp>
#include <mlpslam/map/far_stereo_check.hpp>
#include <mlpslam/map/keyframe_culling.hpp>
#include <mlpslam/map/keyframe_policy.hpp>
#include <mlpslam/map/keypoint_grid.hpp>
#include <mlpslam/map/local_map.hpp>
#include <mlpslam/map/local_map_config.hpp>
#include <mlpslam/map/local_window.hpp>
#include <mlpslam/map/map_memory.hpp>
#include <mlpslam/map/point_fusion.hpp>
#include <mlpslam/map/point_geometry.hpp>
#include <mlpslam/map/projection_search.hpp>
#include <mlpslam/map/tracker.hpp>
#include <mlpslam/map/types.hpp>
