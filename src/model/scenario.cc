#include "platoon/model/scenario.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "platoon/common/validation.h"

namespace platoon {

std::string_view ScenarioName(ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::kLeaderStep:
      return "leader-step";
    case ScenarioKind::kInitial:
      return "initial";
    case ScenarioKind::kProfile:
      return "profile";
    case ScenarioKind::kPositions:
      return "positions";
  }
  return "leader-step";
}

ScenarioKind ParseScenario(std::string_view field, std::string_view text) {
  if (text == "leader-step") return ScenarioKind::kLeaderStep;
  if (text == "initial") return ScenarioKind::kInitial;
  if (text == "profile") return ScenarioKind::kProfile;
  if (text == "positions") return ScenarioKind::kPositions;
  ThrowInvalid(field, fmt::format("\"{}\"", text),
               "must be \"leader-step\", \"initial\", \"profile\" or \"positions\"");
}

void Scenario::Validate(const PlatoonParams& params) const {
  RequireFinite("spacing", spacing);
  // A disturbance is a force on the vehicle's own acceleration (eq. vehmod), which no delay
  // reaches: the paper's member takes it with delays too.
  if (!disturbances.empty() && !params.paper_member() && !PaperMemberButDelays(params)) {
    ThrowInvalid("disturbance", fmt::format("\"{}\"", disturbances.front().Text()),
                 "is defined for the paper's member of the model family only (plant paper, "
                 "headway 0, look-ahead 1, no feedforward; delays allowed)");
  }
  if (sine_amplitude != 0.0 || sine_frequency != 0.0) {
    const std::string text =
        fmt::format("\"{}:{}\"", FormatNumber(sine_amplitude), FormatNumber(sine_frequency));
    if (!(std::isfinite(sine_amplitude) && sine_amplitude > 0.0)) {
      ThrowInvalid("leader_sine", text, "the amplitude A must be finite and > 0");
    }
    if (!(std::isfinite(sine_frequency) && sine_frequency > 0.0)) {
      ThrowInvalid("leader_sine", text, "the angular frequency W must be finite and > 0");
    }
    if (params.topology != Topology::kPath || kind == ScenarioKind::kInitial) {
      ThrowInvalid("leader_sine", text,
                   "needs a driven path leader (topology \"path\", scenario \"leader-step\", "
                   "\"profile\" or \"positions\")");
    }
  }
  for (const Disturbance& d : disturbances) d.Validate(params);
  switch (kind) {
    case ScenarioKind::kLeaderStep:
      RequireFinite("leader_velocity", leader_velocity);
      break;
    case ScenarioKind::kInitial:
      RequireFinite("delta", delta);
      if (vehicle < 0 || vehicle > params.n) {
        ThrowInvalid("vehicle", fmt::format("{}", vehicle),
                     fmt::format("must be a vehicle index in [0, n] = [0, {}]", params.n));
      }
      break;
    case ScenarioKind::kProfile:
      if (params.topology != Topology::kPath) {
        ThrowInvalid("scenario", "\"profile\"",
                     "needs topology \"path\" (a circular platoon has no driven leader)");
      }
      if (profile.empty()) ThrowInvalid("profile", "[]", "must hold at least one (t, v) point");
      for (std::size_t i = 0; i < profile.size(); ++i) {
        const std::string field_t = fmt::format("profile[{}].t", i);
        RequireFinite(field_t, profile[i].t);
        RequireFinite(fmt::format("profile[{}].v", i), profile[i].v);
        if (profile[i].t < 0) ThrowInvalid(field_t, profile[i].t, "must be >= 0");
        // A subnormal time has lost its precision, and the acceleration of a segment that
        // short, (v_i - v_{i-1}) / (t_i - t_{i-1}), overflows.
        if (profile[i].t > 0 && profile[i].t < std::numeric_limits<double>::min()) {
          ThrowInvalid(field_t, profile[i].t,
                       fmt::format("must be 0 or at least {} (a normal double)",
                                   FormatNumber(std::numeric_limits<double>::min())));
        }
        if (i > 0 && !(profile[i].t > profile[i - 1].t)) {
          ThrowInvalid(field_t, profile[i].t,
                       fmt::format("times must increase strictly (previous {})",
                                   FormatNumber(profile[i - 1].t)));
        }
        if (i > 0 && !std::isfinite((profile[i].v - profile[i - 1].v) /
                                    (profile[i].t - profile[i - 1].t))) {
          ThrowInvalid(field_t, profile[i].t,
                       fmt::format("the acceleration from the previous point (t = {}) is not a "
                                   "finite number: the points are too close",
                                   FormatNumber(profile[i - 1].t)));
        }
      }
      break;
    case ScenarioKind::kPositions: {
      if (params.topology != Topology::kPath) {
        ThrowInvalid("scenario", "\"positions\"",
                     "needs topology \"path\" (a circular platoon has no driven leader)");
      }
      const std::vector<PositionSample>& samples = positions.samples();
      if (samples.size() < 2) {
        ThrowInvalid("leader_positions", fmt::format("{} samples", samples.size()),
                     "must hold at least 2 (t, x) samples");
      }
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const std::string field_t = fmt::format("leader_positions[{}].t", i);
        RequireFinite(field_t, samples[i].t);
        RequireFinite(fmt::format("leader_positions[{}].x", i), samples[i].x);
        if (samples[i].t < 0) ThrowInvalid(field_t, samples[i].t, "must be >= 0");
        if (i > 0 && !(samples[i].t > samples[i - 1].t)) {
          ThrowInvalid(field_t, samples[i].t,
                       fmt::format("times must increase strictly (previous {})",
                                   FormatNumber(samples[i - 1].t)));
        }
      }
      // The fit divides by the intervals and by the pivots: a sample set too close or too
      // large for doubles shows as a non-finite motion at a sample.
      for (const PositionSample& p : samples) {
        const SplineState s = positions.At(p.t);
        if (!(std::isfinite(s.x) && std::isfinite(s.v) && std::isfinite(s.a))) {
          ThrowInvalid("leader_positions", fmt::format("t = {}", FormatNumber(p.t)),
                       "the spline's position, velocity or acceleration there is not a finite "
                       "number: the samples are too close or too large");
        }
      }
      break;
    }
  }
}

LeaderState Scenario::Leader(double t) const {
  LeaderState s = BaseLeader(t);
  if (sine_amplitude != 0.0 && t >= 0.0) {
    const double wt = sine_frequency * t;
    s.z += sine_amplitude * std::sin(wt);
    s.v += sine_amplitude * sine_frequency * std::cos(wt);
    s.a -= sine_amplitude * sine_frequency * sine_frequency * std::sin(wt);
  }
  return s;
}

LeaderState Scenario::BaseLeader(double t) const {
  switch (kind) {
    case ScenarioKind::kLeaderStep:
      if (t < 0.0) return {};  // at rest before the step
      return {leader_velocity * t, leader_velocity, 0.0};
    case ScenarioKind::kInitial:
      return {vehicle == 0 ? delta : 0.0, 0.0, 0.0};
    case ScenarioKind::kProfile:
      break;
    case ScenarioKind::kPositions: {
      const SplineState s = positions.At(t);
      return {s.x - positions.At(0.0).x - positions_drift * t, s.v - positions_drift, s.a};
    }
  }
  // Piecewise-linear velocity, integrated exactly; at a profile time the acceleration of
  // the segment that starts there is reported (the integrator restarts at these times).
  const ProfilePoint& first = profile.front();
  if (t < first.t) return {first.v * t, first.v, 0.0};
  double z = first.v * first.t;
  for (std::size_t i = 1; i < profile.size(); ++i) {
    const ProfilePoint& lo = profile[i - 1];
    const ProfilePoint& hi = profile[i];
    const double slope = (hi.v - lo.v) / (hi.t - lo.t);
    if (t < hi.t) {
      const double v = lo.v + slope * (t - lo.t);
      return {z + 0.5 * (lo.v + v) * (t - lo.t), v, slope};
    }
    z += 0.5 * (lo.v + hi.v) * (hi.t - lo.t);
  }
  const ProfilePoint& last = profile.back();
  return {z + last.v * (t - last.t), last.v, 0.0};
}

std::vector<double> Scenario::Breakpoints(double t_end) const {
  std::vector<double> out;
  if (kind == ScenarioKind::kProfile) {
    for (const ProfilePoint& p : profile) {
      if (p.t > 0 && p.t < t_end) out.push_back(p.t);
    }
  }
  if (kind == ScenarioKind::kPositions) {
    for (const PositionSample& p : positions.samples()) {
      if (p.t > 0 && p.t < t_end) out.push_back(p.t);
    }
  }
  if (disturbances.empty()) return out;
  for (const Disturbance& d : disturbances) {
    if (d.kind == DisturbanceKind::kSamples) {
      for (const ForceSample& s : d.samples) {
        if (s.t > 0 && s.t < t_end) out.push_back(s.t);
      }
      continue;
    }
    for (double t : {d.t0, d.kind == DisturbanceKind::kPulse ? d.t0 + d.p : 0.0}) {
      if (t > 0 && t < t_end) out.push_back(t);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool PaperMemberButDelays(const PlatoonParams& params) {
  PlatoonParams p = params;
  p.sensing_delay = p.comm_delay = p.actuation_delay = 0.0;
  p.per_vehicle.sensing_delay.clear();
  p.per_vehicle.comm_delay.clear();
  p.per_vehicle.actuation_delay.clear();
  return p.paper_member();
}

std::vector<StateJump> Scenario::Jumps(const PlatoonParams& params, double t) const {
  std::vector<StateJump> out;
  if (params.order != 3) return out;
  const std::int64_t acceleration = 2 * params.vehicles();  // the z'' block
  for (const Disturbance& d : disturbances) {
    // A sampled force jumps from 0 to d_0 at t_0 and from d_K back to 0 at t_K.
    if (d.kind == DisturbanceKind::kSamples && d.samples.size() >= 2) {
      if (d.samples.front().t == t) out.push_back({acceleration + d.vehicle, d.samples.front().d});
      if (d.samples.back().t == t) out.push_back({acceleration + d.vehicle, -d.samples.back().d});
      continue;
    }
    if (!d.OnlyJumps(params.order)) continue;
    if (d.t0 == t) out.push_back({acceleration + d.vehicle, d.amplitude});
    if (d.kind == DisturbanceKind::kPulse && d.t0 + d.p == t) {
      out.push_back({acceleration + d.vehicle, -d.amplitude});
    }
  }
  return out;
}

std::vector<double> Scenario::InitialState(const PlatoonParams& params) const {
  const std::int64_t m = params.vehicles();
  std::vector<double> y(static_cast<std::size_t>(params.state_size()), 0.0);
  double* z = y.data();
  double* v = y.data() + m;
  switch (kind) {
    case ScenarioKind::kLeaderStep:
      v[0] = leader_velocity;
      break;
    case ScenarioKind::kInitial:
      z[vehicle] = delta;
      break;
    case ScenarioKind::kProfile:
    case ScenarioKind::kPositions: {
      // The equilibrium of uniform motion at v(0) (the spline's acceleration is 0 there when
      // its first sample is at t >= 0): gaps d + h v(0), i.e. z_i = -i h v(0) (U = 0;
      // the paper plant's c_i = a_i v(0) is acc_i = 0).
      const double v0 = BaseLeader(0.0).v;
      std::fill(v, v + m, v0);
      if (params.headway != 0) {
        for (std::int64_t i = 1; i < m; ++i) z[i] = -static_cast<double>(i) * params.headway * v0;
      }
      break;
    }
  }
  // The leader's velocity jumps at t = 0 by the step's v and the sine's A W.
  double jump = kind == ScenarioKind::kLeaderStep ? leader_velocity : 0.0;
  if (sine_amplitude != 0.0) {
    v[0] += sine_amplitude * sine_frequency;
    jump += sine_amplitude * sine_frequency;
  }
  // Feedforward: the leader's acceleration holds the impulse (jump) delta(t), so
  // h U_1' = ... + F_0 makes U_1 jump by jump / h at t = 0 (model/family.h).
  if (params.feedforward && kind != ScenarioKind::kInitial && jump != 0.0) {
    y[static_cast<std::size_t>(3 * m + 1)] = jump / params.headway;
  }
  for (const StateJump& jump_k : Jumps(params, 0.0)) {
    y[static_cast<std::size_t>(jump_k.index)] += jump_k.delta;
  }
  return y;
}

}  // namespace platoon
