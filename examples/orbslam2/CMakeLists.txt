# run_orbslam2 against one ORB-SLAM2 tree (scripts/orbslam2_host.sh builds it twice):
#   cmake -S examples/orbslam2 -B BUILD -DORB_SLAM2_DIR=.../ORB_SLAM2 [-DMLPSLAM_ORBSLAM2_HOOKS=ON]
# With the hooks the tree must be the one the script put them into (its libORB_SLAM2 holds the
# filters); without, any ORB-SLAM2 build, untouched.
cmake_minimum_required(VERSION 3.16)
project(mlpslam_orbslam2 CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(ORB_SLAM2_DIR "" CACHE PATH "ORB-SLAM2 source tree, built (lib/libORB_SLAM2.so)")
option(MLPSLAM_ORBSLAM2_HOOKS "ORB_SLAM2_DIR carries mlpslam's hooks" OFF)
if(NOT EXISTS "${ORB_SLAM2_DIR}/lib/libORB_SLAM2.so")
  message(FATAL_ERROR "ORB_SLAM2_DIR=${ORB_SLAM2_DIR}: no lib/libORB_SLAM2.so (build ORB-SLAM2 first)")
endif()
get_filename_component(MLPSLAM_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc features2d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(pugixml REQUIRED)
add_executable(run_orbslam2 run_orbslam2.cpp)
target_include_directories(run_orbslam2 PRIVATE "${MLPSLAM_ROOT}/include" "${CMAKE_CURRENT_SOURCE_DIR}"
                           "${ORB_SLAM2_DIR}/include" "${ORB_SLAM2_DIR}")
target_link_libraries(run_orbslam2 PRIVATE "${ORB_SLAM2_DIR}/lib/libORB_SLAM2.so"
                      "${ORB_SLAM2_DIR}/Thirdparty/DBoW2/lib/libDBoW2.so" "${ORB_SLAM2_DIR}/Thirdparty/g2o/lib/libg2o.so"
                      ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json CLI11::CLI11 pugixml::pugixml Threads::Threads)
set_target_properties(run_orbslam2 PROPERTIES BUILD_RPATH "${ORB_SLAM2_DIR}/lib;${ORB_SLAM2_DIR}/Thirdparty/DBoW2/lib;${ORB_SLAM2_DIR}/Thirdparty/g2o/lib")
if(MLPSLAM_ORBSLAM2_HOOKS)
  target_compile_definitions(run_orbslam2 PRIVATE MLPSLAM_ORBSLAM2_HOOKS)
endif()
