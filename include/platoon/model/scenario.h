#pragma once
// What happens to the platoon: the initial state and, for the path topology, the motion of
// the independently driven leader.

#include <cstdint>
#include <string_view>
#include <vector>

#include "platoon/model/disturbance.h"
#include "platoon/model/leader_spline.h"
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
  // The path leader follows position samples through the natural cubic spline of
  // model/leader_spline.h (C^2, uniform motion before the first and after the last sample),
  // measured from its position at t = 0 (z_0(t) = S(t) - S(0), so the leader starts at x_0 = 0
  // as in every scenario); the platoon starts in the equilibrium of uniform motion at S'(0).
  kPositions,
};

std::string_view ScenarioName(ScenarioKind kind);
ScenarioKind ParseScenario(std::string_view field, std::string_view text);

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
  // positions: at least 2 samples, finite, times strictly increasing, >= 0.
  LeaderSpline positions;
  // positions: a velocity taken off the spline's motion, z_0 = S(t) - S(0) - drift t: the
  // frame of the far field (simulation/active_window.h RelativeScenario); 0 for the user.
  double positions_drift = 0.0;
  double spacing = 0.0;               // desired spacing d [m]; only shifts positions x_i
  // Forces on single vehicles (disturbance.h), with any scenario kind; each is applied
  // independently of the others (they add).
  std::vector<Disturbance> disturbances;
  // A sinusoidal leader on top of the scenario's (path, leader-step or profile): the leader's
  // position gains A sin(W t) for t >= 0 (nothing before 0, where the platoon rests in the
  // scenario's initial equilibrium), so its velocity jumps by A W at t = 0. A = 0: no sine.
  // Both finite and > 0 when given (--leader-sine A:W).
  double sine_amplitude = 0.0;  // A [m]
  double sine_frequency = 0.0;  // W [rad/s]

  // Throws std::invalid_argument naming the field, value and rule.
  void Validate(const PlatoonParams& params) const;

  // The leader's motion (path topology) at any t, also before 0: at rest for the leader step,
  // the uniform motion at v(0) of the profile. Valid after Validate().
  LeaderState Leader(double t) const;

  // Times in (0, t_end), increasing and distinct, at which the leader's acceleration jumps or
  // a disturbance switches (T0; T0 + P of a pulse); the integrator restarts there instead of
  // stepping over a kink, and applies the state jumps of Jumps(t).
  std::vector<double> Breakpoints(double t_end) const;

  // The jumps of the state at time t (order 3: +A in z_j'' where a step or pulse starts, -A
  // where a pulse ends; none for order 2 or a sine). t is compared exactly with the switching
  // times that Breakpoints() reports.
  std::vector<StateJump> Jumps(const PlatoonParams& params, double t) const;

  // The state (z, z'[, z'']) of all N+1 vehicles at t = 0, blocks of N+1 as in SystemMatrix,
  // with the jumps of the disturbances that start at T0 = 0 (the state is right-continuous).
  std::vector<double> InitialState(const PlatoonParams& params) const;
  // The leader of `kind` alone, without the sine.
  LeaderState BaseLeader(double t) const;
};

// The paper's member of the model family (PlatoonParams::paper_member) once its delays are set
// to 0: the members on which a disturbance is defined.
bool PaperMemberButDelays(const PlatoonParams& params);

}  // namespace platoon
