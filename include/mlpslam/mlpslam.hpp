#pragma once
/// @file mlpslam.hpp
/// Umbrella header of the core library (Eigen only): the vocabulary, io/, stages/, classify/,
/// pose/, mlp/, baselines/ (without the libsvm part), pipeline/, map/, detection/ and the
/// evaluation protocol of eval/. Not here: sim/, kitti/, label/ (include them by name), and the
/// optional parts (opencv/, vo/, ceres/, baselines/svm.hpp).

#include <mlpslam/aligned.hpp>
#include <mlpslam/camera.hpp>
#include <mlpslam/concepts.hpp>
#include <mlpslam/error.hpp>
#include <mlpslam/features.hpp>
#include <mlpslam/frame.hpp>
#include <mlpslam/frontend.hpp>
#include <mlpslam/geometry.hpp>
#include <mlpslam/hamming.hpp>
#include <mlpslam/image.hpp>
#include <mlpslam/limits.hpp>
#include <mlpslam/radix_sort.hpp>
#include <mlpslam/random.hpp>
#include <mlpslam/statistics.hpp>
#include <mlpslam/types.hpp>
#include <mlpslam/version.hpp>

#include <mlpslam/io/atomic_file.hpp>
#include <mlpslam/io/labelled_csv.hpp>
#include <mlpslam/io/png_size.hpp>
#include <mlpslam/io/text_reader.hpp>
#include <mlpslam/io/trajectory_files.hpp>

#include <mlpslam/stages/box_context.hpp>
#include <mlpslam/stages/box_context_inputs.hpp>
#include <mlpslam/stages/depth_filter.hpp>
#include <mlpslam/stages/error_features.hpp>
#include <mlpslam/stages/point_batch.hpp>

#include <mlpslam/classify/concepts.hpp>
#include <mlpslam/classify/inputs.hpp>
#include <mlpslam/classify/metrics.hpp>
#include <mlpslam/classify/normalization.hpp>

#include <mlpslam/baselines.hpp>
#include <mlpslam/detection.hpp>
#include <mlpslam/map.hpp>
#include <mlpslam/mlp.hpp>
#include <mlpslam/pipeline.hpp>
#include <mlpslam/pose.hpp>

#include <mlpslam/eval/data.hpp>
#include <mlpslam/eval/dataset_batch.hpp>
#include <mlpslam/eval/filters.hpp>
#include <mlpslam/eval/methods.hpp>
#include <mlpslam/eval/protocol.hpp>
#include <mlpslam/eval/trajectory.hpp>
