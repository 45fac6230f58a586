// `platoon frequency` of ploeg-cacc with delays at N = 20000 against the delay-free run (issue
// 24: "within 1.5x"): ComputeFamilyFrequency (the grid search of ||T_0N||_inf and of every
// sup |Gamma_i|, refined), in one binary.
//
// Args: delays (0: none; 1: theta_s = 0.05 s, theta_c = 0.1 s, phi = 0.02 s, uniform; 2: the
// same per vehicle, spread by +-10%), grid (0: the automatic grid, whose delayed form adds the
// steps of pi / (8 tau) up to 1e3 rad/s; 1: the delay-free automatic grid's 1751 points given
// explicitly, the same work per frequency). The counter ns_per_vehicle_frequency is the CPU
// time per banded solve per vehicle; the ratio is delayed / delay-free of it (grid 1), and of
// the wall time (grid 0). Run with --benchmark_enable_random_interleaving=true (the machine is
// noisy). The stability verdict is given (that of the delay-free platoon, vehicle blocks): the
// library's own is undecided for delayed members, and deciding it is not the work timed here.

#include <benchmark/benchmark.h>

#include <string>

#include "platoon/analysis/family_frequency.h"
#include "platoon/model/presets.h"

namespace {

void BM_DelayFrequency(benchmark::State& state) {
  platoon::PlatoonParams params;
  platoon::ApplyPreset(platoon::Preset::kPloegCacc, params);
  params.n = 20000;
  const platoon::FamilyStability verdict = platoon::DecideFamilyStability(params);
  const int delays = static_cast<int>(state.range(0));
  if (delays == 1) {
    params.sensing_delay = 0.05;
    params.comm_delay = 0.1;
    params.actuation_delay = 0.02;
  } else if (delays == 2) {
    for (std::int64_t i = 1; i <= params.n; ++i) {
      const double f = 0.9 + 0.2 * static_cast<double>(i % 101) / 100.0;
      params.per_vehicle.sensing_delay.push_back(0.05 * f);
      params.per_vehicle.comm_delay.push_back(0.1 * f);
      params.per_vehicle.actuation_delay.push_back(0.02 * f);
    }
  }
  platoon::FamilyFrequencyOptions options;
  if (state.range(1) == 1) {
    options.omega_min = 1e-4;
    options.omega_max = 1e3;
    options.points = 1751;
  }
  std::int64_t evaluations = 0, points = 0;
  for (auto _ : state) {
    const platoon::FamilyFrequency f = platoon::ComputeFamilyFrequency(params, options, verdict);
    if (!f.hinf_norm) {
      state.SkipWithError(f.reason.c_str());
      break;
    }
    evaluations += f.evaluations;
    points = f.points;
    benchmark::DoNotOptimize(f.hinf_norm);
  }
  state.SetLabel(std::string(delays == 0 ? "no delay" : delays == 1 ? "uniform delays" : "per-vehicle delays") +
                 (state.range(1) == 0 ? ", automatic grid" : ", 1751 points"));
  state.counters["points"] = static_cast<double>(points);
  state.counters["ns_per_vehicle_frequency"] = benchmark::Counter(
      static_cast<double>(evaluations) * static_cast<double>(params.n) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_DelayFrequency)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
