cmake_minimum_required(VERSION 3.23)
project(mlpslam VERSION 0.2.0 DESCRIPTION "Dynamic feature filters for stereo visual odometry (MLP-SLAM)" LANGUAGES CXX)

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
option(MLPSLAM_WITH_CERES "Build the optional mlpslam::ceres part (local bundle adjustment) when Ceres is found" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()

# ---- which headers need what: read from their #include lines ---------------------------------
include(mlpslamHeaderParts)
file(GLOB_RECURSE MLPSLAM_ALL_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/mlpslam/*.hpp)
mlpslam_files_needing(MLPSLAM_OPENCV_HEADERS BASE_DIR ${PROJECT_SOURCE_DIR}/include
                      MARKER "^(opencv2/|pugixml)" FILES ${MLPSLAM_ALL_HEADERS})
mlpslam_files_needing(MLPSLAM_LIBSVM_HEADERS BASE_DIR ${PROJECT_SOURCE_DIR}/include
                      MARKER "^(libsvm/)?svm\\.h$" FILES ${MLPSLAM_ALL_HEADERS})
# Everything under opencv/ belongs to that part, even a header that happens to need no OpenCV.
file(GLOB_RECURSE MLPSLAM_OPENCV_DIR_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/mlpslam/opencv/*.hpp)
list(APPEND MLPSLAM_OPENCV_HEADERS ${MLPSLAM_OPENCV_DIR_HEADERS})
list(REMOVE_DUPLICATES MLPSLAM_OPENCV_HEADERS)
# The Ceres part: every header that includes <ceres/...> (directly or through another), and
# everything under ceres/.
mlpslam_files_needing(MLPSLAM_CERES_HEADERS BASE_DIR ${PROJECT_SOURCE_DIR}/include
                      MARKER "^ceres/" FILES ${MLPSLAM_ALL_HEADERS})
file(GLOB_RECURSE MLPSLAM_CERES_DIR_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/mlpslam/ceres/*.hpp)
list(APPEND MLPSLAM_CERES_HEADERS ${MLPSLAM_CERES_DIR_HEADERS})
list(REMOVE_DUPLICATES MLPSLAM_CERES_HEADERS)
set(MLPSLAM_CORE_HEADERS ${MLPSLAM_ALL_HEADERS})
list(REMOVE_ITEM MLPSLAM_CORE_HEADERS ${MLPSLAM_OPENCV_HEADERS} ${MLPSLAM_LIBSVM_HEADERS} ${MLPSLAM_CERES_HEADERS})
list(REMOVE_ITEM MLPSLAM_LIBSVM_HEADERS ${MLPSLAM_OPENCV_HEADERS})
list(REMOVE_ITEM MLPSLAM_CERES_HEADERS ${MLPSLAM_OPENCV_HEADERS})
# The include names of the optional headers (the tests and benchmarks are sorted by them).
foreach(part OPENCV LIBSVM CERES)
  set(MLPSLAM_${part}_HEADER_NAMES)
  foreach(h IN LISTS MLPSLAM_${part}_HEADERS)
    file(RELATIVE_PATH name ${PROJECT_SOURCE_DIR}/include ${h})
    list(APPEND MLPSLAM_${part}_HEADER_NAMES ${name})
  endforeach()
endforeach()

# ---- the core: header-only, Eigen only ------------------------------------------------------
add_library(mlpslam INTERFACE)
add_library(mlpslam::mlpslam ALIAS mlpslam)
target_sources(mlpslam INTERFACE FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include FILES ${MLPSLAM_CORE_HEADERS})
target_compile_features(mlpslam INTERFACE cxx_std_20)
target_link_libraries(mlpslam INTERFACE Eigen3::Eigen)

# ---- the OpenCV part: KITTI loaders, the stereo ORB frontend (optional; pugixml for tracklets) --
include(mlpslamOpenCV)
mlpslam_find_opencv(MLPSLAM_HAVE_OPENCV)
find_package(pugixml QUIET)
set(MLPSLAM_OPENCV_WITH_PUGIXML OFF)
if(MLPSLAM_HAVE_OPENCV)
  add_library(mlpslam_opencv INTERFACE)
  add_library(mlpslam::opencv ALIAS mlpslam_opencv)
  set_target_properties(mlpslam_opencv PROPERTIES EXPORT_NAME opencv)
  target_sources(mlpslam_opencv INTERFACE FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include
                                          FILES ${MLPSLAM_OPENCV_HEADERS})
  find_package(Threads REQUIRED)  # StereoOrbFrontend extracts the right image on a second thread
  target_link_libraries(mlpslam_opencv INTERFACE mlpslam mlpslam::opencv_libraries Threads::Threads)
  if(TARGET pugixml::pugixml)
    target_link_libraries(mlpslam_opencv INTERFACE pugixml::pugixml)
    set(MLPSLAM_OPENCV_WITH_PUGIXML ON)
  else()
    message(STATUS "mlpslam: pugixml not found: mlpslam::opencv without it (kitti/tracklets.hpp needs it)")
  endif()
else()
  message(STATUS "mlpslam: OpenCV not found: no mlpslam::opencv")
endif()

# ---- the libsvm baseline: svm.hpp (optional) ----------------------------------------------------
include(mlpslamLibsvm)
mlpslam_find_libsvm(MLPSLAM_HAVE_LIBSVM)
if(MLPSLAM_HAVE_LIBSVM)
  add_library(mlpslam_libsvm INTERFACE)
  add_library(mlpslam::libsvm ALIAS mlpslam_libsvm)
  set_target_properties(mlpslam_libsvm PROPERTIES EXPORT_NAME libsvm)
  target_sources(mlpslam_libsvm INTERFACE FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include
                                          FILES ${MLPSLAM_LIBSVM_HEADERS})
  target_link_libraries(mlpslam_libsvm INTERFACE mlpslam mlpslam::libsvm_library)
else()
  message(STATUS "mlpslam: libsvm not found: no mlpslam::libsvm")
endif()

# ---- the Ceres part: local bundle adjustment, mlpslam/ceres/ (optional) ---------------------------
# Debian's libceres-dev exports Ceres::ceres (static, with glog, SuiteSparse, CXSparse and LAPACK).
set(MLPSLAM_HAVE_CERES OFF)
if(MLPSLAM_WITH_CERES)
  find_package(Ceres QUIET)
  if(TARGET Ceres::ceres)
    set(MLPSLAM_HAVE_CERES ON)
  else()
    message(STATUS "mlpslam: Ceres not found: no mlpslam::ceres (apt-get install libceres-dev)")
  endif()
else()
  message(STATUS "mlpslam: MLPSLAM_WITH_CERES is OFF: no mlpslam::ceres")
endif()
if(MLPSLAM_HAVE_CERES)
  add_library(mlpslam_ceres INTERFACE)
  add_library(mlpslam::ceres ALIAS mlpslam_ceres)
  set_target_properties(mlpslam_ceres PROPERTIES EXPORT_NAME ceres)
  target_sources(mlpslam_ceres INTERFACE FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}/include
                                         FILES ${MLPSLAM_CERES_HEADERS})
  target_link_libraries(mlpslam_ceres INTERFACE mlpslam Ceres::ceres)
endif()

# ---- the project's own targets ---------------------------------------------------------------
if(MLPSLAM_BUILD_TESTS OR MLPSLAM_BUILD_BENCHMARKS OR MLPSLAM_BUILD_TOOLS)
  include(mlpslamDevelopment)
endif()
# The command line, the examples and the tests that use them need OpenCV; the core tests do not.
if(MLPSLAM_HAVE_OPENCV AND (MLPSLAM_BUILD_TOOLS OR MLPSLAM_BUILD_TESTS))
  add_subdirectory(tools)
elseif(MLPSLAM_BUILD_TOOLS)
  message(STATUS "mlpslam: OpenCV not found: skipping the mlpslam command line and the examples "
                 "(apt-get install libopencv-core-dev libopencv-imgproc-dev libopencv-features2d-dev libopencv-imgcodecs-dev)")
endif()
if(MLPSLAM_BUILD_TOOLS AND MLPSLAM_HAVE_OPENCV)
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
  # Each optional part has its own export set: the package config loads it only when the
  # consumer has its dependency, so a consumer without OpenCV or libsvm still gets mlpslam::mlpslam.
  if(TARGET mlpslam_opencv)
    install(TARGETS mlpslam_opencv EXPORT mlpslamOpenCVTargets FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT mlpslamOpenCVTargets NAMESPACE mlpslam:: DESTINATION ${MLPSLAM_CMAKE_DIR})
  endif()
  if(TARGET mlpslam_libsvm)
    install(TARGETS mlpslam_libsvm EXPORT mlpslamLibsvmTargets FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT mlpslamLibsvmTargets NAMESPACE mlpslam:: DESTINATION ${MLPSLAM_CMAKE_DIR})
  endif()
  if(TARGET mlpslam_ceres)
    install(TARGETS mlpslam_ceres EXPORT mlpslamCeresTargets FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT mlpslamCeresTargets NAMESPACE mlpslam:: DESTINATION ${MLPSLAM_CMAKE_DIR})
  endif()
  configure_package_config_file(cmake/mlpslamConfig.cmake.in ${PROJECT_BINARY_DIR}/mlpslamConfig.cmake
                                INSTALL_DESTINATION ${MLPSLAM_CMAKE_DIR})
  # Header-only and architecture-independent: any pointer size may use the package.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/mlpslamConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/mlpslamConfig.cmake ${PROJECT_BINARY_DIR}/mlpslamConfigVersion.cmake
                cmake/mlpslamOpenCV.cmake cmake/mlpslamLibsvm.cmake DESTINATION ${MLPSLAM_CMAKE_DIR})
endif()
