# `cmake --install` puts the layer libraries, the headers, the CLI and a CMake package
# (platoonConfig.cmake with the exported platoon:: targets) under the prefix, so that another
# project can find_package(platoon) and link platoon::platoon or a single layer.
include(CMakePackageConfigHelpers)

get_property(layer_targets GLOBAL PROPERTY PLATOON_LAYER_TARGETS)
install(TARGETS platoon ${layer_targets} EXPORT platoonTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/platoon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(PLATOON_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/platoon)
install(EXPORT platoonTargets NAMESPACE platoon:: DESTINATION ${PLATOON_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/platoonConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/platoonConfig.cmake
                              INSTALL_DESTINATION ${PLATOON_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/platoonConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/platoonConfig.cmake
              ${PROJECT_BINARY_DIR}/platoonConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/PlatoonDependencies.cmake
        DESTINATION ${PLATOON_CMAKE_DIR})
