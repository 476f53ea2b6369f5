# Configures the project in a scratch tree with OpenCV and Ceres disabled, as on a machine without
# them, and checks that the configure succeeds, says what it skips and generates no target that
# needs either; then builds mlpslam_core_tests from one core test file (-O0, to stay quick) and runs it.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(run_step out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(${out_var} "${out}${err}" PARENT_SCOPE)
endfunction()
run_step(configure ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
         -DCMAKE_BUILD_TYPE= -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DMLPSLAM_INSTALL=OFF
         -DMLPSLAM_CORE_TEST_FILTER=/test_depth_filter\\.cpp$)
foreach(expected "OpenCV not found: skipping the mlpslam command line"
                 "OpenCV not found: only mlpslam_core_tests"
                 "OpenCV not found: skipping bench_frontend.cpp"
                 "Ceres not found: no mlpslam::ceres"
                 "Ceres not found: skipping bench_local_ba.cpp")
  string(FIND "${configure}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the configure without OpenCV did not say \"${expected}\":\n${configure}")
  endif()
endforeach()
if(NOT configure MATCHES "Ceres not found: skipping [^\n]*test_local_ba\\.cpp")
  message(FATAL_ERROR "the configure without OpenCV did not say it skips test_local_ba.cpp for lack of Ceres:\n${configure}")
endif()
run_step(targets ${CMAKE_COMMAND} --build ${WORK_DIR}/build --target help)
if(NOT targets MATCHES "mlpslam_core_tests")
  message(FATAL_ERROR "no mlpslam_core_tests target without OpenCV:\n${targets}")
endif()
if(targets MATCHES "mlpslam_tests([^_]|$)|mlpslam_cli|example_|bench_frontend|bench_pipeline")
  message(FATAL_ERROR "targets that need OpenCV were generated without it:\n${targets}")
endif()
if(targets MATCHES "mlpslam_ceres|bench_local_ba")
  message(FATAL_ERROR "targets that need Ceres were generated without it:\n${targets}")
endif()
run_step(ignored ${CMAKE_COMMAND} --build ${WORK_DIR}/build --target mlpslam_core_tests)
run_step(ran ${WORK_DIR}/build/tests/mlpslam_core_tests)
message(STATUS "configure without OpenCV works; mlpslam_core_tests built and ran:\n${ran}")
