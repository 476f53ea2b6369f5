# One Google Benchmark program per bench_*.cpp.
find_package(benchmark REQUIRED)
file(GLOB MLPSLAM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(NOT MLPSLAM_HAVE_OPENCV)
  mlpslam_files_needing(MLPSLAM_BENCH_OPENCV BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR} MARKER "^(opencv2/|pugixml)"
                        KNOWN ${MLPSLAM_OPENCV_HEADER_NAMES} FILES ${MLPSLAM_BENCH_SOURCES})
  if(MLPSLAM_BENCH_OPENCV)
    list(REMOVE_ITEM MLPSLAM_BENCH_SOURCES ${MLPSLAM_BENCH_OPENCV})
    list(TRANSFORM MLPSLAM_BENCH_OPENCV REPLACE ".*/" "")
    list(JOIN MLPSLAM_BENCH_OPENCV " " _names)
    message(STATUS "mlpslam: OpenCV not found: skipping ${_names}")
  endif()
endif()
# The programs that need the Ceres part (bench_local_ba): built only with it, and linked with it.
mlpslam_files_needing(MLPSLAM_BENCH_CERES BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR} MARKER "^ceres/"
                      KNOWN ${MLPSLAM_CERES_HEADER_NAMES} FILES ${MLPSLAM_BENCH_SOURCES})
if(MLPSLAM_BENCH_CERES AND NOT MLPSLAM_HAVE_CERES)
  list(REMOVE_ITEM MLPSLAM_BENCH_SOURCES ${MLPSLAM_BENCH_CERES})
  list(TRANSFORM MLPSLAM_BENCH_CERES REPLACE ".*/" "" OUTPUT_VARIABLE _names)
  list(JOIN _names " " _names)
  message(STATUS "mlpslam: Ceres not found: skipping ${_names}")
endif()
foreach(src IN LISTS MLPSLAM_BENCH_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mlpslam mlpslam_development benchmark::benchmark)
  if(TARGET mlpslam::opencv)
    target_link_libraries(${name} PRIVATE mlpslam::opencv)
  endif()
  if(src IN_LIST MLPSLAM_BENCH_CERES)
    target_link_libraries(${name} PRIVATE mlpslam::ceres)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

# bench_mlp's Eigen reference built a second time for AVX2+FMA, in a shared library with hidden
# visibility so that its Eigen instantiations never replace (or get replaced by) the plain ones.
if(TARGET bench_mlp)
  add_library(mlpslam_bench_eigen_avx2 SHARED mlp_eigen_avx2.cpp)
  target_link_libraries(mlpslam_bench_eigen_avx2 PRIVATE mlpslam mlpslam_development)
  target_compile_options(mlpslam_bench_eigen_avx2 PRIVATE -mavx2 -mfma)
  set_target_properties(mlpslam_bench_eigen_avx2 PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                                           LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_link_libraries(bench_mlp PRIVATE mlpslam_bench_eigen_avx2)
  # And with -march=native: the strongest Eigen build for this machine (a bench_mlp built here is
  # run here; the library is not installed).
  add_library(mlpslam_bench_eigen_native SHARED mlp_eigen_native.cpp)
  target_link_libraries(mlpslam_bench_eigen_native PRIVATE mlpslam mlpslam_development)
  # GCC 12 flags Eigen's AVX-512 packets (its _mm512_undefined_ps, GCC bug 105593) as maybe-uninitialized.
  target_compile_options(mlpslam_bench_eigen_native PRIVATE -march=native $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  set_target_properties(mlpslam_bench_eigen_native PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                                                             LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_link_libraries(bench_mlp PRIVATE mlpslam_bench_eigen_native)
endif()
