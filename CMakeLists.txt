cmake_minimum_required(VERSION 3.23)
project(mlpslam VERSION 0.1.0 DESCRIPTION "Dynamic feature filters for stereo visual odometry (MLP-SLAM)" LANGUAGES CXX)

# Tests, benchmarks, tools and install are on only when this is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(MLPSLAM_TOP_LEVEL ON)
else()
  set(MLPSLAM_TOP_LEVEL OFF)
endif()

option(MLPSLAM_BUILD_TESTS "Build the Catch2 test suite" ${MLPSLAM_TOP_LEVEL})
option(MLPSLAM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${MLPSLAM_TOP_LEVEL})
option(MLPSLAM_BUILD_TOOLS "Build the mlpslam command line and the examples (needs OpenCV)" ${MLPSLAM_TOP_LEVEL})
option(MLPSLAM_INSTALL "Generate the install and export rules" ${MLPSLAM_TOP_LEVEL})
option(MLPSLAM_SANITIZE "Build the project's own targets with ASan and UBSan" OFF)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()

# ---- the core: header-only, Eigen only ------------------------------------------------------
file(GLOB_RECURSE MLPSLAM_CORE_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/mlpslam/*.hpp)
add_library(mlpslam INTERFACE)
add_library(mlpslam::mlpslam ALIAS mlpslam)
target_sources(mlpslam INTERFACE FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include FILES ${MLPSLAM_CORE_HEADERS})
target_compile_features(mlpslam INTERFACE cxx_std_20)
target_link_libraries(mlpslam INTERFACE Eigen3::Eigen)

# ---- the OpenCV part: KITTI loaders, the stereo ORB frontend (optional) ---------------------
include(mlpslamOpenCV)
mlpslam_find_opencv(MLPSLAM_HAVE_OPENCV)
if(MLPSLAM_HAVE_OPENCV)
  add_library(mlpslam_opencv INTERFACE)
  add_library(mlpslam::opencv ALIAS mlpslam_opencv)
  set_target_properties(mlpslam_opencv PROPERTIES EXPORT_NAME opencv)
  target_link_libraries(mlpslam_opencv INTERFACE mlpslam mlpslam::opencv_libraries)
endif()

# ---- the project's own targets ---------------------------------------------------------------
if(MLPSLAM_BUILD_TESTS OR MLPSLAM_BUILD_BENCHMARKS OR MLPSLAM_BUILD_TOOLS)
  include(mlpslamDevelopment)
endif()
if(MLPSLAM_BUILD_TOOLS OR MLPSLAM_BUILD_TESTS)
  if(NOT MLPSLAM_HAVE_OPENCV)
    message(FATAL_ERROR "The tools and tests need OpenCV (core, imgproc, features2d, imgcodecs): "
                        "apt-get install libopencv-core-dev libopencv-imgproc-dev libopencv-features2d-dev libopencv-imgcodecs-dev")
  endif()
  add_subdirectory(tools)
endif()
if(MLPSLAM_BUILD_TOOLS)
  add_subdirectory(examples)
endif()
if(MLPSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MLPSLAM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# ---- install and export -------------------------------------------------------------------------
if(MLPSLAM_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(MLPSLAM_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/mlpslam)
  install(TARGETS mlpslam EXPORT mlpslamTargets FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT mlpslamTargets NAMESPACE mlpslam:: DESTINATION ${MLPSLAM_CMAKE_DIR})
  configure_package_config_file(cmake/mlpslamConfig.cmake.in ${PROJECT_BINARY_DIR}/mlpslamConfig.cmake
                                INSTALL_DESTINATION ${MLPSLAM_CMAKE_DIR})
  # Header-only and architecture-independent: any pointer size may use the package.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/mlpslamConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/mlpslamConfig.cmake ${PROJECT_BINARY_DIR}/mlpslamConfigVersion.cmake
                cmake/mlpslamOpenCV.cmake DESTINATION ${MLPSLAM_CMAKE_DIR})
endif()
