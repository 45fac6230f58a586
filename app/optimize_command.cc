#include <fmt/format.h>

#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>
#include "cli_support.h"
#include "commands.h"

#include "platoon/design/gain_optimizer.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct OptimizeArgs {
  GainDesignProblem problem;
  std::string objective = "proxy";
  std::int64_t n = 100;
  int max_evaluations = 60;
  bool json = false;
};

nlohmann::json DesignJson(const GainDesign& d) {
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

void PrintDesign(const std::string& title, const GainDesign& d) {
  fmt::print("{}: gx = {:.6g}, gv = {:.6g}, rho_v = {:.6g} (beta_v = {:.6g})\n", title, d.gx, d.gv,
             d.rho_v, d.beta_v);
  fmt::print("  criterion 1/gx^2 + 2a/(gv^2 beta_v^2 gx) = {:.8g}, Jhat = {:.8g}\n", d.criterion,
             d.jhat);
  fmt::print("  c+ = {:.6g}, c- = {:.6g} vehicles/s; {} ({})\n", d.c_plus, d.c_minus,
             d.converged ? "converged" : "NOT converged", d.message);
  for (const std::string& c : d.active_constraints) fmt::print("  active: {}\n", c);
}

int RunOptimize(const OptimizeArgs& args) {
  args.problem.Validate();
  if (args.objective != "proxy" && args.objective != "simulated") {
    ThrowInvalid("objective", fmt::format("\"{}\"", args.objective),
                 "must be \"proxy\" or \"simulated\"");
  }
  if (args.objective == "proxy") {
    const GainDesign d = OptimizeGains(args.problem);
    if (!d.feasible) {
      std::cerr << "platoon: optimize: " << d.message << "\n";
      if (args.json) {
        std::cout << nlohmann::json{{"feasible", false}, {"message", d.message}}.dump(2) << '\n';
      }
      return kExitNumerical;
    }
    if (args.json) {
      nlohmann::json j = DesignJson(d);
      j["feasible"] = true;
      std::cout << j.dump(2) << '\n';
    } else {
      PrintDesign("proxy optimum (eq. finalCrit)", d);
    }
    return kExitOk;
  }
  RequireAtLeast("n", args.n, 1);
  const SimulatedDesign s = OptimizeSimulated(args.problem, args.n, args.max_evaluations);
  if (!s.best.feasible) {
    std::cerr << "platoon: optimize: " << s.proxy.message << "\n";
    return kExitNumerical;
  }
  if (args.json) {
    nlohmann::json j = DesignJson(s.best);
    j["feasible"] = true;
    j["total_abs_error"] = s.total_abs_error;
    j["evaluations"] = s.evaluations;
    j["improvement"] = s.improvement;
    j["n"] = args.n;
    nlohmann::json proxy = DesignJson(s.proxy);
    proxy["total_abs_error"] = s.proxy_total_abs_error;
    j["proxy"] = proxy;
    std::cout << j.dump(2) << '\n';
  } else {
    PrintDesign("proxy optimum (start)", s.proxy);
    fmt::print("  E(N = {}) = {:.10g}\n", args.n, s.proxy_total_abs_error);
    PrintDesign("simulated optimum", s.best);
    fmt::print("  E(N = {}) = {:.10g}: {:.3f}% below the proxy optimum ({} simulations)\n", args.n,
               s.total_abs_error, 100.0 * s.improvement, s.evaluations);
  }
  return kExitOk;
}

}  // namespace

Runner AddOptimizeCommand(CLI::App& app) {
  auto args = std::make_shared<OptimizeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "optimize",
      "Design gx, gv and rho_v (rho_x = 1/2): minimize the paper's criterion 1/gx^2 + "
      "2a/(gv^2 beta_v^2 gx) (eq. finalCrit) under the stability conditions tightened by epsilon "
      "(eq. modStabCrit), or the simulated total absolute error E(N).\nExit status: 0 done, 2 "
      "bad input, 3 infeasible.");
  cmd->add_option("--friction", args->problem.friction, "vehicle friction a [1/s]")
      ->capture_default_str();
  cmd->add_option("--gain-max", args->problem.gain_max, "upper bound on gx and gv")
      ->capture_default_str();
  cmd->add_option("--epsilon", args->problem.epsilon, "margin on every strict inequality")
      ->capture_default_str();
  cmd->add_option("--objective", args->objective,
                  "proxy (eq. finalCrit) or simulated (E(N) of the leader step, COBYLA from the "
                  "proxy optimum)")
      ->capture_default_str();
  cmd->add_option("--n", args->n, "platoon size for --objective simulated")->capture_default_str();
  cmd->add_option("--max-evaluations", args->max_evaluations,
                  "simulations allowed for --objective simulated")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print the design as JSON");
  return [args]() { return RunOptimize(*args); };
}

}  // namespace platoon::cli
