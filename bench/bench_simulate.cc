// Whole simulations through the library, for the paper's leader step: the Boost.Odeint
// reference path (dopri5) against the rational integrator on the same work, as accepted steps,
// cost per vehicle and step, and wall time; and the transient measurement of E.

#include <benchmark/benchmark.h>

#include "platoon/simulation/simulator.h"
#include "platoon/analysis/transient.h"

namespace {

platoon::Integrator IntegratorArg(std::int64_t arg) {
  return arg == 0 ? platoon::Integrator::kDopri5 : platoon::Integrator::kRational;
}

// Args: N, t_end, integrator (0: dopri5, 1: rational).
void BM_LeaderStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  const double t_end = static_cast<double>(state.range(1));
  platoon::SolverOptions options;
  options.integrator = IntegratorArg(state.range(2));
  platoon::NullObserver null;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const auto r = platoon::Simulate(params, platoon::Scenario{}, t_end, options, null);
    steps += r.stats.steps;
  }
  state.SetLabel(std::string(platoon::IntegratorName(options.integrator)));
  state.counters["steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  state.counters["ns_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(steps) * static_cast<double>(params.vehicles()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_LeaderStep)
    ->ArgsProduct({{250}, {1000}, {0, 1}})
    ->ArgsProduct({{1200}, {2000, 20000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// `platoon transient` without the CLI: E of the leader step to 1e-6. Args: N, integrator.
void BM_Transient(benchmark::State& state) {
  platoon::PlatoonParams params;
  params.n = state.range(0);
  platoon::TransientOptions options;
  options.solver.integrator = IntegratorArg(state.range(1));
  std::int64_t steps = 0;
  for (auto _ : state) {
    const auto r = platoon::AnalyzeTransient(params, options);
    steps += r.measured.stats.steps;
  }
  state.SetLabel(std::string(platoon::IntegratorName(options.solver.integrator)));
  state.counters["steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
}

BENCHMARK(BM_Transient)->ArgsProduct({{1200}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
