// `platoon simulate --preset ploeg-cacc` without the CLI: the model family's Ploeg CACC member
// (lag plant, headway, feedforward) under a leader step, N = 1200, t_end = 500 s,
// rtol = atol = 1e-8, with the rational method and with dopri5, and the paper's platoon on the
// same job with the rational method. The counter s_per_simulated_s is the wall time per
// simulated second.

#include <benchmark/benchmark.h>

#include <string>

#include "platoon/model/presets.h"
#include "platoon/simulation/simulator.h"

namespace {

// Args: member (0: the paper's platoon, 1: ploeg-cacc), integrator (0: dopri5, 1: rational).
void BM_FamilyLeaderStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  if (state.range(0) == 1) platoon::ApplyPreset(platoon::Preset::kPloegCacc, params);
  params.n = 1200;
  constexpr double kTEnd = 500.0;
  platoon::SolverOptions options;
  options.rtol = options.atol = 1e-8;
  options.integrator =
      state.range(1) == 0 ? platoon::Integrator::kDopri5 : platoon::Integrator::kRational;
  platoon::NullObserver null;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const auto r = platoon::Simulate(params, platoon::Scenario{}, kTEnd, options, null);
    steps += r.stats.steps;
    benchmark::DoNotOptimize(r.t_final);
  }
  state.SetLabel(std::string(state.range(0) == 1 ? "ploeg-cacc " : "paper ") +
                 std::string(platoon::IntegratorName(options.integrator)));
  state.counters["steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  state.counters["s_per_simulated_s"] =
      benchmark::Counter(kTEnd * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_FamilyLeaderStep)
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
