#pragma once
/// @file eval/suite.hpp
/// The evidence suite: every scenario at several seeds and the real KITTI drive at several start
/// frames, in every filter mode, summarised (medians, ranges, paired comparisons of full) and
/// checked against what each scenario is for. Eigen/std only (no OpenCV, no JSON): the box plots
/// are opencv/box_plot.hpp, the JSON reading and the command are `mlpslam suite`.
///
/// - eval/suite/spec.hpp     the suite file (scenario, drive, modes, model-without-boxes, fit-on lines)
/// - eval/suite/plan.hpp     the simulation and run jobs as shell lines (resumable)
/// - eval/suite/summary.hpp  one result per run; n, median, quartiles, min, max; paired comparisons
/// - eval/suite/checks.hpp   purpose checks (fatal), oracle ceiling and targets (reported)
/// - eval/suite/report.hpp   the Markdown report and the plain check table

#include <mlpslam/eval/suite/checks.hpp>
#include <mlpslam/eval/suite/plan.hpp>
#include <mlpslam/eval/suite/report.hpp>
#include <mlpslam/eval/suite/spec.hpp>
#include <mlpslam/eval/suite/summary.hpp>
