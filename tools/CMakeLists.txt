# The mlpslam command line. Each subcommand lives in its own cmd_*.cpp and registers itself
# (cli.hpp), so a new command is a new file. The commands are an OBJECT library so that the
# tests link the same code in-process.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml REQUIRED)

file(GLOB MLPSLAM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mlpslam/*.cpp)
list(REMOVE_ITEM MLPSLAM_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mlpslam/main.cpp)
add_library(mlpslam_cli OBJECT ${MLPSLAM_CLI_SOURCES})
target_include_directories(mlpslam_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mlpslam_cli PUBLIC mlpslam::opencv mlpslam_development CLI11::CLI11 nlohmann_json::nlohmann_json
                                         pugixml::pugixml)
if(MLPSLAM_HAVE_CERES)
  target_link_libraries(mlpslam_cli PUBLIC mlpslam::ceres)
  target_compile_definitions(mlpslam_cli PUBLIC MLPSLAM_HAVE_CERES=1)
endif()
if(MLPSLAM_HAVE_LIBSVM)
  target_link_libraries(mlpslam_cli PUBLIC mlpslam::libsvm)
  target_compile_definitions(mlpslam_cli PUBLIC MLPSLAM_HAVE_LIBSVM=1)
endif()

add_executable(mlpslam_cli_main mlpslam/main.cpp)
set_target_properties(mlpslam_cli_main PROPERTIES OUTPUT_NAME mlpslam RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(mlpslam_cli_main PRIVATE mlpslam_cli)
if(MLPSLAM_INSTALL)
  install(TARGETS mlpslam_cli_main RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
