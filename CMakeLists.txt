cmake_minimum_required(VERSION 3.22)
project(platoon VERSION 0.2.0 LANGUAGES CXX)

# Tests and benchmarks default ON only when platoon is the top-level project, so that a parent
# project adding it with add_subdirectory() builds the library alone.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PLATOON_TOP_LEVEL ON)
else()
  set(PLATOON_TOP_LEVEL OFF)
endif()
option(PLATOON_BUILD_TESTS "Build the GoogleTest suite" ${PLATOON_TOP_LEVEL})
option(PLATOON_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PLATOON_TOP_LEVEL})
option(PLATOON_BUILD_APP "Build the platoon command line" ON)
option(PLATOON_BUILD_FUZZERS "Build the libFuzzer targets (clang; see fuzz/CMakeLists.txt)" OFF)
option(PLATOON_NATIVE "Optimize for the build machine's CPU (-march=native)" OFF)
include(python/PlatoonPython.cmake)
option(PLATOON_BUILD_PYTHON "Build the Python module (import platoon)" ${PLATOON_PYTHON_FOUND})
# `platoon sweep --mpi` (the platoon::mpi layer), with Open MPI where it is installed.
include(CheckLanguage)
check_language(C)
if(CMAKE_C_COMPILER)
  enable_language(C)  # FindMPI's C component checks the MPI C library with a C compiler
  find_package(MPI QUIET COMPONENTS C)
endif()
option(PLATOON_WITH_MPI "Build MPI sweeps (platoon sweep --mpi)" ${MPI_C_FOUND})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static layers end up in shared objects (the Python module), so all code is PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(cmake/PlatoonDependencies.cmake)
include(cmake/PlatoonLayer.cmake)

# A sanitizer build (CI runs the whole suite under it): e.g.
# -DPLATOON_SANITIZE=address,undefined,float-cast-overflow. The library layers, the command line,
# the Python module and the fuzz targets are instrumented (platoon_instrument) and any report
# aborts the run (-fno-sanitize-recover). The test programs' own code (the Eigen reference
# solutions) is not, which halves the build; every executable links the sanitizer runtime.
set(PLATOON_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for platoon's own code")
add_library(platoon_instrument INTERFACE)
if(PLATOON_SANITIZE)
  target_compile_options(platoon_instrument INTERFACE -fsanitize=${PLATOON_SANITIZE}
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${PLATOON_SANITIZE})
  # Eigen decides under __SANITIZE_ADDRESS__ whether malloc is aligned enough; instrumented and
  # plain files must agree, or a matrix freed in one was allocated by the other's rule.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=0)
endif()

add_library(platoon_warnings INTERFACE)
target_compile_options(platoon_warnings INTERFACE -Wall -Wextra -Wpedantic)

add_subdirectory(src)
if(PLATOON_BUILD_APP)
  add_subdirectory(app)
endif()

if(PLATOON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PLATOON_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(PLATOON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(PLATOON_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

include(cmake/PlatoonInstall.cmake)
