#pragma once
/// @file mlpslam.hpp
/// Umbrella header of the core library (Eigen only).

#include <mlpslam/aligned.hpp>
#include <mlpslam/atomic_file.hpp>
#include <mlpslam/baselines.hpp>
#include <mlpslam/box_context.hpp>
#include <mlpslam/camera.hpp>
#include <mlpslam/classifier.hpp>
#include <mlpslam/classifier_inputs.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/dataset.hpp>
#include <mlpslam/depth_filter.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/error_features.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/eval/filters.hpp>
#include <mlpslam/eval/methods.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/metrics.hpp>
#include <mlpslam/mlp.hpp>
#include <mlpslam/mlp_batch.hpp>
#include <mlpslam/mlp_io.hpp>
#include <mlpslam/normalization.hpp>
#include <mlpslam/point_batch.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/trainer.hpp>
#include <mlpslam/trajectory.hpp>
#include <mlpslam/types.hpp>
#include <mlpslam/version.hpp>
