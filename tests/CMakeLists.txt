# One Catch2 executable holds every test_*.cpp; ctest lists each test case.
find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB MLPSLAM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(mlpslam_tests main.cpp ${MLPSLAM_TEST_SOURCES})
target_link_libraries(mlpslam_tests PRIVATE mlpslam_cli Catch2::Catch2)
target_include_directories(mlpslam_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mlpslam_tests PRIVATE MLPSLAM_CLI_PATH="$<TARGET_FILE:mlpslam_cli_main>")
add_dependencies(mlpslam_tests mlpslam_cli_main)

# Tests tagged [slow] (whole-drive work) are left out of the sanitizer build; "~[.]" keeps the
# hidden manual cases out too (Catch2 includes them as soon as any test spec is given).
if(MLPSLAM_SANITIZE)
  catch_discover_tests(mlpslam_tests TEST_SPEC "~[slow]~[.]" PROPERTIES TIMEOUT 900)
else()
  catch_discover_tests(mlpslam_tests PROPERTIES TIMEOUT 900)
endif()

if(NOT EIGEN3_INCLUDE_DIR)
  get_target_property(EIGEN3_INCLUDE_DIR Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
endif()
# The core headers compile with nothing but Eigen on the include path (the "copy include/mlpslam/" use).
add_test(NAME core_headers_need_only_eigen
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/include -I${EIGEN3_INCLUDE_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer/only_eigen.cpp)

# A throwaway consumer project builds against the installed package through find_package.
add_test(NAME installed_package_find_package
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
                 -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(installed_package_find_package PROPERTIES TIMEOUT 600)
