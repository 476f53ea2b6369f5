#pragma once
/// @file pipeline.hpp
/// Umbrella header of the filter pipeline (Eigen only): FilterPipeline, the one place the stage
/// order lives (pipeline/filter_pipeline.hpp), and the modes with their table
/// (pipeline/modes.hpp).

#include <mlpslam/pipeline/filter_pipeline.hpp>
#include <mlpslam/pipeline/modes.hpp>
