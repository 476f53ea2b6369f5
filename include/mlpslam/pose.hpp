#pragma once
/// @file pose.hpp
/// Umbrella header of the pose solver (Eigen only): SE(3) maps, reprojection residuals, the
/// ORB-SLAM2-like PoseOptimizer, Lambda Twist P3P, P3pRansac and RobustPoseSolver (docs/pose.md).

#include <mlpslam/pose/interpolation.hpp>
#include <mlpslam/pose/normal_equations.hpp>
#include <mlpslam/pose/p3p.hpp>
#include <mlpslam/pose/point_model.hpp>
#include <mlpslam/pose/ransac.hpp>
#include <mlpslam/pose/residuals.hpp>
#include <mlpslam/pose/robust_solver.hpp>
#include <mlpslam/pose/se3.hpp>
#include <mlpslam/pose/solver.hpp>
#include <mlpslam/pose/umeyama.hpp>
