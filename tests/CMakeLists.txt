# Catch2 executables, each test file compiled once:
#   mlpslam_core_tests   the files that need only the core (Eigen) and Catch2: always built;
#   mlpslam_ceres_tests  the files that need the Ceres part (mlpslam/ceres/) but not OpenCV: built with Ceres;
#   mlpslam_tests        the rest (OpenCV, KITTI, libsvm, the command line): built with OpenCV (and
#                        linked with mlpslam::ceres when one of its files needs Ceres too).
# A file is sorted by its #include lines (cmake/mlpslamHeaderParts.cmake). ctest lists each test case.
find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB MLPSLAM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
file(GLOB MLPSLAM_TEST_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
mlpslam_files_needing(MLPSLAM_FULL_TEST_FILES BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
                      MARKER "^(opencv2/|pugixml|nlohmann/|CLI/|(libsvm/)?svm\\.h$|mlpslam/cli\\.hpp$)"
                      KNOWN ${MLPSLAM_OPENCV_HEADER_NAMES} ${MLPSLAM_LIBSVM_HEADER_NAMES}
                      FILES ${MLPSLAM_TEST_SOURCES} ${MLPSLAM_TEST_HEADERS})
set(MLPSLAM_FULL_TEST_SOURCES ${MLPSLAM_FULL_TEST_FILES})
list(FILTER MLPSLAM_FULL_TEST_SOURCES INCLUDE REGEX "\\.cpp$")
mlpslam_files_needing(MLPSLAM_CERES_TEST_FILES BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR} MARKER "^ceres/"
                      KNOWN ${MLPSLAM_CERES_HEADER_NAMES} FILES ${MLPSLAM_TEST_SOURCES} ${MLPSLAM_TEST_HEADERS})
list(FILTER MLPSLAM_CERES_TEST_FILES INCLUDE REGEX "\\.cpp$")
set(MLPSLAM_CORE_TEST_SOURCES ${MLPSLAM_TEST_SOURCES})
if(MLPSLAM_FULL_TEST_SOURCES OR MLPSLAM_CERES_TEST_FILES)
  list(REMOVE_ITEM MLPSLAM_CORE_TEST_SOURCES ${MLPSLAM_FULL_TEST_SOURCES} ${MLPSLAM_CERES_TEST_FILES})
endif()
# Ceres-only files get their own executable; files needing both stay in mlpslam_tests.
set(MLPSLAM_CERES_TEST_SOURCES ${MLPSLAM_CERES_TEST_FILES})
set(MLPSLAM_FULL_CERES_TEST_SOURCES ${MLPSLAM_CERES_TEST_FILES})
if(MLPSLAM_FULL_TEST_SOURCES AND MLPSLAM_CERES_TEST_SOURCES)
  list(REMOVE_ITEM MLPSLAM_CERES_TEST_SOURCES ${MLPSLAM_FULL_TEST_SOURCES})
endif()
if(MLPSLAM_CERES_TEST_SOURCES AND MLPSLAM_FULL_CERES_TEST_SOURCES)
  list(REMOVE_ITEM MLPSLAM_FULL_CERES_TEST_SOURCES ${MLPSLAM_CERES_TEST_SOURCES})
endif()
if(NOT MLPSLAM_HAVE_CERES AND MLPSLAM_CERES_TEST_FILES)
  if(MLPSLAM_FULL_CERES_TEST_SOURCES)
    list(REMOVE_ITEM MLPSLAM_FULL_TEST_SOURCES ${MLPSLAM_FULL_CERES_TEST_SOURCES})
  endif()
  list(TRANSFORM MLPSLAM_CERES_TEST_FILES REPLACE ".*/" "" OUTPUT_VARIABLE _names)
  list(JOIN _names " " _names)
  message(STATUS "mlpslam: Ceres not found: skipping ${_names}")
endif()
# Only the core test files whose name matches this regex (the configure-without-OpenCV check
# below builds one file this way; empty: all of them).
set(MLPSLAM_CORE_TEST_FILTER "" CACHE STRING "Regex: build only the matching core test files")
if(MLPSLAM_CORE_TEST_FILTER)
  list(FILTER MLPSLAM_CORE_TEST_SOURCES INCLUDE REGEX "${MLPSLAM_CORE_TEST_FILTER}")
endif()

# Catch2's main (with --skip-unless-cpu) compiled once for both executables.
add_library(mlpslam_test_main OBJECT main.cpp)
target_link_libraries(mlpslam_test_main PUBLIC mlpslam mlpslam_development Catch2::Catch2)

add_executable(mlpslam_core_tests ${MLPSLAM_CORE_TEST_SOURCES})
target_link_libraries(mlpslam_core_tests PRIVATE mlpslam_test_main mlpslam mlpslam_development Catch2::Catch2)
target_include_directories(mlpslam_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(MLPSLAM_TEST_TARGETS mlpslam_core_tests)

if(MLPSLAM_HAVE_CERES AND MLPSLAM_CERES_TEST_SOURCES)
  add_executable(mlpslam_ceres_tests ${MLPSLAM_CERES_TEST_SOURCES})
  target_link_libraries(mlpslam_ceres_tests PRIVATE mlpslam_test_main mlpslam::ceres mlpslam_development Catch2::Catch2)
  target_include_directories(mlpslam_ceres_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  list(APPEND MLPSLAM_TEST_TARGETS mlpslam_ceres_tests)
endif()

if(MLPSLAM_HAVE_OPENCV)
  add_executable(mlpslam_tests ${MLPSLAM_FULL_TEST_SOURCES})
  target_link_libraries(mlpslam_tests PRIVATE mlpslam_test_main mlpslam_cli Catch2::Catch2)
  target_include_directories(mlpslam_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(mlpslam_tests PRIVATE MLPSLAM_CLI_PATH="$<TARGET_FILE:mlpslam_cli_main>")
  # the ORB-SLAM2 adapter and filters of examples/orbslam2/, compiled against stand-ins of
  # ORB-SLAM2's headers (tests/orbslam2_standin/)
  target_sources(mlpslam_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples/orbslam2/orbslam2_hooks.cpp)
  set_property(SOURCE test_frontend_adapter.cpp test_orbslam2_filters.cpp
               ${PROJECT_SOURCE_DIR}/examples/orbslam2/orbslam2_hooks.cpp APPEND PROPERTY INCLUDE_DIRECTORIES
               ${PROJECT_SOURCE_DIR}/examples/orbslam2 ${CMAKE_CURRENT_SOURCE_DIR}/orbslam2_standin)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/examples/orbslam2/orbslam2_hooks.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  add_dependencies(mlpslam_tests mlpslam_cli_main)
  if(MLPSLAM_HAVE_CERES AND MLPSLAM_FULL_CERES_TEST_SOURCES)
    target_link_libraries(mlpslam_tests PRIVATE mlpslam::ceres)
  endif()
  list(APPEND MLPSLAM_TEST_TARGETS mlpslam_tests)
else()
  list(TRANSFORM MLPSLAM_FULL_TEST_SOURCES REPLACE ".*/" "" OUTPUT_VARIABLE _names)
  list(JOIN _names " " _names)
  message(STATUS "mlpslam: OpenCV not found: only mlpslam_core_tests; skipping ${_names}")
endif()
# Precompiled headers: Catch2, Eigen and the standard headers most test files include (and for
# mlpslam_tests OpenCV and nlohmann/json), compiled once per executable instead of once per test
# file. Third-party headers only, so a test file still has to include what it uses from mlpslam.
# The Ceres test files are left out: glog's CHECK (through Ceres) must come before Catch2's.
if(MLPSLAM_CERES_TEST_FILES)
  set_source_files_properties(${MLPSLAM_CERES_TEST_FILES} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()
set(MLPSLAM_TEST_PCH <catch2/catch.hpp> <Eigen/Core> <Eigen/Geometry> <algorithm> <cmath> <filesystem> <fstream>
                     <limits> <sstream> <string> <vector>)
if(NOT MLPSLAM_CORE_TEST_FILTER)
  target_precompile_headers(mlpslam_core_tests PRIVATE ${MLPSLAM_TEST_PCH})
endif()
if(TARGET mlpslam_tests)
  target_precompile_headers(mlpslam_tests PRIVATE ${MLPSLAM_TEST_PCH} <opencv2/core.hpp> <nlohmann/json.hpp>)
endif()

# One target that builds every test executable there is (the sanitize build preset uses it).
add_custom_target(mlpslam_all_tests)
add_dependencies(mlpslam_all_tests ${MLPSLAM_TEST_TARGETS})

# Tests tagged [slow] (whole-drive work) are left out of the sanitizer build; "~[.]" keeps the
# hidden manual cases out too (Catch2 includes them as soon as any test spec is given).
# Cases tagged [cpu-avx2] / [cpu-avx512] compare a SIMD backend with the scalar one: they get one
# ctest entry per instruction set that reports itself skipped (exit 77) when the CPU lacks it.
set(MLPSLAM_CPU_SPEC "~[cpu-avx2]~[cpu-avx512]")
# -w NoTests: a registered name that matches no test case fails instead of passing empty. Test
# names must not hold ';' (CMake splits the name there); commas are escaped by the discovery.
foreach(exe IN LISTS MLPSLAM_TEST_TARGETS)
  if(MLPSLAM_SANITIZE)
    catch_discover_tests(${exe} TEST_SPEC "~[slow]~[.]${MLPSLAM_CPU_SPEC}" EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 900)
  else()
    catch_discover_tests(${exe} TEST_SPEC "~[.]${MLPSLAM_CPU_SPEC}" EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 900)
  endif()
endforeach()
foreach(isa avx2 avx512)
  add_test(NAME mlp_backend_${isa}_matches_scalar
           COMMAND mlpslam_core_tests --skip-unless-cpu ${isa} "[cpu-${isa}]")
  set_tests_properties(mlp_backend_${isa}_matches_scalar PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

if(NOT EIGEN3_INCLUDE_DIR)
  get_target_property(EIGEN3_INCLUDE_DIR Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
endif()
# The core headers compile with nothing but Eigen on the include path (the "copy include/mlpslam/" use).
add_test(NAME core_headers_need_only_eigen
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/include -I${EIGEN3_INCLUDE_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer/only_eigen.cpp)

# A configure with OpenCV and Ceres off succeeds, says what it skips, generates no target that needs them,
# and builds and runs a core test executable from one test file (test_depth_filter.cpp, through the
# umbrella header) at -O0: the full build of every core test file is mlpslam_core_tests above.
add_test(NAME core_tests_configure_without_opencv
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/no_opencv_work
                 -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_without_opencv.cmake)
set_tests_properties(core_tests_configure_without_opencv PROPERTIES TIMEOUT 600)

# A throwaway consumer project builds against the installed package through find_package.
add_test(NAME installed_package_find_package
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
                 -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -DEXPECT_CERES=${MLPSLAM_HAVE_CERES}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(installed_package_find_package PROPERTIES TIMEOUT 600)
