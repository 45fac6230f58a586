#pragma once
// External forces on single vehicles: a force d_j(t) [m/s^2] added to vehicle j's acceleration
// in eq. vehmod, x_j'' = -a_j v_j + u_j + d_j (the same d_J as the frequency command's input
// "disturbance:J").
//
// How d_j enters the state of the simulation (SystemMatrix's blocks):
//   order 3, state (z, z', z''): z'' = -a z' + c + d with the controller state c (c' = eps)
//     continuous, so z_j''' = -a_j z_j'' + eps_j + d_j'(t): a jump of d_j by A is a jump of z_j''
//     by A, and between jumps only the derivative d_j' forces z_j'''. Step and pulse are
//     therefore pure state jumps (+A at T0, and -A at T0 + P for a pulse); the sine adds
//     A W cos(W (t - T0)) to z_j''' for t >= T0 and has no jump (d_j(T0+) = 0).
//   order 2, state (z, z'): z_j'' = eps_j + d_j(t), a plain forcing term.
// Each switching time (T0; T0 + P of a pulse) is an integration breakpoint.
//
// A sampled force (kind samples, samples (t_k, d_k), k = 0..K) is the piecewise-linear
// interpolant of the samples on [t_0, t_K) and 0 outside: it jumps by d_0 at t_0 and by -d_K at
// t_K (order 3: state jumps, as a step's), and between samples its slope forces the third
// derivative (order 3) or its value the second (order 2). Every sample time is a breakpoint.
// A step of A from T0 is the samples (T0, A), (T, A) with T beyond t_end; a pulse of A during
// [T0, T0 + P) the samples (T0, A), (T0 + P, A).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "platoon/model/platoon_params.h"

namespace platoon {

enum class DisturbanceKind {
  kStep,   // d = A for t >= T0
  kPulse,  // d = A for T0 <= t < T0 + P
  kSine,   // d = A sin(W (t - T0)) for t >= T0
  kSamples,  // d piecewise linear through samples (t_k, d_k) on [t_0, t_K), 0 outside
};

struct ForceSample {
  double t = 0.0;  // [s]
  double d = 0.0;  // [m/s^2]
};

std::string_view DisturbanceKindName(DisturbanceKind kind);  // "step", "pulse", "sine", "samples"

struct Disturbance {
  DisturbanceKind kind = DisturbanceKind::kStep;
  // The vehicle j: a follower 1..N on the path (the leader is driven), any member 0..N on the
  // ring.
  std::int64_t vehicle = 1;
  double amplitude = 0.0;  // A [m/s^2], finite
  double t0 = 0.0;         // T0 [s], finite, >= 0
  // pulse: the duration P [s] > 0; sine: the angular frequency W [rad/s] > 0; step: unused.
  double p = 0.0;
  // samples: at least 2, finite, times strictly increasing and >= 0 (amplitude, t0, p unused).
  std::vector<ForceSample> samples = {};

  // The time from which the force may act: T0, or t_0 of the samples.
  double Start() const {
    return kind == DisturbanceKind::kSamples && !samples.empty() ? samples.front().t : t0;
  }

  // Throws std::invalid_argument "disturbance = "<Text()>" is invalid: <rule>".
  void Validate(const PlatoonParams& params) const;

  // d(t), right-continuous at the switching times.
  double Force(double t) const;
  // True when the disturbance enters the state of `order` only by jumps (order 3 step and
  // pulse); otherwise it is a time-dependent forcing term of the right-hand side.
  bool OnlyJumps(int order) const;
  // The forcing of vehicle j's highest-derivative row (z''' for order 3, z'' for order 2) at
  // time t on an integration segment that starts at `segment` (the switching times are
  // breakpoints, so whether the disturbance is on is decided by the segment, and a step that
  // ends on a switching time sees the left limit).
  double Forcing(int order, double t, double segment) const;
  // Whether d is switched on during the segment that starts at `segment`.
  bool Active(double segment) const;

  // The text form KIND:J:A:T0[:P] (samples:J:t/d,t/d,...) that ParseDisturbance reads.
  std::string Text() const;
};

// Parses "step:J:A:T0", "pulse:J:A:T0:P", "sine:J:A:T0:W" or "samples:J:t/d,t/d,..." (the
// part counts are checked here, the values by Validate). Errors name `field` and the whole
// text.
Disturbance ParseDisturbance(std::string_view field, std::string_view text);

// A jump of one state component: y[index] += delta.
struct StateJump {
  std::int64_t index = 0;
  double delta = 0.0;
};

}  // namespace platoon
