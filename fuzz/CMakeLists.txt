# libFuzzer targets (clang only): configure with
#   -DCMAKE_CXX_COMPILER=clang++ -DPLATOON_BUILD_FUZZERS=ON
#   -DPLATOON_SANITIZE=fuzzer-no-link,address,undefined
# and run fuzz/run.sh (CI: 60 s, scripts/fuzz.sh; bench/fuzz.sh: longer).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PLATOON_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
# The TOML scenario reader and the sweep axis parser are compiled in from the io and study
# layers' sources (they need only simulation and the layers below it), so that a fuzz build
# compiles the readers and not the whole library.
add_executable(platoon_spec_fuzzer spec_fuzzer.cc ${PROJECT_SOURCE_DIR}/src/io/scenario_file.cc
                                   ${PROJECT_SOURCE_DIR}/src/study/sweep_plan.cc)
target_include_directories(platoon_spec_fuzzer PRIVATE ${PROJECT_BINARY_DIR}/layer-include/io
                                                       ${PROJECT_BINARY_DIR}/layer-include/study)
target_link_libraries(platoon_spec_fuzzer PRIVATE platoon::simulation tomlplusplus::tomlplusplus
                                                  platoon_warnings platoon_instrument)
target_link_options(platoon_spec_fuzzer PRIVATE -fsanitize=fuzzer)
