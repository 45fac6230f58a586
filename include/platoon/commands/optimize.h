#pragma once
// `optimize`: the paper's gain design (eq. finalCrit under eq. modStabCrit) or the minimum of
// the simulated E(N), with the --json report.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

#include "platoon/commands/options.h"
#include "platoon/design/gain_optimizer.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

struct OptimizeRequest {
  GainDesignProblem problem;
  // The model family's options (preset, plant, tau, headway, look-ahead, feedforward): the
  // design is the paper member's (eq. finalCrit and Theorem stability-3rd-order), so any other
  // member is refused with the rule.
  SimulationSpec family;
  std::string objective = "proxy";  // "proxy" (eq. finalCrit) or "simulated" (E(N))
  std::int64_t n = 100;             // platoon size of the simulated objective
  int max_evaluations = 60;         // simulations allowed for the simulated objective
};

const CommandHelp& OptimizeHelp();
const OptionTable<OptimizeRequest>& OptimizeOptions();

struct OptimizeReport {
  bool simulated = false;
  GainDesign design;                      // the proxy optimum (objective "proxy")
  std::optional<SimulatedDesign> search;  // objective "simulated"
  bool feasible() const { return simulated ? search->best.feasible : design.feasible; }
  // Why infeasible.
  const std::string& message() const { return simulated ? search->proxy.message : design.message; }
};

// Validates the request and runs the design; an infeasible problem is a result
// (feasible() false), not an exception.
OptimizeReport RunOptimize(const OptimizeRequest& request, const Stop& stop = {});

// gx, gv, rho_v, beta_v, criterion, jhat, c_plus, c_minus, converged, active_constraints,
// message.
nlohmann::json ToJson(const GainDesign& design);
// The --json: the design with feasible = true (and, for the simulated objective,
// total_abs_error, evaluations, improvement, n and the proxy design with its E); for an
// infeasible problem {feasible: false, message}.
nlohmann::json ToJson(const OptimizeRequest& request, const OptimizeReport& report);

}  // namespace platoon::commands
