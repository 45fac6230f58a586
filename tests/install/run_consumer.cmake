# CTest driver: installs the build tree into a fresh prefix, then configures, builds and runs
# the consumer project against it with find_package(platoon).
# -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=...
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
foreach(f include/platoon/model/coupling.h include/platoon/io/scenario_file.h
          lib/cmake/platoon/platoonConfig.cmake bin/platoon)
  if(NOT EXISTS ${WORK_DIR}/prefix/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
# An instrumented platoon (-DSANITIZE=...) needs the sanitizer runtime in the consumer's link.
set(link_flags "")
set(compile_flags "")
if(SANITIZE)
  set(link_flags "-fsanitize=${SANITIZE}")
  set(compile_flags "-DEIGEN_MALLOC_ALREADY_ALIGNED=0")  # as in the instrumented build
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${WORK_DIR}/build -G Ninja
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
    -DEXAMPLES_DIR=${SOURCE_DIR}/examples
    "-DCMAKE_EXE_LINKER_FLAGS=${link_flags}" "-DCMAKE_CXX_FLAGS=${compile_flags}")
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build -j2)
run(${WORK_DIR}/build/consumer)
if(NOT last_output MATCHES "critical_friction 1.51443 status completed")
  message(FATAL_ERROR "unexpected consumer output: ${last_output}")
endif()
run(${WORK_DIR}/build/consumer_simulation_only)
message(STATUS "consumer: ${last_output}")
run(${WORK_DIR}/build/example_cacc)
if(NOT last_output MATCHES "string stable: yes")
  message(FATAL_ERROR "unexpected output of examples/cpp/cacc.cc: ${last_output}")
endif()
run(${WORK_DIR}/build/consumer_io_only)
if(NOT last_output MATCHES "n 7 t_end 20")
  message(FATAL_ERROR "unexpected consumer_io_only output: ${last_output}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
