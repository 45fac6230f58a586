# The library, one target per layer; each line names the layers below it that it may use.
platoon_layer(common PUBLIC_LIBS fmt::fmt)
# The version in one place: CMake's project version (platoon/common/version.h).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/common/version.cc PROPERTIES
                            COMPILE_DEFINITIONS PLATOON_VERSION="${PROJECT_VERSION}")
platoon_layer(model LAYERS common PUBLIC_LIBS Eigen3::Eigen)
platoon_layer(linalg LAYERS common)
platoon_layer(simulation LAYERS common model linalg PRIVATE_LIBS Boost::headers)
platoon_layer(analysis LAYERS common model linalg simulation)
# The readers and writers of file formats (TOML scenarios, JSON forms, CSV trajectories and the
# --vehicle-params file): the only layer that links toml++ and nlohmann_json (public: its JSON
# values are in its headers); the numerical layers below it know no file format.
platoon_layer(io LAYERS common model linalg simulation analysis
              PUBLIC_LIBS nlohmann_json::nlohmann_json PRIVATE_LIBS tomlplusplus::tomlplusplus)
platoon_layer(design LAYERS common model linalg simulation analysis PRIVATE_LIBS NLopt::nlopt)
platoon_layer(study LAYERS common model linalg simulation analysis io design
              PUBLIC_LIBS Threads::Threads)
platoon_layer(reproduction LAYERS common model linalg simulation analysis io design study)
# The commands of the CLI and the Python module as library calls: option tables, runs, --json.
platoon_layer(commands LAYERS common model linalg simulation analysis io design study
              reproduction)

# platoon::platoon: every layer, for consumers that want the whole library.
add_library(platoon INTERFACE)
add_library(platoon::platoon ALIAS platoon)
get_property(layer_targets GLOBAL PROPERTY PLATOON_LAYER_TARGETS)
target_link_libraries(platoon INTERFACE ${layer_targets})
target_include_directories(platoon INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# MPI sweeps for the CLI, beside app and python: not part of platoon::platoon nor of the
# installed package, so that nothing else links MPI.
if(PLATOON_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  platoon_layer(mpi LAYERS common model linalg simulation analysis design study
                PUBLIC_LIBS MPI::MPI_C APART)
  # The C API only: mpi.h would otherwise pull in the (removed from MPI-3) C++ bindings.
  target_compile_definitions(platoon_mpi PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

# The explorer (`platoon explore`): an HTTP server on cpp-httplib (Debian libcpp-httplib-dev)
# with the page of web/ embedded at build time, beside app and python (the CLI is its only
# user). The page's plots need uPlot from npm (scripts/install-deps.sh runs `npm ci` in web/);
# where web/node_modules or cpp-httplib is missing the explorer is skipped with a warning, and the
# rest of the project builds as before.
set(PLATOON_WITH_EXPLORER OFF)
if(PLATOON_BUILD_APP)
  set(uplot_dist ${PROJECT_SOURCE_DIR}/web/node_modules/uplot/dist)
  # Debian builds httplib.h's definitions into libcpp-httplib.so with OpenSSL, zlib and brotli
  # support, which change its classes' layout: its pkg-config file gives the same definitions to
  # every user of the header.
  find_package(PkgConfig)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(HTTPLIB IMPORTED_TARGET GLOBAL cpp-httplib)
  endif()
  if(NOT TARGET PkgConfig::HTTPLIB)
    message(WARNING "cpp-httplib not found (pkg-config cpp-httplib): `platoon explore` is not "
                    "built (install libcpp-httplib-dev: scripts/install-deps.sh)")
  elseif(NOT EXISTS ${uplot_dist}/uPlot.iife.min.js)
    message(WARNING "web/node_modules/uplot missing: `platoon explore` is not built (run "
                    "scripts/install-deps.sh, which runs `npm ci` in web/, then reconfigure)")
  else()
    set(PLATOON_WITH_EXPLORER ON)
  endif()
endif()
if(PLATOON_WITH_EXPLORER)
  platoon_layer(explorer LAYERS common model linalg simulation analysis io design study
                reproduction commands PUBLIC_LIBS Threads::Threads APART)
  target_link_libraries(platoon_explorer PRIVATE PkgConfig::HTTPLIB)
  target_include_directories(platoon_explorer PRIVATE ${PROJECT_SOURCE_DIR}/src/explorer)
  set(web ${PROJECT_SOURCE_DIR}/web)
  set(embedded
      /index.html=${web}/index.html
      /explorer.js=${web}/explorer.js
      /explorer.css=${web}/explorer.css
      /uPlot.iife.min.js=${uplot_dist}/uPlot.iife.min.js
      /uPlot.min.css=${uplot_dist}/uPlot.min.css)
  set(embedded_files)
  foreach(pair IN LISTS embedded)
    string(REGEX REPLACE "^[^=]*=" "" file ${pair})
    list(APPEND embedded_files ${file})
  endforeach()
  list(JOIN embedded "|" embedded_arg)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/explorer_assets.cc
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/explorer_assets.cc
            "-DINPUTS=${embedded_arg}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
    DEPENDS ${embedded_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
    COMMENT "Embedding the explorer's page (web/)" VERBATIM)
  target_sources(platoon_explorer PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/explorer_assets.cc)
endif()
set(PLATOON_WITH_EXPLORER ${PLATOON_WITH_EXPLORER} PARENT_SCOPE)
