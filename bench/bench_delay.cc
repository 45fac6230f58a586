// `platoon stability --critical-delay sensing` without the CLI, at N = 1000 (target: under 5 s on
// the 2-core machine): the paper's optimized platoon as it is (the reproduction's delayCritical)
// and with a time headway of 0.5 s, and the ploeg-cacc preset, against the argument principle's count of the same platoon at one delay
// (the unit of the search's work) in the same run; the counter `counts` is the number of counts
// the search made, `ratio_to_one_count` its time over one count's.

#include <benchmark/benchmark.h>

#include <chrono>

#include "platoon/analysis/critical_delay.h"
#include "platoon/analysis/delay_stability.h"
#include "platoon/analysis/family_transfer.h"
#include "platoon/model/presets.h"

namespace {

platoon::PlatoonParams Member(std::int64_t which) {
  platoon::PlatoonParams p;
  if (which == 1) {
    platoon::ApplyPreset(platoon::Preset::kPloegCacc, p);
  } else if (which == 0) {
    p.headway = 0.5;
  }
  p.n = 1000;
  return p;
}

double OneCount(const platoon::PlatoonParams& p) {
  const auto start = std::chrono::steady_clock::now();
  const platoon::DelayRootCount c =
      platoon::CountDelayedRoots(platoon::FamilyTransfer(platoon::WithDelay(p, platoon::DelayKind::kSensing, 0.01)));
  benchmark::DoNotOptimize(c.unstable);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Arg: 0 the paper's platoon with h = 0.5 s, 1 ploeg-cacc, 2 the paper's platoon.
void BM_CriticalSensingDelay(benchmark::State& state) {
  const platoon::PlatoonParams p = Member(state.range(0));
  platoon::CriticalDelayOptions o;
  o.kind = platoon::DelayKind::kSensing;
  platoon::CriticalDelay c;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    c = platoon::FindCriticalDelay(p, o);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(c.delay);
  }
  const double per = seconds / static_cast<double>(state.iterations());
  state.SetLabel(state.range(0) == 1   ? "ploeg-cacc N=1000"
                 : state.range(0) == 0 ? "paper h=0.5 N=1000"
                                       : "paper N=1000");
  state.counters["seconds"] = per;
  state.counters["counts"] = static_cast<double>(c.counts);
  state.counters["critical_delay"] = c.delay.value_or(-1.0);
  state.counters["refined"] = c.refined ? 1.0 : 0.0;
  state.counters["ratio_to_one_count"] = per / OneCount(p);
}
BENCHMARK(BM_CriticalSensingDelay)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
