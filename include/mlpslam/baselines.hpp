#pragma once
/// @file baselines.hpp
/// The rule-based classifiers the paper compares its MLP with (Table 1), one header each in
/// baselines/: the accuracy-maximising threshold sweep that tunes them (threshold_sweep.hpp);
/// ErrorThreshold, with EpipolarOnly (DS-SLAM's e_D rule) and PointSlotLike (an e_Re threshold
/// plus PointSLOT's per-object vote) (error_threshold.hpp); 1-D DBSCAN (dbscan.hpp); and CfpLike
/// (DBSCAN on a box's depths to drop background, then e_Re and e_D thresholds) (cfp_like.hpp,
/// its joint threshold fit in cfp_thresholds.hpp).
/// Each is a FittableClassifier of PointBatches (classify/concepts.hpp). docs/baselines.md.

#include <mlpslam/baselines/cfp_like.hpp>
#include <mlpslam/baselines/cfp_thresholds.hpp>
#include <mlpslam/baselines/dbscan.hpp>
#include <mlpslam/baselines/error_threshold.hpp>
#include <mlpslam/baselines/rules.hpp>
#include <mlpslam/baselines/threshold_sweep.hpp>
