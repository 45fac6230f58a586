find_package(CLI11 REQUIRED)
file(GLOB PLATOON_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(platoon_cli ${PLATOON_APP_SOURCES})
# One translation unit for the CLI: CLI11's templates are instantiated once, not per command.
set_target_properties(platoon_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_target_properties(platoon_cli PROPERTIES OUTPUT_NAME platoon RUNTIME_OUTPUT_DIRECTORY
                                                                 ${PROJECT_BINARY_DIR})
target_link_libraries(platoon_cli PRIVATE platoon::platoon CLI11::CLI11 platoon_warnings
                                          platoon_instrument)
if(PLATOON_WITH_MPI)
  target_link_libraries(platoon_cli PRIVATE platoon::mpi)
  target_compile_definitions(platoon_cli PRIVATE PLATOON_WITH_MPI=1)
else()
  target_compile_definitions(platoon_cli PRIVATE PLATOON_WITH_MPI=0)
endif()
install(TARGETS platoon_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
