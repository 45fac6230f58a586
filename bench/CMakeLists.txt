find_package(benchmark REQUIRED)

add_executable(platoon_bench_rhs bench_rhs.cc)
target_link_libraries(platoon_bench_rhs PRIVATE platoon::platoon benchmark::benchmark
                                                benchmark::benchmark_main platoon_warnings)
add_executable(platoon_bench_simulate bench_simulate.cc)
target_link_libraries(platoon_bench_simulate PRIVATE platoon::platoon benchmark::benchmark
                                                     benchmark::benchmark_main platoon_warnings)
add_executable(platoon_bench_spectrum bench_spectrum.cc)
target_link_libraries(platoon_bench_spectrum PRIVATE platoon::platoon benchmark::benchmark
                                                     benchmark::benchmark_main platoon_warnings)
# The C++ side of bench/python_overhead.py.
add_executable(platoon_bench_python_overhead python_overhead.cc)
target_link_libraries(platoon_bench_python_overhead PRIVATE platoon::platoon platoon_warnings)
add_executable(platoon_bench_frequency bench_frequency.cc)
target_link_libraries(platoon_bench_frequency PRIVATE platoon::platoon benchmark::benchmark
                                                      benchmark::benchmark_main platoon_warnings)
add_executable(platoon_bench_heterogeneous bench_heterogeneous.cc)
target_link_libraries(platoon_bench_heterogeneous PRIVATE platoon::platoon benchmark::benchmark
                                                          benchmark::benchmark_main
                                                          platoon_warnings)
# MPI scheduling overhead per point (run by bench/mpi_sweep.sh under mpirun -n 2).
if(PLATOON_WITH_MPI)
  add_executable(platoon_bench_mpi_scheduling bench_mpi_scheduling.cc)
  target_link_libraries(platoon_bench_mpi_scheduling PRIVATE platoon::mpi platoon_warnings)
endif()
add_executable(platoon_bench_large bench_large.cc)
target_link_libraries(platoon_bench_large PRIVATE platoon::platoon benchmark::benchmark
                                                  benchmark::benchmark_main platoon_warnings)
# The model family's ploeg-cacc member with the rational method and dopri5, against the paper's.
add_executable(platoon_bench_family bench_family.cc)
target_link_libraries(platoon_bench_family PRIVATE platoon::platoon benchmark::benchmark
                                                   benchmark::benchmark_main platoon_warnings)
# The model family's frequency analysis with delays against the delay-free run, N = 20000.
add_executable(platoon_bench_delay_frequency bench_delay_frequency.cc)
target_link_libraries(platoon_bench_delay_frequency PRIVATE platoon::platoon benchmark::benchmark
                                                            benchmark::benchmark_main platoon_warnings)
# --critical-delay at N = 1000 (target: under 5 s), against one count of the same platoon.
add_executable(platoon_bench_delay bench_delay.cc)
target_link_libraries(platoon_bench_delay PRIVATE platoon::platoon benchmark::benchmark
                                                  benchmark::benchmark_main platoon_warnings)

add_executable(platoon_bench_delays bench_delays.cc)
target_link_libraries(platoon_bench_delays PRIVATE platoon::platoon benchmark::benchmark
                                                   benchmark::benchmark_main platoon_warnings)

# Work-precision pairs against CVODE (SUNDIALS 6, Debian's libsundials-dev), built only where it
# is found.
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h)
find_library(SUNDIALS_CVODE_LIBRARY sundials_cvode)
find_library(SUNDIALS_NVECSERIAL_LIBRARY sundials_nvecserial)
find_library(SUNDIALS_SUNMATRIXBAND_LIBRARY sundials_sunmatrixband)
find_library(SUNDIALS_SUNLINSOLBAND_LIBRARY sundials_sunlinsolband)
if(SUNDIALS_INCLUDE_DIR AND SUNDIALS_CVODE_LIBRARY AND SUNDIALS_NVECSERIAL_LIBRARY
   AND SUNDIALS_SUNMATRIXBAND_LIBRARY AND SUNDIALS_SUNLINSOLBAND_LIBRARY)
  add_executable(platoon_compare_cvode compare_cvode.cc)
  target_include_directories(platoon_compare_cvode SYSTEM PRIVATE ${SUNDIALS_INCLUDE_DIR})
  target_link_libraries(platoon_compare_cvode PRIVATE platoon::platoon platoon_warnings
                        ${SUNDIALS_CVODE_LIBRARY} ${SUNDIALS_SUNLINSOLBAND_LIBRARY}
                        ${SUNDIALS_SUNMATRIXBAND_LIBRARY} ${SUNDIALS_NVECSERIAL_LIBRARY})
  # Smoke test (no timing): each job's Jacobian lies in the band CVODE is given.
  if(PLATOON_BUILD_TESTS)
    add_test(NAME CompareCvodeTest.BandHolds COMMAND platoon_compare_cvode --check-bands)
  endif()
else()
  message(STATUS "SUNDIALS (CVODE) not found: platoon_compare_cvode is not built")
endif()
