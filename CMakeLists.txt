cmake_minimum_required(VERSION 3.22)
project(platoon VERSION 0.1.0 LANGUAGES CXX)

option(PLATOON_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PLATOON_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PLATOON_NATIVE "Optimize for the build machine's CPU (-march=native)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(NLopt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(platoon_warnings INTERFACE)
target_compile_options(platoon_warnings INTERFACE -Wall -Wextra -Wpedantic)

file(GLOB PLATOON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(platoon ${PLATOON_SOURCES})
add_library(platoon::platoon ALIAS platoon)
target_include_directories(platoon PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(platoon
  PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE Boost::headers NLopt::nlopt tomlplusplus::tomlplusplus platoon_warnings)
if(PLATOON_NATIVE)
  target_compile_options(platoon PRIVATE -march=native)
endif()

file(GLOB PLATOON_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cc)
add_executable(platoon_cli ${PLATOON_APP_SOURCES})
set_target_properties(platoon_cli PROPERTIES OUTPUT_NAME platoon)
target_link_libraries(platoon_cli PRIVATE platoon::platoon CLI11::CLI11 platoon_warnings)

if(PLATOON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PLATOON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
