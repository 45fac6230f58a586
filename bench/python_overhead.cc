// The library calls behind platoon.simulate and platoon.transient, timed from C++: the
// reference of bench/python_overhead.py. Prints the wall time and the calling thread's CPU
// time of each repetition [s], one line each.
//   platoon_bench_python_overhead simulate N T_END REPEATS   (dt = 1, all vehicles, e)
//   platoon_bench_python_overhead transient N REPEATS

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "platoon/commands/simulate.h"
#include "platoon/commands/transient.h"

namespace {

double ThreadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <typename F>
void Time(int repeats, F&& f) {
  for (int r = 0; r < repeats; ++r) {
    const double cpu_start = ThreadSeconds();
    const auto start = std::chrono::steady_clock::now();
    auto result = f();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu = ThreadSeconds() - cpu_start;
    std::printf("%.6f %.6f\n", seconds, cpu);
    std::fflush(stdout);
    (void)result;  // destroyed after the clocks stopped, as Python frees its result later
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  if (what == "simulate" && argc == 5) {
    platoon::commands::SimulateRequest request;
    request.spec.model.n = std::atoll(argv[2]);
    request.spec.t_end = std::atof(argv[3]);
    Time(std::atoi(argv[4]), [&] { return platoon::commands::SimulateSampled(request.spec); });
    return 0;
  }
  if (what == "transient" && argc == 4) {
    platoon::commands::TransientRequest request;
    request.spec.model.n = std::atoll(argv[2]);
    Time(std::atoi(argv[3]), [&] { return platoon::commands::RunTransient(request); });
    return 0;
  }
  std::fprintf(stderr, "usage: %s simulate N T_END REPEATS | transient N REPEATS\n", argv[0]);
  return 2;
}
