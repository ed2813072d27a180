# Installs the build tree into a scratch prefix, then configures, builds and runs each consumer:
#  1. core, in an environment where yaml-cpp and nlohmann_json cannot be found (a user of the
#     controller alone needs Eigen only);
#  2. experiment, which finds its packages;
#  3. experiment where yaml-cpp cannot be found: find_package must fail, naming yaml-cpp;
#  4. mavlink, whose static library needs nettle (found by the package through pkg-config);
#  5. learn: the shipped PX4 log read (ulog) and the observer replayed on it.
# Invoked by ctest with -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=...
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
foreach(f include/supertwist/control/thrust_loss_observer.hpp lib/cmake/supertwist/supertwistConfig.cmake
          lib/cmake/supertwist/supertwist_coreTargets.cmake
          lib/cmake/supertwist/supertwist_experimentTargets.cmake lib/libsupertwist_control.a)
  if(NOT EXISTS ${WORK_DIR}/prefix/${f})
    message(FATAL_ERROR "installed package lacks ${f}")
  endif()
endforeach()

function(consumer name expect)
  set(dir ${WORK_DIR}/${name})
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install_consumer -B ${dir}
                          -G Ninja -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                          ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(expect STREQUAL "configure-fails")
    if(rc EQUAL 0)
      message(FATAL_ERROR "${name}: configure succeeded, expected find_package to fail")
    endif()
    if(NOT err MATCHES "yaml-cpp")
      message(FATAL_ERROR "${name}: the failure does not name yaml-cpp:\n${err}")
    endif()
    message(STATUS "${name}: find_package failed as expected, naming yaml-cpp")
    return()
  endif()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}: configure failed:\n${out}\n${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${dir} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}: build failed")
  endif()
  execute_process(COMMAND ${dir}/consumer RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name}: consumer returned ${rc}")
  endif()
endfunction()

consumer(core runs -DCONSUMER=core -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON
         -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)
consumer(experiment runs -DCONSUMER=experiment)
consumer(experiment_without_yaml configure-fails -DCONSUMER=experiment
         -DCMAKE_DISABLE_FIND_PACKAGE_yaml-cpp=ON)
consumer(mavlink runs -DCONSUMER=mavlink)
consumer(learn runs -DCONSUMER=learn -DFLIGHT_LOG=${SOURCE_DIR}/examples/logs/px4_sitl_hover.ulg)
