#include "platoon/simulation/delay_integrator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "platoon/common/validation.h"
#include "platoon/model/family.h"

namespace platoon {

std::vector<double> EquationDelays(const PlatoonParams& params) {
  if (!params.delayed()) return {};
  const FamilyModel model(params);
  std::set<double> delays;
  model.VisitDelayed(
      [&](std::int64_t, std::int64_t, double, double tau) {
        if (tau > 0) delays.insert(tau);
      },
      [&](std::int64_t, int, double, double tau) {
        if (tau > 0) delays.insert(tau);
      });
  return {delays.begin(), delays.end()};
}

double DelayHistorySamples(const PlatoonParams& params) {
  const std::vector<double> delays = EquationDelays(params);
  if (delays.empty()) return 0.0;
  return static_cast<double>(params.state_size()) * (delays.back() / delays.front() + 1.0);
}

void ValidateDelayHistory(const PlatoonParams& params) {
  const double samples = DelayHistorySamples(params);
  if (samples <= kMaxHistorySamples) return;
  // Name the kind with the largest delay.
  std::string_view field = "sensing_delay";
  double largest = -1.0;
  const auto consider = [&](std::string_view name, double scalar, const std::vector<double>& v) {
    double m = scalar;
    for (double x : v) m = std::max(m, x);
    if (m > largest) {
      largest = m;
      field = name;
    }
  };
  consider("sensing_delay", params.sensing_delay, params.per_vehicle.sensing_delay);
  consider("comm_delay", params.comm_delay, params.per_vehicle.comm_delay);
  consider("actuation_delay", params.actuation_delay, params.per_vehicle.actuation_delay);
  ThrowInvalid(field, largest,
               fmt::format("the history would keep {:.3g} samples (state size {} x (largest "
                           "delay / smallest delay + 1), the steps at the cap of the smallest "
                           "delay), more than {:.0e}",
                           samples, params.state_size(), kMaxHistorySamples));
}

std::vector<double> DelayBreakpoints(const PlatoonParams& params, const Scenario& scenario,
                                     double t_end) {
  std::vector<double> origins = scenario.Breakpoints(t_end);
  std::vector<double> delays = EquationDelays(params);
  if (delays.size() > static_cast<std::size_t>(kMaxTrackedDelays)) delays.resize(kMaxTrackedDelays);
  const std::vector<double> scenario_points = origins;  // sorted
  std::vector<double> out = origins;
  origins.insert(origins.begin(), 0.0);
  for (const double t0 : origins) {
    std::vector<double> level = {t0};
    std::int64_t count = 0;
    for (int k = 1; k <= kDelayLevels && !level.empty(); ++k) {
      std::set<double> next;
      for (const double b : level) {
        for (const double tau : delays) {
          const double t = b + tau;
          if (t < t_end) next.insert(t);
        }
      }
      if (count + static_cast<std::int64_t>(next.size()) > kMaxBreakpointsPerOrigin) break;
      count += static_cast<std::int64_t>(next.size());
      level.assign(next.begin(), next.end());
      out.insert(out.end(), level.begin(), level.end());
    }
  }
  std::sort(out.begin(), out.end());
  // Points closer than the resolution of t would make steps that do not move it; of two such,
  // the scenario's is kept (its jumps are applied at exactly its time).
  std::vector<double> distinct;
  const auto own = [&](double t) {
    return std::binary_search(scenario_points.begin(), scenario_points.end(), t);
  };
  for (const double t : out) {
    if (!(t > 0 && t < t_end)) continue;
    if (!distinct.empty() && t - distinct.back() <= 1e-12 * std::max(1.0, std::abs(t))) {
      if (own(t) && !own(distinct.back())) distinct.back() = t;
      continue;
    }
    distinct.push_back(t);
  }
  return distinct;
}

}  // namespace platoon
