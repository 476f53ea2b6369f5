# One executable per example here. examples/orbslam2/ builds against ORB-SLAM2 and is built by
# scripts/orbslam2_host.sh, not by this tree.
file(GLOB MLPSLAM_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS MLPSLAM_EXAMPLE_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE mlpslam::opencv mlpslam_development pugixml::pugixml)
endforeach()
