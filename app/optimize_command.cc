#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/optimize.h"

namespace platoon::cli {
namespace {

struct OptimizeArgs {
  CommandOptions<commands::OptimizeRequest> options;
  bool json = false;
};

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
  commands::OptimizeRequest request;
  args.options.Apply(request);
  const commands::OptimizeReport report = commands::RunOptimize(request);
  if (!report.feasible()) {
    std::cerr << "platoon: optimize: " << report.message() << "\n";
    // The simulated objective prints no JSON for an infeasible problem.
    if (args.json && !report.simulated) {
      std::cout << commands::ToJson(request, report).dump(2) << '\n';
    }
    return kExitNumerical;
  }
  if (args.json) {
    std::cout << commands::ToJson(request, report).dump(2) << '\n';
    return kExitOk;
  }
  if (!report.simulated) {
    PrintDesign("proxy optimum (eq. finalCrit)", report.design);
    return kExitOk;
  }
  const SimulatedDesign& s = *report.search;
  PrintDesign("proxy optimum (start)", s.proxy);
  fmt::print("  E(N = {}) = {:.10g}\n", request.n, s.proxy_total_abs_error);
  PrintDesign("simulated optimum", s.best);
  fmt::print("  E(N = {}) = {:.10g}: {:.3f}% below the proxy optimum ({} simulations)\n", request.n,
             s.total_abs_error, 100.0 * s.improvement, s.evaluations);
  return kExitOk;
}

}  // namespace

Runner AddOptimizeCommand(CLI::App& app) {
  auto args = std::make_shared<OptimizeArgs>();
  const commands::CommandHelp& help = commands::OptimizeHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name),
      std::string(help.summary) + "\nExit status: 0 done, 2 bad input, 3 infeasible.");
  args->options.Register(*cmd, commands::OptimizeOptions());
  cmd->add_flag("--json", args->json, "print the design as JSON");
  return [args]() { return RunOptimize(*args); };
}

}  // namespace platoon::cli
