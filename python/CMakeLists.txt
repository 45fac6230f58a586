# The Python module: `import platoon` from ${PROJECT_BINARY_DIR}/python (PYTHONPATH), or from
# the interpreter's site directory after `cmake --install`.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(PLATOON_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimization (the library layers are not built for it).
pybind11_add_module(platoon_python MODULE NO_EXTRAS platoon_module.cc)
set_target_properties(platoon_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY
                                                                  ${PLATOON_PYTHON_DIR}/platoon)
# reproduce() draws its figures with the command line's gnuplot driver.
target_sources(platoon_python PRIVATE ${PROJECT_SOURCE_DIR}/app/gnuplot.cc)
target_include_directories(platoon_python PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(platoon_python PRIVATE platoon::platoon platoon_warnings platoon_instrument)
# The library's symbols are not exported from the module (archives linked as local), so its calls
# bind directly instead of through the PLT, as in the executables.
target_link_options(platoon_python PRIVATE -Wl,--exclude-libs,ALL)

# The pure-Python layer is copied beside the extension at build time, so edits need no
# reconfiguration.
set(python_sources ${CMAKE_CURRENT_SOURCE_DIR}/platoon/__init__.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/platoon/results.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/platoon/_state_space.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/platoon/_progress.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/platoon/plot.py)
set(python_copies)
foreach(source IN LISTS python_sources)
  get_filename_component(name ${source} NAME)
  set(copy ${PLATOON_PYTHON_DIR}/platoon/${name})
  add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy ${source} ${copy}
                     DEPENDS ${source} COMMENT "Copying platoon/${name}")
  list(APPEND python_copies ${copy})
endforeach()
add_custom_target(platoon_python_sources ALL DEPENDS ${python_copies})
add_dependencies(platoon_python platoon_python_sources)

# The interpreter's own directory for platform packages, relative to the install prefix: on
# Debian, /usr/bin/python3 reads /usr/local/lib/python3.X/dist-packages (the posix_local
# scheme), which `cmake --install` with the default prefix /usr/local fills.
execute_process(
  COMMAND
    ${Python3_EXECUTABLE} -c
    "import os, sys, sysconfig
p = sysconfig.get_path('platlib')
for base in (os.path.join(sysconfig.get_config_var('prefix'), 'local'), sys.prefix):
    if p.startswith(base + os.sep):
        p = os.path.relpath(p, base)
        break
print(p)"
  OUTPUT_VARIABLE python_site
  OUTPUT_STRIP_TRAILING_WHITESPACE)
set(PLATOON_PYTHON_INSTALL_DIR ${python_site} CACHE PATH
    "Where `cmake --install` puts the platoon package (relative: under the prefix)")
install(TARGETS platoon_python LIBRARY DESTINATION ${PLATOON_PYTHON_INSTALL_DIR}/platoon)
install(FILES ${python_sources} DESTINATION ${PLATOON_PYTHON_INSTALL_DIR}/platoon)

if(PLATOON_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(pytest_missing)
    message(STATUS "pytest or numpy not found for ${Python3_EXECUTABLE}: no Python tests")
  else()
    set(cli "")
    if(TARGET platoon_cli)
      set(cli $<TARGET_FILE:platoon_cli>)
    endif()
    if(PLATOON_SANITIZE)
      set(PLATOON_SANITIZER_PRELOAD "")
      foreach(runtime asan ubsan)
        execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${runtime}.so
                        OUTPUT_VARIABLE library OUTPUT_STRIP_TRAILING_WHITESPACE)
        if(IS_ABSOLUTE "${library}")
          list(APPEND PLATOON_SANITIZER_PRELOAD ${library})
        endif()
      endforeach()
      string(REPLACE ";" ":" PLATOON_SANITIZER_PRELOAD "${PLATOON_SANITIZER_PRELOAD}")
    endif()
    # One CTest entry per test file; the timing test runs alone so that the two cores are its.
    file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
    foreach(test_file IN LISTS python_tests)
      get_filename_component(test_name ${test_file} NAME_WE)
      add_test(NAME Python.${test_name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set(environment PYTHONPATH=${PLATOON_PYTHON_DIR} PLATOON_CLI=${cli}
                      PLATOON_SOURCE_DIR=${PROJECT_SOURCE_DIR} MPLBACKEND=Agg)
      if(PLATOON_SANITIZE)
        # The interpreter is not instrumented: its sanitizer runtimes must load first, and
        # its own allocations at exit are not this project's leaks.
        list(APPEND environment "LD_PRELOAD=${PLATOON_SANITIZER_PRELOAD}"
             ASAN_OPTIONS=detect_leaks=0)
      endif()
      set_tests_properties(Python.${test_name} PROPERTIES ENVIRONMENT "${environment}"
                                                          TIMEOUT 600)
      if(test_name STREQUAL "test_gil")
        set_tests_properties(Python.${test_name} PROPERTIES RUN_SERIAL ON)
      endif()
    endforeach()
  endif()
endif()
