# MANIPCD_PYTHON=AUTO builds the Python module (python/) when pybind11 (Debian pybind11-dev) and
# the Python headers (python3-dev) are found, ON requires them, OFF never looks. Sanitizer and
# fuzzer builds leave it off under AUTO: an ASan/TSan-instrumented extension cannot be loaded
# into the uninstrumented /usr/bin/python3 without preloading the sanitizer runtime, so the
# Python tests run in the normal build only. MANIPCD_HAVE_PYTHON tells the rest of the build.
set(MANIPCD_PYTHON AUTO CACHE STRING "Build the Python module: AUTO (when pybind11 and Python headers are found), ON, OFF")
set_property(CACHE MANIPCD_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(MANIPCD_HAVE_PYTHON OFF)
set(_manipcd_python_wanted ${MANIPCD_PYTHON})
if(MANIPCD_PYTHON STREQUAL "AUTO" AND (NOT MANIPCD_SANITIZE STREQUAL "" OR MANIPCD_BUILD_FUZZERS))
  message(STATUS "manipcd: Python module off in a sanitizer build (set MANIPCD_PYTHON=ON to force)")
  set(_manipcd_python_wanted OFF)
endif()
# The module binds the tool's scenario, planning and rendering code: only with the tool.
if(NOT MANIPCD_BUILD_CLI)
  if(MANIPCD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "MANIPCD_PYTHON=ON needs MANIPCD_BUILD_CLI=ON")
  endif()
  set(_manipcd_python_wanted OFF)
endif()
if(NOT _manipcd_python_wanted STREQUAL "OFF")
  # Debian's own interpreter, not whichever python3 comes first on PATH (pyenv, conda): the
  # module must match the interpreter that Debian's python3-numpy and python3-pytest serve.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the module")
  endif()
  find_package(Python 3.9 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 QUIET CONFIG)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(MANIPCD_HAVE_PYTHON ON)
    message(STATUS "manipcd: Python module on (pybind11 ${pybind11_VERSION}, ${Python_EXECUTABLE} ${Python_VERSION})")
  elseif(_manipcd_python_wanted STREQUAL "ON")
    message(FATAL_ERROR "MANIPCD_PYTHON=ON but pybind11 or the Python headers are missing "
                        "(Debian: apt install pybind11-dev python3-dev)")
  else()
    message(STATUS "manipcd: pybind11 or Python headers not found, building without the Python module")
  endif()
endif()
# The module goes into one directory of the build tree (PYTHONPATH=build/python) and, installed,
# into the dist-packages directory Debian's python3 searches for that prefix: /usr uses
# lib/python3/dist-packages, any other prefix (/usr/local) lib/python3.X/dist-packages.
set(MANIPCD_PYTHON_BUILD_DIR ${CMAKE_BINARY_DIR}/python)
if(MANIPCD_HAVE_PYTHON AND NOT DEFINED MANIPCD_PYTHON_INSTALL_DIR)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(_manipcd_py_dir lib/python3/dist-packages)
  else()
    set(_manipcd_py_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
  endif()
  set(MANIPCD_PYTHON_INSTALL_DIR ${_manipcd_py_dir} CACHE STRING
      "Install directory of the Python module, relative to CMAKE_INSTALL_PREFIX")
endif()
