# Finds what the Python module needs: Debian's /usr/bin/python3 (not an interpreter that comes
# first on PATH, such as a pyenv shim), its headers, and pybind11's CMake package. Sets
# PLATOON_PYTHON_FOUND, the default of PLATOON_BUILD_PYTHON.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter for the module")
endif()
find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(PLATOON_PYTHON_FOUND ON)
else()
  set(PLATOON_PYTHON_FOUND OFF)
endif()
if(PLATOON_PYTHON_FOUND)
  message(STATUS "Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 "
                 "${pybind11_VERSION}")
else()
  message(STATUS "Python module: not built (needs python3-dev and pybind11-dev)")
endif()
