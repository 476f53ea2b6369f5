# Included at the end of ORB-SLAM2's CMakeLists.txt by scripts/orbslam2_host.sh: builds mlpslam's
# hooks (orbslam2_hooks.cpp, C++20) into libORB_SLAM2 and lets ORB-SLAM2's own files find
# mlpslam_orbslam2_hooks.h. ORB-SLAM2's files keep their own flags (C++14).
get_filename_component(MLPSLAM_ROOT "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
target_sources(${PROJECT_NAME} PRIVATE "${CMAKE_CURRENT_LIST_DIR}/orbslam2_hooks.cpp")
set_source_files_properties("${CMAKE_CURRENT_LIST_DIR}/orbslam2_hooks.cpp" PROPERTIES COMPILE_OPTIONS "-std=c++20")
target_include_directories(${PROJECT_NAME} PRIVATE "${CMAKE_CURRENT_LIST_DIR}" "${MLPSLAM_ROOT}/include")
# the library's KITTI readers (tracklet XML) come with the hooks' headers
find_package(pugixml REQUIRED)
target_link_libraries(${PROJECT_NAME} pugixml::pugixml)  # ORB-SLAM2 uses the plain signature
