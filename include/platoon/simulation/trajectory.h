#pragma once
// A simulation as one library call that returns its samples: the positions x_i (spacings
// applied), velocities and spacing errors of every vehicle on a time grid, with the run's
// outcome. Simulate() with a StepObserver is the streaming form of the same run.

#include <cstdint>
#include <vector>

#include "platoon/model/platoon_params.h"
#include "platoon/model/scenario.h"
#include "platoon/simulation/dense_output.h"
#include "platoon/simulation/solver.h"

namespace platoon {

struct Trajectory {
  std::vector<double> t;  // the sample times reached (all of them when completed)
  std::int64_t vehicles = 0;  // N + 1
  // Row-major, sample k and vehicle i at k * vehicles + i: x_i = z_i - i d [m], x_i' [m/s],
  // e_i = z_0 - z_i [m].
  std::vector<double> x, v, e;
  SimulationResult result;

  double position(std::size_t k, std::int64_t i) const { return x[Index(k, i)]; }
  double velocity(std::size_t k, std::int64_t i) const { return v[Index(k, i)]; }
  double error(std::size_t k, std::int64_t i) const { return e[Index(k, i)]; }

 private:
  std::size_t Index(std::size_t k, std::int64_t i) const {
    return k * static_cast<std::size_t>(vehicles) + static_cast<std::size_t>(i);
  }
};

// Simulates `scenario` to times.back() and samples every vehicle at `times`. Memory grows with
// times.size() x (N + 1); a run too large for that streams through Simulate() instead. Throws
// std::invalid_argument for invalid input, as Simulate().
Trajectory SimulateTrajectory(const PlatoonParams& params, const Scenario& scenario,
                              const SampleGrid& times, const SolverOptions& options = {});

}  // namespace platoon
