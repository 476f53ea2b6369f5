# mlpslam_find_libsvm(<result-var>)
# Finds libsvm (Debian: libsvm-dev, which ships no CMake config) and defines the imported target
# mlpslam::libsvm_library with its library and include directory.
# -DCMAKE_DISABLE_FIND_PACKAGE_libsvm=ON turns it off.
function(mlpslam_find_libsvm result)
  if(CMAKE_DISABLE_FIND_PACKAGE_libsvm)
    set(${result} OFF PARENT_SCOPE)
    return()
  endif()
  if(TARGET mlpslam::libsvm_library)
    set(${result} ON PARENT_SCOPE)
    return()
  endif()
  find_library(MLPSLAM_LIBSVM_LIBRARY svm)
  find_path(MLPSLAM_LIBSVM_INCLUDE_DIR svm.h PATH_SUFFIXES libsvm)
  if(NOT MLPSLAM_LIBSVM_LIBRARY OR NOT MLPSLAM_LIBSVM_INCLUDE_DIR)
    set(${result} OFF PARENT_SCOPE)
    return()
  endif()
  add_library(mlpslam::libsvm_library UNKNOWN IMPORTED GLOBAL)
  set_target_properties(mlpslam::libsvm_library PROPERTIES IMPORTED_LOCATION ${MLPSLAM_LIBSVM_LIBRARY}
                                                           INTERFACE_INCLUDE_DIRECTORIES ${MLPSLAM_LIBSVM_INCLUDE_DIR})
  set(${result} ON PARENT_SCOPE)
endfunction()
