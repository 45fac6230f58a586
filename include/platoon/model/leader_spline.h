#pragma once
// The path leader's motion from position samples (t_k, x_k), k = 0..K (scenario "positions"):
// the natural cubic spline S through them, extended linearly beyond its ends.
//
// The rule, stated so that any other tool can reproduce it (scipy's
// CubicSpline(t, x, bc_type="natural") is the same S on [t_0, t_K]):
//   - on [t_k, t_{k+1}] S is the cubic with S(t_k) = x_k, S(t_{k+1}) = x_{k+1} and
//     S''(t_k) = M_k, S''(t_{k+1}) = M_{k+1}, where the moments M solve
//       h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1}
//         = 6 ((x_{k+1} - x_k) / h_k - (x_k - x_{k-1}) / h_{k-1}),  h_k = t_{k+1} - t_k,
//     for k = 1..K-1 with the natural end conditions M_0 = M_K = 0;
//   - before t_0 and after t_K the motion is uniform at the end's slope S'(t_0), S'(t_K).
// Because S'' = 0 at both ends, the extended S is C^2 on the whole line: the leader's position,
// velocity and acceleration (which the CACC feedforward reads) are continuous, and only its
// jerk jumps, at the samples, where the integrator restarts. Two samples give a straight line.

#include <cstddef>
#include <vector>

namespace platoon {

struct PositionSample {
  double t = 0.0;  // [s]
  double x = 0.0;  // [m]
};

// Position, velocity and acceleration of the spline at one time.
struct SplineState {
  double x = 0.0;
  double v = 0.0;
  double a = 0.0;
};

class LeaderSpline {
 public:
  LeaderSpline() = default;
  // Fits the moments. The samples are taken as they are (the scenario validates them: at least
  // 2, finite, times strictly increasing); with fewer than 2 the spline is empty.
  explicit LeaderSpline(std::vector<PositionSample> samples);

  const std::vector<PositionSample>& samples() const { return samples_; }
  bool empty() const { return samples_.size() < 2; }

  // S, S', S'' at t (linear beyond the ends). At a sample time the cubic of the interval that
  // starts there is evaluated (the same values: S is C^2).
  SplineState At(double t) const;

 private:
  std::vector<PositionSample> samples_;
  std::vector<double> moments_;  // M_k = S''(t_k)
};

}  // namespace platoon
