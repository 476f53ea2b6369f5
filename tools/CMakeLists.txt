# The mlpslam command line. Each subcommand lives in its own cmd_*.cpp and registers itself
# (cli.hpp), so a new command is a new file. The commands are an OBJECT library so that the
# tests link the same code in-process.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml REQUIRED)

file(GLOB MLPSLAM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mlpslam/*.cpp)
list(REMOVE_ITEM MLPSLAM_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mlpslam/main.cpp)
add_library(mlpslam_cli OBJECT ${MLPSLAM_CLI_SOURCES})
target_include_directories(mlpslam_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The shipped default model (data/models/default.txt, rebuilt by scripts/train_default_model.sh)
# is embedded in the program at build time: `mlpslam run` and `mlpslam demo` use it when no
# --model is given, from any working directory and in an installed tree, with no path to find.
set(MLPSLAM_DEFAULT_MODEL ${PROJECT_SOURCE_DIR}/data/models/default.txt)
set(MLPSLAM_DEFAULT_MODEL_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/mlpslam/default_model_text.hpp)
add_custom_command(
  OUTPUT ${MLPSLAM_DEFAULT_MODEL_HEADER}
  COMMAND ${CMAKE_COMMAND} -DIN=${MLPSLAM_DEFAULT_MODEL} -DOUT=${MLPSLAM_DEFAULT_MODEL_HEADER}
          -DNAMESPACE=mlpslam::cli -DNAME=kDefaultModelText -P ${PROJECT_SOURCE_DIR}/cmake/mlpslamEmbedText.cmake
  DEPENDS ${MLPSLAM_DEFAULT_MODEL} ${PROJECT_SOURCE_DIR}/cmake/mlpslamEmbedText.cmake
  COMMENT "Embedding data/models/default.txt"
  VERBATIM)
add_custom_target(mlpslam_default_model DEPENDS ${MLPSLAM_DEFAULT_MODEL_HEADER})
add_dependencies(mlpslam_cli mlpslam_default_model)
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

# The third-party headers every command includes, compiled once for the command library.
target_precompile_headers(mlpslam_cli PRIVATE <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <nlohmann/json.hpp>
                                              <CLI/CLI.hpp> <filesystem> <string> <vector>)

add_executable(mlpslam_cli_main mlpslam/main.cpp)
set_target_properties(mlpslam_cli_main PROPERTIES OUTPUT_NAME mlpslam RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(mlpslam_cli_main PRIVATE mlpslam_cli)
if(MLPSLAM_INSTALL)
  include(GNUInstallDirs)
  install(TARGETS mlpslam_cli_main RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # the program carries the default model; the file is installed beside it for --model and for reading
  install(FILES ${MLPSLAM_DEFAULT_MODEL} ${PROJECT_SOURCE_DIR}/data/README.md
          DESTINATION ${CMAKE_INSTALL_DATADIR}/mlpslam/models)
endif()
