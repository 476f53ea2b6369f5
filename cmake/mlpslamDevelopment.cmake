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
