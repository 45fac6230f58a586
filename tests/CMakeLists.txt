find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE PLATOON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# tests/install/consumer is a separate project, built against an installed platoon.
list(FILTER PLATOON_TEST_SOURCES EXCLUDE REGEX "/install/consumer/")
add_executable(platoon_tests ${PLATOON_TEST_SOURCES})
target_include_directories(platoon_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(platoon_tests PRIVATE platoon::platoon GTest::gtest GTest::gmock
                                            GTest::gtest_main platoon_warnings)
target_compile_definitions(platoon_tests PRIVATE
  PLATOON_CLI_PATH="$<TARGET_FILE:platoon_cli>"
  PLATOON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(platoon_tests platoon_cli)
gtest_discover_tests(platoon_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# find_package(platoon) from an installed tree, by a project outside this one.
add_test(NAME InstallTest.FindPackageConsumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-consumer -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(InstallTest.FindPackageConsumer PROPERTIES TIMEOUT 600)
