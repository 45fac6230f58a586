// `platoon simulate --preset ploeg-cacc` without the CLI: the model family's Ploeg CACC member
// (lag plant, headway, feedforward) under a leader step, N = 1200, t_end = 500 s,
// rtol = atol = 1e-8, with the rational method and with dopri5, and the paper's platoon on the
// same job with the rational method. The counter s_per_simulated_s is the wall time per
// simulated second. BM_FamilyStep: one rational step of ploeg-cacc on the full platoon (no
// window), the one-way sweep against the banded solve it replaces, at N = 1200, 4800, 19200.

#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "../src/simulation/family_rational_stepper.h"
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

// Args: N, solve (0: the banded solve, 1: the sweep). Steps of 0.5 s and 0.501 s in turn, so
// that every step forms its factors as in a run whose step size changes; tolerances loose
// enough that every step is accepted. The counter ns_per_vehicle_step is the CPU time of a
// step per vehicle.
void BM_FamilyStep(benchmark::State& state) {
  platoon::PlatoonParams params;
  platoon::ApplyPreset(platoon::Preset::kPloegCacc, params);
  params.n = state.range(0);
  platoon::SolverOptions options;
  options.integrator = platoon::Integrator::kRational;
  options.rtol = options.atol = 1.0;
  options.active_window = false;
  const auto solve = state.range(1) == 0 ? platoon::rational_detail::FamilySolve::kBanded
                                         : platoon::rational_detail::FamilySolve::kFastest;
  const std::unique_ptr<platoon::Stepper> stepper =
      platoon::rational_detail::MakeFamilyRationalStepper(params, platoon::Scenario{}, options,
                                                          solve);
  stepper->BeginSegment(0.0);
  double t = 0.0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const double h = steps % 2 == 0 ? 0.5 : 0.501;
    const platoon::Stepper::Trial trial = stepper->TryStep(t, h, t + h);
    if (!trial.accepted) {
      state.SkipWithError("step rejected");
      break;
    }
    stepper->Advance();
    t += h;
    ++steps;
  }
  state.SetLabel(state.range(1) == 0 ? "banded" : "sweep");
  state.counters["ns_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(params.n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_FamilyStep)->ArgsProduct({{1200, 4800, 19200}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace
