find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE PLATOON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# tests/install/consumer is a separate project, built against an installed platoon.
list(FILTER PLATOON_TEST_SOURCES EXCLUDE REGEX "/install/consumer/")
# tests/mpi runs under mpirun, in its own programs (below).
list(FILTER PLATOON_TEST_SOURCES EXCLUDE REGEX "/mpi/")
# tests/explorer is its own program (below), built only with the explorer.
list(FILTER PLATOON_TEST_SOURCES EXCLUDE REGEX "/explorer/")
add_executable(platoon_tests ${PLATOON_TEST_SOURCES})
target_include_directories(platoon_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(platoon_tests PRIVATE platoon::platoon GTest::gtest GTest::gmock
                                            GTest::gtest_main platoon_warnings)
target_compile_definitions(platoon_tests PRIVATE
  PLATOON_CLI_PATH="$<TARGET_FILE:platoon_cli>"
  PLATOON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(platoon_tests platoon_cli)
target_compile_definitions(platoon_tests PRIVATE PLATOON_WITH_MPI=$<BOOL:${PLATOON_WITH_MPI}>)
# The headers every test file reads, parsed once, and the test files compiled in batches, so
# that the Eigen solvers of the reference solutions are instantiated once per batch (a third
# of the suite's build time). Helpers of a test file live in its own anonymous namespace under
# names no other test file uses.
target_precompile_headers(platoon_tests PRIVATE <gmock/gmock.h> <gtest/gtest.h> <Eigen/Dense>
                          <nlohmann/json.hpp> <fmt/format.h>)
set_target_properties(platoon_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
# The test utilities instantiate every Eigen solver of the references (test_util.h), the
# longest compile of the suite: on their own, in parallel with the batches.
set_source_files_properties(test_util.cc delay_reference.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
gtest_discover_tests(platoon_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# find_package(platoon) from an installed tree, by a project outside this one.
add_test(NAME InstallTest.FindPackageConsumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-consumer
                 -DSANITIZE=${PLATOON_SANITIZE} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(InstallTest.FindPackageConsumer PROPERTIES TIMEOUT 600)

# cmark-gfm, GitHub's CommonMark library with its table extension (Debian libcmark-gfm-dev,
# libcmark-gfm-extensions-dev), reads the Markdown report in the tests as a forge would.
find_path(CMARK_GFM_INCLUDE_DIR cmark-gfm-core-extensions.h)
find_library(CMARK_GFM_LIBRARY cmark-gfm)
find_library(CMARK_GFM_EXTENSIONS_LIBRARY cmark-gfm-extensions)
if(NOT CMARK_GFM_INCLUDE_DIR OR NOT CMARK_GFM_LIBRARY OR NOT CMARK_GFM_EXTENSIONS_LIBRARY)
  message(FATAL_ERROR "cmark-gfm not found: install libcmark-gfm-dev and "
                      "libcmark-gfm-extensions-dev (scripts/install-deps.sh)")
endif()
target_include_directories(platoon_tests SYSTEM PRIVATE ${CMARK_GFM_INCLUDE_DIR})
target_link_libraries(platoon_tests PRIVATE ${CMARK_GFM_EXTENSIONS_LIBRARY} ${CMARK_GFM_LIBRARY})

# report.html in headless chromium (skipped, exit 77, only where chromium is not installed).
find_program(PLATOON_PYTHON3 python3 REQUIRED)
add_test(NAME ReportBrowserTest.RendersInHeadlessChromium
         COMMAND ${PLATOON_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reproduction/report_browser_test.py
                 --platoon $<TARGET_FILE:platoon_cli>
                 --screenshot ${CMAKE_CURRENT_BINARY_DIR}/report.png)
set_tests_properties(ReportBrowserTest.RendersInHeadlessChromium
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# MPI sweeps on one machine: mpirun --oversubscribe, allowed as root (CI containers).
if(PLATOON_WITH_MPI)
  set(PLATOON_MPIRUN_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
  if(PLATOON_SANITIZE)
    list(APPEND PLATOON_MPIRUN_ENV ASAN_OPTIONS=detect_leaks=0)  # Open MPI's own allocations
  endif()
  add_executable(platoon_mpi_tests mpi/mpi_evaluator_test.cc)
  target_link_libraries(platoon_mpi_tests PRIVATE platoon::mpi GTest::gtest platoon_warnings)
  add_test(NAME MpiEvaluatorTest.ThreeRanks
           COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 3
                   $<TARGET_FILE:platoon_mpi_tests>)
  set_tests_properties(MpiEvaluatorTest.ThreeRanks PROPERTIES TIMEOUT 120
                       ENVIRONMENT "${PLATOON_MPIRUN_ENV}")
  foreach(case same_bytes singleton kill_resume bad_input)
    add_test(NAME MpiSweepTest.${case}
             COMMAND ${PLATOON_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_sweep_test.py
                     --platoon $<TARGET_FILE:platoon_cli> --mpirun ${MPIEXEC_EXECUTABLE} ${case})
    set_tests_properties(MpiSweepTest.${case} PROPERTIES TIMEOUT 300
                         ENVIRONMENT "${PLATOON_MPIRUN_ENV}")
  endforeach()
endif()

# The explorer (`platoon explore`): the JSON API and the stress test over HTTP on free ports,
# and the page in headless chromium (label browser: scripts/sanitize.sh leaves it out).
if(PLATOON_WITH_EXPLORER)
  file(GLOB PLATOON_EXPLORER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/explorer/*.cc)
  add_executable(platoon_explorer_tests ${PLATOON_EXPLORER_TEST_SOURCES})
  target_link_libraries(platoon_explorer_tests PRIVATE platoon::explorer PkgConfig::HTTPLIB
                        GTest::gtest GTest::gmock GTest::gtest_main platoon_warnings)
  target_compile_definitions(platoon_explorer_tests PRIVATE
    PLATOON_CLI_PATH="$<TARGET_FILE:platoon_cli>")
  add_dependencies(platoon_explorer_tests platoon_cli)
  gtest_discover_tests(platoon_explorer_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  find_program(PLATOON_NODE node)
  set(chromium /usr/bin/chromium)
  add_test(NAME ExplorerBrowserTest.Page
           COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${PROJECT_SOURCE_DIR}/web/node_modules
                   ${PLATOON_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/explorer/browser_test.js
                   --platoon $<TARGET_FILE:platoon_cli> --chromium ${chromium}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/explorer-browser)
  set_tests_properties(ExplorerBrowserTest.Page PROPERTIES LABELS browser SKIP_RETURN_CODE 77
                       TIMEOUT 180)
endif()
