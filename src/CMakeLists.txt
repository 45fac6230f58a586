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
