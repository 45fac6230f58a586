#include "platoon/simulation/trajectory.h"

#include "platoon/simulation/simulator.h"

namespace platoon {

Trajectory SimulateTrajectory(const PlatoonParams& params, const Scenario& scenario,
                              const SampleGrid& times, const SolverOptions& options) {
  Trajectory out;
  out.vehicles = params.vehicles();
  Sampler sampler(params, scenario, times, [&out](const StateView& s) {
    out.t.push_back(s.t());
    for (std::int64_t i = 0; i < out.vehicles; ++i) {
      out.x.push_back(s.x(i));
      out.v.push_back(s.v(i));
      out.e.push_back(s.e(i));
    }
  });
  out.result = Simulate(params, scenario, times.back(), options, sampler);
  return out;
}

}  // namespace platoon
