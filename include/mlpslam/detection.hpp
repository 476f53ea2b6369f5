#pragma once
/// @file detection.hpp
/// The detector stand-in and tracker (Eigen only): NoisyDetector, SortTracker (BoxKalmanFilter,
/// AssignmentSolver, box_iou) and detect_sequence over a whole sequence (docs/detection.md).

#include <mlpslam/detection/assignment.hpp>
#include <mlpslam/detection/box_kalman.hpp>
#include <mlpslam/detection/noisy_detector.hpp>
#include <mlpslam/detection/sort_tracker.hpp>
#include <mlpslam/detection/stand_in.hpp>
