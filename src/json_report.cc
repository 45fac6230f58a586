#include "platoon/json_report.h"

#include <string>

namespace platoon {

nlohmann::json ToJson(const PlatoonParams& p) {
  return {{"n", p.n},
          {"friction", p.friction},
          {"gx", p.gx},
          {"gv", p.gv},
          {"rho_x", p.rho_x},
          {"rho_v", p.rho_v},
          {"topology", std::string(TopologyName(p.topology))},
          {"order", p.order}};
}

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
  j["spacing"] = s.spacing;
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

nlohmann::json ToJson(const SolverStats& stats) {
  const bool rational = stats.integrator == Integrator::kRational;
  return {{"integrator", std::string(IntegratorName(stats.integrator))},
          {"method", rational ? "L-stable order-6 multiple-pole rational method on the linear "
                                "dynamics, quintic Hermite dense output"
                              : "dopri5 (Boost.Odeint runge_kutta_dopri5, controlled, dense "
                                "output)"},
          {"steps", stats.steps},
          {"rejected_steps", stats.rejected_steps},
          {"rhs_evaluations", stats.rhs_evaluations},
          {"linear_solves", stats.linear_solves},
          {"wall_seconds", stats.wall_seconds}};
}

nlohmann::json ToJson(const SimulationResult& r) {
  return {{"status", std::string(StatusName(r.status))},
          {"t_final", r.t_final},
          {"max_abs_spacing_error", r.max_abs_spacing_error},
          {"solver", ToJson(r.stats)}};
}

nlohmann::json ToJson(const TransientReport& r) {
  const TransientPrediction& p = r.predicted;
  const TransientMeasurement& m = r.measured;
  nlohmann::json measured = {{"half_period", m.half_period_found ? nlohmann::json(m.half_period)
                                                                 : nlohmann::json(nullptr)},
                             {"amplitudes", m.amplitudes},
                             {"amplitude_ratios", m.amplitude_ratios},
                             {"total_abs_error", m.total_abs_error},
                             {"tail_estimate", m.tail_estimate},
                             {"converged", m.converged},
                             {"status", std::string(StatusName(m.status))},
                             {"t_final", m.t_final},
                             {"solver", ToJson(m.stats)}};
  return {{"predicted",
           {{"c_plus", p.c_plus},
            {"c_minus", p.c_minus},
            {"first_amplitude", p.first_amplitude},
            {"amplitude_ratio", p.amplitude_ratio},
            {"half_period", p.half_period},
            {"jhat", p.jhat},
            {"total_abs_error", p.total_abs_error}}},
          {"measured", measured},
          {"relative_errors",
           {{"first_amplitude", r.relative_errors.first_amplitude},
            {"amplitude_ratios", r.relative_errors.amplitude_ratios},
            {"half_period", r.relative_errors.half_period}}}};
}

}  // namespace platoon
