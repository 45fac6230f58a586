#include "platoon/io/simulation_json.h"

#include <string>
#include <utility>

namespace platoon {

nlohmann::json ToJson(const SimulationSpec& spec) {
  nlohmann::json j = ToJson(spec.model);
  const Scenario& s = spec.scenario;
  j["scenario"] = std::string(ScenarioName(s.kind));
  j["leader_velocity"] = s.leader_velocity;
  j["vehicle"] = s.vehicle;
  j["delta"] = s.delta;
  nlohmann::json profile = nlohmann::json::array();
  for (const ProfilePoint& p : s.profile) profile.push_back({p.t, p.v});
  j["profile"] = profile;
  if (s.kind == ScenarioKind::kPositions) {
    nlohmann::json positions = nlohmann::json::array();
    for (const PositionSample& p : s.positions.samples()) positions.push_back({p.t, p.x});
    j["leader_positions"] = positions;
  }
  j["spacing"] = s.spacing;
  j["disturbances"] = ToJson(s.disturbances);
  j["t_end"] = spec.t_end;
  j["dt"] = spec.dt;
  j["rtol"] = spec.solver.rtol;
  j["atol"] = spec.solver.atol;
  j["divergence_bound"] = spec.solver.EffectiveBound(spec.model);
  j["max_steps"] = spec.solver.max_steps;
  j["integrator"] = std::string(IntegratorName(spec.solver.integrator));
  if (spec.vehicles.empty()) {
    j["vehicles"] = "all";
  } else {
    j["vehicles"] = spec.vehicles;
  }
  nlohmann::json quantities = nlohmann::json::array();
  for (Quantity q : spec.quantities) quantities.push_back(std::string(QuantityName(q)));
  j["quantities"] = quantities;
  j["out"] = spec.out.empty() ? nlohmann::json(nullptr) : nlohmann::json(spec.out);
  return j;
}

nlohmann::json ToJson(const std::vector<Disturbance>& disturbances) {
  nlohmann::json out = nlohmann::json::array();
  for (const Disturbance& d : disturbances) {
    nlohmann::json item = {{"kind", std::string(DisturbanceKindName(d.kind))},
                           {"vehicle", d.vehicle},
                           {"amplitude", d.amplitude},
                           {"t0", d.t0},
                           {"text", d.Text()}};
    if (d.kind == DisturbanceKind::kPulse) item["duration"] = d.p;
    if (d.kind == DisturbanceKind::kSine) item["omega"] = d.p;
    if (d.kind == DisturbanceKind::kSamples) {
      nlohmann::json samples = nlohmann::json::array();
      for (const ForceSample& s : d.samples) samples.push_back({s.t, s.d});
      item["samples"] = samples;
    }
    out.push_back(std::move(item));
  }
  return out;
}

nlohmann::json ToJson(const SolverStats& stats) {
  const bool rational = stats.integrator == Integrator::kRational;
  return {{"integrator", std::string(IntegratorName(stats.integrator))},
          {"method", rational ? "L-stable order-6 multiple-pole rational method on the linear "
                                "dynamics, quintic Hermite dense output"
                     : stats.history_steps > 0
                         ? "dopri5 by the method of steps (Dormand-Prince 5(4), its continuous "
                           "extension as the delays' history, steps no longer than the smallest "
                           "delay)"
                         : "dopri5 (Boost.Odeint runge_kutta_dopri5, controlled, dense "
                           "output)"},
          {"steps", stats.steps},
          {"rejected_steps", stats.rejected_steps},
          {"rhs_evaluations", stats.rhs_evaluations},
          {"linear_solves", stats.linear_solves},
          {"window_vehicles", stats.window_vehicles},
          {"window_rows", stats.window_rows},
          {"history_bytes", stats.history_bytes},
          {"history_steps", stats.history_steps},
          {"wall_seconds", stats.wall_seconds}};
}

nlohmann::json ToJson(const SimulationResult& r) {
  return {{"status", std::string(StatusName(r.status))},
          {"t_final", r.t_final},
          {"max_abs_spacing_error", r.max_abs_spacing_error},
          {"solver", ToJson(r.stats)}};
}

}  // namespace platoon
