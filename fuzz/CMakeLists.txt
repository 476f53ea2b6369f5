# libFuzzer harnesses of every reader, one executable each, built with clang and
# -fsanitize=fuzzer,address,undefined in their own build tree (scripts/fuzz.sh). Not part of the
# normal build: configure this folder on its own with clang as the C++ compiler.
cmake_minimum_required(VERSION 3.23)
project(mlpslam_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang (scripts/fuzz.sh uses clang++-16)")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(pugixml REQUIRED)

set(MLPSLAM_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
# Every reader but the tracklet XML's compiles with Eigen alone.
set(MLPSLAM_FUZZ_EIGEN_ONLY labelled_csv weights odometry_calib kitti_poses tum_poses timestamps tracking_labels raw_calib oxts)
set(MLPSLAM_FUZZ_WITH_PUGIXML tracklets)
foreach(name IN LISTS MLPSLAM_FUZZ_EIGEN_ONLY MLPSLAM_FUZZ_WITH_PUGIXML)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_features(fuzz_${name} PRIVATE cxx_std_20)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
  target_compile_options(fuzz_${name} PRIVATE -g -O1 ${MLPSLAM_FUZZ_SANITIZERS})
  target_link_options(fuzz_${name} PRIVATE ${MLPSLAM_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE Eigen3::Eigen)
  if(name IN_LIST MLPSLAM_FUZZ_WITH_PUGIXML)
    target_link_libraries(fuzz_${name} PRIVATE pugixml::pugixml)
  endif()
endforeach()
