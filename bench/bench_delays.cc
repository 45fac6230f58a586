// The delayed platoon in the time domain (issue 24, item 5): the leader step of the paper's
// platoon with a sensing delay of 0.1 s against the delay-free dopri5 run of the same platoon
// in the same binary. Target: within 5x. The ratio is the counter "ratio_to_delay_free" of the
// delayed cases (the delay-free case runs first and leaves its time behind), in CPU time of the
// process (the machine is shared, so wall time varies with the load). The delayed case runs
// twice: with every step capped at the delay (the plain method of steps) and with overlapping
// steps (SolverOptions::delay_overlap, the fixed-point sweeps, the default).
//   build/bench/platoon_bench_delays --benchmark_filter=BM_DelayedLeaderStep
// Measured on the shared 2-core machine (CPU time; docs/delays.md, "Time domain", "Cost and
// limits"): delay-free 0.035 s (2022 steps); before: capped 0.563 s (15.7x, 10239 steps, 61.4k
// evaluations), overlapping 0.836 s (23.3x, 5562 steps, 93.0k); now: capped 0.370 s (10.6x),
// overlapping 0.319 s (9.2x, 5562 steps, 54.4k). The 5x target is not met: the delayed steps
// are held by accuracy at 0.15-0.23 s while the delay-free run sits at its stability limit.

#include <benchmark/benchmark.h>

#include <ctime>

#include "platoon/simulation/simulator.h"

namespace {

double delay_free_seconds = 0.0;

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Args: N, t_end, sensing delay in ms (0: the delay-free dopri5 run), overlap (1) or capped (0).
void BM_DelayedLeaderStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  params.sensing_delay = static_cast<double>(state.range(2)) * 1e-3;
  const double t_end = static_cast<double>(state.range(1));
  platoon::SolverOptions options;
  options.integrator = platoon::Integrator::kDopri5;
  options.delay_overlap = state.range(3) != 0;
  platoon::NullObserver null;
  std::int64_t steps = 0, rejected = 0, evaluations = 0, iterations = 0;
  double seconds = 0.0, history = 0.0;
  for (auto _ : state) {
    const double start = CpuSeconds();
    const auto r = platoon::Simulate(params, platoon::Scenario{}, t_end, options, null);
    seconds += CpuSeconds() - start;
    steps += r.stats.steps;
    rejected += r.stats.rejected_steps;
    evaluations += r.stats.rhs_evaluations;
    history = static_cast<double>(r.stats.history_bytes);
    ++iterations;
  }
  seconds /= static_cast<double>(iterations);
  const bool delayed = state.range(2) != 0;
  if (!delayed) delay_free_seconds = seconds;
  state.SetLabel(!delayed              ? "delay-free dopri5"
                 : state.range(3) != 0 ? "overlapping steps"
                                       : "steps capped at the delay");
  const auto avg = [](std::int64_t x) {
    return benchmark::Counter(static_cast<double>(x), benchmark::Counter::kAvgIterations);
  };
  state.counters["steps"] = avg(steps);
  state.counters["rejected"] = avg(rejected);
  state.counters["rhs"] = avg(evaluations);
  state.counters["history_bytes"] = history;
  state.counters["cpu_s"] = seconds;
  if (delayed && delay_free_seconds > 0) {
    state.counters["ratio_to_delay_free"] = seconds / delay_free_seconds;
  }
}

BENCHMARK(BM_DelayedLeaderStep)
    ->Args({1200, 1000, 0, 1})
    ->Args({1200, 1000, 100, 0})
    ->Args({1200, 1000, 100, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
