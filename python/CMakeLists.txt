# The Python package `supertwist`: the pybind11 extension `_supertwist` plus the
# pure-Python modules, assembled in ${CMAKE_CURRENT_BINARY_DIR}/supertwist so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import supertwist"
# works straight from the build tree.
#
# We build against Debian's interpreter (/usr/bin/python3, which has numpy and matplotlib), never
# whatever python3 comes first in PATH (pyenv shims): Python_EXECUTABLE defaults to it and
# PYBIND11_FINDPYTHON makes pybind11 use FindPython with that executable.
set(SUPERTWIST_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "Interpreter the Python module is built for and the tests and `supertwist plot` run with")
if(NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE ${SUPERTWIST_PYTHON_EXECUTABLE} CACHE FILEPATH "Python interpreter (Debian's)")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)  # overrides are merged into a scenario's YAML tree

set(_pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/supertwist)

pybind11_add_module(supertwist_python MODULE NO_EXTRAS  # no LTO: faster links, no false -Wrestrict from GCC 12
  src/module.cpp
  src/bind_control.cpp
  src/bind_experiment.cpp)
set_target_properties(supertwist_python PROPERTIES
  OUTPUT_NAME _supertwist
  LIBRARY_OUTPUT_DIRECTORY ${_pkg_dir})
target_link_libraries(supertwist_python PRIVATE supertwist::experiment yaml-cpp)
target_compile_definitions(supertwist_python PRIVATE SUPERTWIST_VERSION="${PROJECT_VERSION}")

# Pure-Python files, copied next to the extension at build time (re-copied when they change).
set(_py_files __init__.py results.py plot.py campaign_plot.py observer_figure.py replay_plot.py)
set(_py_outputs "")
foreach(f ${_py_files})
  add_custom_command(OUTPUT ${_pkg_dir}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/supertwist/${f} ${_pkg_dir}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/supertwist/${f}
    COMMENT "Copying supertwist/${f} into the build tree")
  list(APPEND _py_outputs ${_pkg_dir}/${f})
endforeach()
add_custom_target(supertwist_python_files ALL DEPENDS ${_py_outputs})
add_dependencies(supertwist_python supertwist_python_files)

# Install: <prefix>/lib/python3.X/dist-packages/supertwist, which Debian's python3 searches for
# the /usr/local prefix (override with -DSUPERTWIST_PYTHON_INSTALL_DIR=... for other layouts).
set(SUPERTWIST_PYTHON_INSTALL_DIR
    lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Install directory of the supertwist Python package, relative to the prefix")
set(SUPERTWIST_PYTHON_INSTALL_DIR ${SUPERTWIST_PYTHON_INSTALL_DIR} PARENT_SCOPE)
install(TARGETS supertwist_python LIBRARY DESTINATION ${SUPERTWIST_PYTHON_INSTALL_DIR}/supertwist)
foreach(f ${_py_files})
  install(FILES supertwist/${f} DESTINATION ${SUPERTWIST_PYTHON_INSTALL_DIR}/supertwist)
endforeach()

if(SUPERTWIST_BUILD_TESTS)
  add_test(NAME python.pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(_env "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
  if(SUPERTWIST_BUILD_APPS)  # the target is defined later (apps/); the genex resolves at generate time
    list(APPEND _env "SUPERTWIST_CLI=$<TARGET_FILE:supertwist_cli>")
  endif()
  list(APPEND _env "SUPERTWIST_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(SUPERTWIST_SANITIZE MATCHES "address")
    # The sanitized module is loaded into an uninstrumented python3: the ASan runtime must come
    # first (preloaded), and libstdc++ with it, or ASan cannot find the real __cxa_throw (python3
    # does not link libstdc++; it arrives later with the module). CPython's own allocations at
    # exit are not ours: no leak check in this process.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE _libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE _libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND _env "LD_PRELOAD=${_libasan}:${_libstdcxx}" "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  # About 80 s in a plain build; the sanitizers make the module's flights several times slower.
  if(SUPERTWIST_SANITIZE)
    set(_python_timeout 900)
  else()
    set(_python_timeout 300)
  endif()
  set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${_env}" LABELS "python"
                       TIMEOUT ${_python_timeout})
endif()
