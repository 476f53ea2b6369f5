# libFuzzer harnesses of every reader, one executable each, built with clang and
# -fsanitize=fuzzer,address,undefined in their own build tree (scripts/fuzz.sh). Not part of the
# normal build: configure this folder on its own with clang as the C++ compiler.
cmake_minimum_required(VERSION 3.23)
project(mlpslam_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang (scripts/fuzz.sh uses clang++-16)")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/../cmake)
include(mlpslamOpenCV)
mlpslam_find_opencv(MLPSLAM_HAVE_OPENCV)
if(NOT MLPSLAM_HAVE_OPENCV)
  message(FATAL_ERROR "the KITTI harnesses need OpenCV (core, imgproc, features2d, imgcodecs)")
endif()
find_package(pugixml REQUIRED)

set(MLPSLAM_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
# Harness name -> whether it needs the OpenCV part (kitti/raw.hpp includes the image readers).
set(MLPSLAM_FUZZ_EIGEN_ONLY labelled_csv weights odometry_calib kitti_poses tum_poses timestamps tracking_labels)
set(MLPSLAM_FUZZ_WITH_OPENCV raw_calib oxts tracklets)
foreach(name IN LISTS MLPSLAM_FUZZ_EIGEN_ONLY MLPSLAM_FUZZ_WITH_OPENCV)
  add_executable(fuzz_${name} ${name}.cpp)
  target_compile_features(fuzz_${name} PRIVATE cxx_std_20)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
  target_compile_options(fuzz_${name} PRIVATE -g -O1 ${MLPSLAM_FUZZ_SANITIZERS})
  target_link_options(fuzz_${name} PRIVATE ${MLPSLAM_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE Eigen3::Eigen)
  if(name IN_LIST MLPSLAM_FUZZ_WITH_OPENCV)
    target_link_libraries(fuzz_${name} PRIVATE mlpslam::opencv_libraries pugixml::pugixml)
  endif()
endforeach()
