# A project outside the platoon tree that uses an installed platoon through find_package.
cmake_minimum_required(VERSION 3.22)
project(platoon_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(platoon 0.2 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE platoon::platoon)
# A single layer is enough for a program that only simulates.
add_executable(consumer_simulation_only simulation_only.cc)
target_link_libraries(consumer_simulation_only PRIVATE platoon::simulation)
# The C++ example of the docs (examples/cpp), built against the installed package as a user would.
add_executable(example_cacc ${EXAMPLES_DIR}/cpp/cacc.cc)
target_link_libraries(example_cacc PRIVATE platoon::platoon)
# The C++ quickstart of docs/cpp.md.
add_executable(example_quickstart ${EXAMPLES_DIR}/cpp/quickstart.cc)
target_link_libraries(example_quickstart PRIVATE platoon::platoon)
# The file formats' layer alone: it brings its own packages (toml++, nlohmann_json).
add_executable(consumer_io_only io_only.cc)
target_link_libraries(consumer_io_only PRIVATE platoon::io)
