// Per-vehicle parameters against identical vehicles on the same work (issue: "within 1.3x"):
// the RHS kernel, and whole rational and dopri5 runs of the leader step at N = 1200.
//
// "tiny" spreads every follower's gx and gv by at most 1e-9 relative: the per-vehicle code
// path (PlatoonParams::identical() is false) with the uniform run's steps, so the times
// compare the kernels alone. "tiny_friction" spreads the friction too, and "tiny_all" every
// field (the asymmetries too), the three kinds of per-vehicle rows (Coupling::ForInterior).
// "spread10" is a real 10% spread of gx and gv, whose step counts differ.
// The ratio is per_vehicle / uniform of the "ns_per_vehicle" ("ns_per_vehicle_step")
// counters in one run (--benchmark_enable_random_interleaving=true: the machine is noisy).
// At N = 1200 the bare kernel is bound by the bytes it moves: 48 per row for identical
// vehicles, 8 more for each field that varies, so the ratio's floor is about 1 + k/6 for k
// varying fields.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "platoon/simulation/platoon_rhs.h"
#include "platoon/simulation/simulator.h"

namespace {

enum Variant : std::int64_t {
  kUniform = 0,
  kTiny = 1,
  kSpread10 = 2,
  kTinyFriction = 3,
  kTinyAll = 4
};

platoon::PlatoonParams Platoon(std::int64_t n, std::int64_t variant) {
  platoon::PlatoonParams p;
  p.n = n;
  if (variant == kUniform) return p;
  const double s = variant == kSpread10 ? 0.1 : 1e-9;
  std::mt19937_64 rng(11);  // fixed: the same platoon in every run
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto spread = [&](std::vector<double>& values, double nominal) {
    for (std::int64_t i = 0; i < n; ++i) values.push_back(nominal * (1.0 + s * u(rng)));
  };
  spread(p.per_vehicle.gx, p.gx);
  spread(p.per_vehicle.gv, p.gv);
  if (variant == kTinyFriction || variant == kTinyAll) spread(p.per_vehicle.friction, p.friction);
  if (variant == kTinyAll) {
    spread(p.per_vehicle.rho_x, p.rho_x);
    spread(p.per_vehicle.rho_v, p.rho_v);
  }
  return p;
}

std::string Label(std::int64_t variant) {
  switch (variant) {
    case kUniform:
      return "uniform";
    case kTiny:
      return "per_vehicle_gains";
    case kTinyFriction:
      return "per_vehicle_gains_friction";
    case kTinyAll:
      return "per_vehicle_all";
    default:
      return "spread10";
  }
}

void BM_RhsPerVehicle(benchmark::State& state) {
  const platoon::PlatoonParams params = Platoon(state.range(0), state.range(1));
  const platoon::Scenario scenario;
  const platoon::PlatoonRhs rhs(params, scenario);
  std::vector<double> y(static_cast<std::size_t>(params.state_size())), f(y.size());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double& v : y) v = u(rng);
  double t = 0.0;
  for (auto _ : state) {
    rhs.Evaluate(y.data(), f.data(), t);
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
    t += 1e-9;
  }
  state.SetLabel(Label(state.range(1)));
  state.counters["ns_per_vehicle"] =
      benchmark::Counter(static_cast<double>(params.vehicles()) * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RhsPerVehicle)->ArgsProduct({{1200}, {kUniform, kTiny, kTinyFriction, kTinyAll}});

// Args: N, variant, integrator (0: dopri5, 1: rational). Leader step to t = 2000.
void BM_LeaderStepPerVehicle(benchmark::State& state) {
  const platoon::PlatoonParams params = Platoon(state.range(0), state.range(1));
  platoon::SolverOptions options;
  options.integrator =
      state.range(2) == 0 ? platoon::Integrator::kDopri5 : platoon::Integrator::kRational;
  platoon::NullObserver null;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const auto r = platoon::Simulate(params, platoon::Scenario{}, 2000.0, options, null);
    steps += r.stats.steps;
  }
  state.SetLabel(Label(state.range(1)) + "/" +
                 std::string(platoon::IntegratorName(options.integrator)));
  state.counters["steps"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kAvgIterations);
  state.counters["ns_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(steps) * static_cast<double>(params.vehicles()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LeaderStepPerVehicle)
    ->ArgsProduct({{1200}, {kUniform, kTiny, kTinyFriction, kTinyAll, kSpread10}, {1, 0}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
