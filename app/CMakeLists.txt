find_package(CLI11 REQUIRED)
file(GLOB PLATOON_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(platoon_cli ${PLATOON_APP_SOURCES})
set_target_properties(platoon_cli PROPERTIES OUTPUT_NAME platoon RUNTIME_OUTPUT_DIRECTORY
                                                                 ${PROJECT_BINARY_DIR})
target_link_libraries(platoon_cli PRIVATE platoon::platoon CLI11::CLI11 platoon_warnings)
install(TARGETS platoon_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
