# Installs mlpslam into a scratch prefix, then configures, builds and runs a consumer project
# that finds it with find_package(mlpslam). Tests, tools and benchmarks are off in that build.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
run_step(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/lib -G ${GENERATOR} -DMLPSLAM_BUILD_TESTS=OFF
         -DMLPSLAM_BUILD_TOOLS=OFF -DMLPSLAM_BUILD_BENCHMARKS=OFF -DMLPSLAM_INSTALL=ON
         -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
run_step(${CMAKE_COMMAND} --install ${WORK_DIR}/lib)
run_step(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/consumer -G ${GENERATOR}
         -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
run_step(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)
run_step(${WORK_DIR}/consumer/consumer)
# The installing build found OpenCV (this test runs in a tree with the tools), so the package
# must hand mlpslam::opencv to the consumer as well, with its headers installed.
if(NOT EXISTS ${WORK_DIR}/consumer/consumer_opencv)
  message(FATAL_ERROR "the installed package did not define mlpslam::opencv")
endif()
run_step(${WORK_DIR}/consumer/consumer_opencv)
# Likewise mlpslam::ceres when the installing build had Ceres (EXPECT_CERES, from tests/CMakeLists.txt).
if(EXPECT_CERES)
  if(NOT EXISTS ${WORK_DIR}/consumer/consumer_ceres)
    message(FATAL_ERROR "the installed package did not define mlpslam::ceres")
  endif()
  run_step(${WORK_DIR}/consumer/consumer_ceres)
  if(NOT EXISTS ${WORK_DIR}/prefix/include/mlpslam/ceres/local_ba.hpp)
    message(FATAL_ERROR "mlpslam/ceres/local_ba.hpp was not installed")
  endif()
endif()
foreach(header mlpslam/opencv/image.hpp mlpslam/kitti/tracklets.hpp mlpslam/baselines/svm.hpp)
  if(NOT EXISTS ${WORK_DIR}/prefix/include/${header})
    message(FATAL_ERROR "${header} was not installed")
  endif()
endforeach()
if(NOT EXISTS ${WORK_DIR}/prefix/include/mlpslam/mlpslam.hpp)
  message(FATAL_ERROR "headers were not installed")
endif()
message(STATUS "consumer built and ran against the installed package")
