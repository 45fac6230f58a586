#pragma once
// What happens to the platoon: the initial state and, for the path topology, the motion of
// the independently driven leader.

#include <cstdint>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

enum class ScenarioKind {
  // eq. initCond: everything at rest, then the leader moves with velocity v from t = 0.
  // In the circular topology vehicle 0 starts with velocity v and is then a ring member.
  kLeaderStep,
  // All at rest with zero spacing error except vehicle k displaced by delta
  // (Fig. pathCircResp: k = 35, delta = 2). A displaced path leader stays where it is.
  kInitial,
  // The path leader follows a piecewise-linear velocity profile through (time, velocity)
  // points, constant before the first and after the last point; the platoon starts in the
  // equilibrium of uniform motion at the profile's velocity at t = 0.
  kProfile,
};

std::string_view ScenarioName(ScenarioKind kind);
ScenarioKind ParseScenario(std::string_view text, std::string_view field = "scenario");

struct ProfilePoint {
  double t = 0.0;  // [s]
  double v = 0.0;  // [m/s]
};

// Position, velocity and acceleration of the driven path leader.
struct LeaderState {
  double z = 0.0;
  double v = 0.0;
  double a = 0.0;
};

struct Scenario {
  ScenarioKind kind = ScenarioKind::kLeaderStep;
  double leader_velocity = 1.0;       // leader-step: velocity after t = 0 [m/s]
  std::int64_t vehicle = 35;          // initial: index k of the displaced vehicle, 0..N
  double delta = 2.0;                 // initial: displacement [m]
  std::vector<ProfilePoint> profile;  // profile: times strictly increasing, >= 0
  double spacing = 0.0;               // desired spacing d [m]; only shifts positions x_i

  // Throws std::invalid_argument naming the field, value and rule.
  void Validate(const PlatoonParams& params) const;

  // The leader's motion (path topology). Valid after Validate().
  LeaderState Leader(double t) const;

  // Times in (0, t_end) at which the leader's acceleration jumps; the integrator restarts
  // there instead of stepping over a kink.
  std::vector<double> Breakpoints(double t_end) const;

  // The state (z, z'[, z'']) of all N+1 vehicles at t = 0, blocks of N+1 as in SystemMatrix.
  std::vector<double> InitialState(const PlatoonParams& params) const;
};

}  // namespace platoon
