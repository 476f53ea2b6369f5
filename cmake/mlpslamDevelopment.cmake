# Settings for the project's own tests, benchmarks and tools (never put on the consumable targets).
add_library(mlpslam_development INTERFACE)
target_compile_options(mlpslam_development INTERFACE -Wall -Wextra -Wpedantic)
if(MLPSLAM_SANITIZE)
  target_compile_options(mlpslam_development INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                       -fno-sanitize-recover=undefined
                                                       # GCC 12 reports false maybe-uninitialized in
                                                       # <regex> (used by Catch2 and CLI11) under ASan.
                                                       -Wno-maybe-uninitialized)
  target_link_options(mlpslam_development INTERFACE -fsanitize=address,undefined)
endif()
# Where the shared real data and the committed derived data live.
get_filename_component(MLPSLAM_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
target_compile_definitions(mlpslam_development INTERFACE
  MLPSLAM_SHARED_DATA_DIR="${MLPSLAM_SHARED_DATA_DIR}"
  MLPSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pugixml REQUIRED)
find_library(MLPSLAM_LIBSVM_LIBRARY svm)
find_path(MLPSLAM_LIBSVM_INCLUDE_DIR svm.h PATH_SUFFIXES libsvm)
if(MLPSLAM_LIBSVM_LIBRARY AND MLPSLAM_LIBSVM_INCLUDE_DIR AND NOT TARGET mlpslam::libsvm)
  add_library(mlpslam::libsvm UNKNOWN IMPORTED)
  set_target_properties(mlpslam::libsvm PROPERTIES IMPORTED_LOCATION ${MLPSLAM_LIBSVM_LIBRARY}
                                                   INTERFACE_INCLUDE_DIRECTORIES ${MLPSLAM_LIBSVM_INCLUDE_DIR})
endif()
