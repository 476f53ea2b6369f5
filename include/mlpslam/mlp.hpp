#pragma once
/// @file mlp.hpp
/// Umbrella header of the MLP (Eigen only), one header each in mlp/: the model and its
/// normalisation (model.hpp), the packed weights and the scalar, AVX2 and AVX-512 kernels
/// (packed.hpp, kernels_*.hpp), MlpClassifier (classifier.hpp), the PointBatch classifier
/// (batch.hpp), the weights file (io.hpp), the trainer (trainer.hpp) and temperature scaling
/// (calibration.hpp). docs/mlp.md.

#include <mlpslam/mlp/batch.hpp>
#include <mlpslam/mlp/calibration.hpp>
#include <mlpslam/mlp/classifier.hpp>
#include <mlpslam/mlp/io.hpp>
#include <mlpslam/mlp/kernels_avx2.hpp>
#include <mlpslam/mlp/kernels_avx512.hpp>
#include <mlpslam/mlp/kernels_scalar.hpp>
#include <mlpslam/mlp/model.hpp>
#include <mlpslam/mlp/packed.hpp>
#include <mlpslam/mlp/trainer.hpp>
