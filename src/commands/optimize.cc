#include "platoon/commands/optimize.h"

#include <fmt/format.h>

#include "platoon/common/validation.h"

namespace platoon::commands {

const CommandHelp& OptimizeHelp() {
  static const CommandHelp help{
      "optimize",
      "Design gx, gv and rho_v (rho_x = 1/2): minimize the paper's criterion 1/gx^2 + "
      "2a/(gv^2 beta_v^2 gx) (eq. finalCrit) under the stability conditions tightened by epsilon "
      "(eq. modStabCrit), or the simulated total absolute error E(N).",
      ""};
  return help;
}

const OptionTable<OptimizeRequest>& OptimizeOptions() {
  static const OptionTable<OptimizeRequest> table = [] {
    using R = OptimizeRequest;
    OptionTable<R> t;
    AddReal(t, "friction", "vehicle friction a [1/s]",
            [](R& r) -> double& { return r.problem.friction; });
    AddReal(t, "gain_max", "upper bound on gx and gv",
            [](R& r) -> double& { return r.problem.gain_max; });
    AddReal(t, "epsilon", "margin on every strict inequality",
            [](R& r) -> double& { return r.problem.epsilon; });
    AddText(t, "objective",
            "proxy (eq. finalCrit) or simulated (E(N) of the leader step, COBYLA from the proxy "
            "optimum)",
            [](R& r) -> std::string& { return r.objective; });
    AddInteger(t, "n", "platoon size for --objective simulated",
               [](R& r) -> std::int64_t& { return r.n; });
    AddInteger(t, "max_evaluations", "simulations allowed for --objective simulated",
               [](R& r) -> int& { return r.max_evaluations; });
    AddSimulationFields(t, &R::family, {},
                        {"preset", "plant", "tau", "headway", "look_ahead", "look_ahead_weights",
                         "feedforward", "order", "topology"});
    return t;
  }();
  return table;
}

OptimizeReport RunOptimize(const OptimizeRequest& request, const Stop& stop) {
  const PlatoonParams model = request.family.ResolvedModel();
  RequirePaperMember(model, "optimize");
  // The criterion (eq. finalCrit) and the stability conditions it is minimized under (eq.
  // modStabCrit) are the Theorem's, which holds for the path platoon of third-order vehicles:
  // the model options are shared with the other commands, and these two take only that.
  if (model.order != 3) {
    ThrowInvalid("order", fmt::format("{}", model.order),
                 "`platoon optimize` designs third-order vehicles (the Theorem's conditions and "
                 "eq. finalCrit hold for order 3)");
  }
  if (model.topology != Topology::kPath) {
    ThrowInvalid("topology", fmt::format("\"{}\"", TopologyName(model.topology)),
                 "`platoon optimize` designs the path platoon (the Theorem's conditions and eq. "
                 "finalCrit hold for the path)");
  }
  request.problem.Validate();
  if (request.objective != "proxy" && request.objective != "simulated") {
    ThrowInvalid("objective", fmt::format("\"{}\"", request.objective),
                 "must be \"proxy\" or \"simulated\"");
  }
  OptimizeReport report;
  if (request.objective == "proxy") {
    report.design = OptimizeGains(request.problem);
    return report;
  }
  RequireAtLeast("n", request.n, 1);
  report.simulated = true;
  report.search = OptimizeSimulated(request.problem, request.n, request.max_evaluations, stop);
  return report;
}

nlohmann::json ToJson(const GainDesign& d) {
  return {{"gx", d.gx},
          {"gv", d.gv},
          {"rho_v", d.rho_v},
          {"beta_v", d.beta_v},
          {"criterion", d.criterion},
          {"jhat", d.jhat},
          {"c_plus", d.c_plus},
          {"c_minus", d.c_minus},
          {"converged", d.converged},
          {"active_constraints", d.active_constraints},
          {"message", d.message}};
}

nlohmann::json ToJson(const OptimizeRequest& request, const OptimizeReport& report) {
  if (!report.feasible()) return {{"feasible", false}, {"message", report.message()}};
  if (!report.simulated) {
    nlohmann::json j = ToJson(report.design);
    j["feasible"] = true;
    return j;
  }
  const SimulatedDesign& s = *report.search;
  nlohmann::json j = ToJson(s.best);
  j["feasible"] = true;
  j["total_abs_error"] = s.total_abs_error;
  j["evaluations"] = s.evaluations;
  j["improvement"] = s.improvement;
  j["n"] = request.n;
  nlohmann::json proxy = ToJson(s.proxy);
  proxy["total_abs_error"] = s.proxy_total_abs_error;
  j["proxy"] = proxy;
  return j;
}

}  // namespace platoon::commands
