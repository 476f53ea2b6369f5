#pragma once
/// @file opencv/orb/hamming.hpp
/// The frontend's Hamming kernels: the core ones (mlpslam/hamming.hpp) under the names the
/// matchers use. Part of mlpslam::opencv.

#include <mlpslam/hamming.hpp>

namespace mlpslam::opencv::detail {

using mlpslam::detail::hamming256;
using mlpslam::detail::hamming256_row;
using mlpslam::detail::hamming256_row_portable;
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
using mlpslam::detail::hamming256_row_popcnt;
#endif

}  // namespace mlpslam::opencv::detail
