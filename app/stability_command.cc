// `platoon stability`: Theorem stability-3rd-order, the circular and path spectra and,
// optionally, the numerical flock-stability probe.

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/circular_spectrum.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/analysis/stability.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct StabilityArgs {
  FieldOptions fields;
  bool json = false;
  bool flock = false;
  std::vector<std::int64_t> flock_n;
  std::int64_t path_cap = 2000;
  bool no_path = false;
};

const char* Holds(bool ok) { return ok ? "holds" : "FAILS"; }

// Six significant digits for reading; --json carries the full precision.
std::string Num(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : FormatNumber(x); }

nlohmann::json Nullable(const std::optional<double>& x) {
  return x ? nlohmann::json(*x) : nlohmann::json(nullptr);
}

int RunStability(const StabilityArgs& args) {
  SimulationSpec spec;
  args.fields.Apply(spec);
  const PlatoonParams& p = spec.model;
  p.Validate();
  RequireAtLeast("path_cap", args.path_cap, 1);
  const std::vector<std::int64_t> ladder =
      args.flock_n.empty() ? DefaultFlockLadder() : args.flock_n;
  const bool flock = args.flock || !args.flock_n.empty();

  const StabilityConditions c = CheckStability(p);
  // Above the cap the dense solve would take minutes: text mode refuses (exit 2, the message
  // names the way out), JSON mode reports the path spectrum as skipped so scripts still get
  // the rest.
  std::optional<std::string> path_skipped;
  if (args.no_path) {
    path_skipped = "--no-path";
  } else if (p.n > args.path_cap) {
    if (!args.json) ComputePathSpectrum(p, args.path_cap);  // throws the cap error
    path_skipped = fmt::format("n = {} exceeds --path-cap {}", p.n, args.path_cap);
  }
  // The probe checks its ladder before simulating, so bad --flock-n fails before the
  // dense path solve.
  std::optional<FlockProbe> probe;
  if (flock) probe = ProbeFlockStability(p, ladder);
  const double circular_max_real = CircularMaxReal(p);
  std::optional<PathSpectrum> path;
  if (!path_skipped) path = ComputePathSpectrum(p, args.path_cap);

  if (args.json) {
    nlohmann::json j;
    j["stable"] = c.stable;
    j["conditions"] = {{"I", c.condition_i}, {"II", c.condition_ii}, {"III", c.condition_iii}};
    j["margin"] = c.margin;  // NaN (gv <= 0) is written as null
    j["critical_friction"] = Nullable(c.critical_friction);
    j["rho_v_range"] = c.rho_v_range
                           ? nlohmann::json::array({c.rho_v_range->first, c.rho_v_range->second})
                           : nlohmann::json(nullptr);
    j["circular_max_real"] = circular_max_real;
    j["path_max_real"] = path ? nlohmann::json(path->max_real) : nlohmann::json(nullptr);
    if (path_skipped) j["path_skipped"] = *path_skipped;
    if (probe) {
      j["flock"] = {{"n", probe->n},
                    {"max_error", probe->max_error},
                    {"growth", probe->growth},
                    {"exponential_rate", probe->exponential_rate},
                    {"power_exponent", probe->power_exponent}};
    }
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }

  std::cout << fmt::format(
      "platoon stability: N = {}, a = {}, gx = {}, gv = {}, rho_x = {}, rho_v = {}\n", p.n,
      Num(p.friction), Num(p.gx), Num(p.gv), Num(p.rho_x), Num(p.rho_v));
  std::cout << "verdict: " << c.verdict << "\n\n";
  std::cout << "Theorem stability-3rd-order (circular system, all N):\n";
  std::cout << fmt::format("  I    a > 0, gx > 0, gv > 0, a > gx/gv           {}{}\n",
                           Holds(c.condition_i),
                           p.gv > 0 ? fmt::format(" (gx/gv = {})", Num(p.gx / p.gv)) : "");
  std::cout << fmt::format("  II   rho_x = 1/2                                {} (rho_x = {})\n",
                           Holds(c.condition_ii), Num(p.rho_x));
  std::cout << fmt::format(
      "  III  |1 - 2 rho_v| < (a gv - gx)/sqrt(2 gv^3)  {} (|1 - 2 rho_v| = {}, margin = {})\n",
      Holds(c.condition_iii), Num(std::abs(c.beta_v)), Num(c.margin));
  std::cout << fmt::format("  critical friction: {}\n",
                           c.critical_friction ? Num(*c.critical_friction) : "none");
  std::cout << fmt::format(
      "  rho_v range for III: {}\n",
      c.rho_v_range ? fmt::format("({}, {})", Num(c.rho_v_range->first), Num(c.rho_v_range->second))
                    : "empty");
  std::cout << fmt::format("circular spectrum: max Re(nu) over modes m = 1..N = {}\n",
                           Num(circular_max_real));
  if (path) {
    std::cout << fmt::format(
        "path spectrum ({} eigenvalues, dense): max Re = {} (non-normal: eigenvalues do not "
        "bound the transient)\n",
        path->eigenvalues.size(), Num(path->max_real));
  } else {
    std::cout << "path spectrum: skipped (" << *path_skipped << ")\n";
  }
  if (probe) {
    std::cout << fmt::format("flock probe (leader step, max_t |z_0 - z_N|): {}\n", probe->growth);
    for (std::size_t i = 0; i < probe->n.size(); ++i) {
      std::cout << fmt::format("  N = {:>6}  max error = {:<12} [m]{}\n", probe->n[i],
                               Num(probe->max_error[i]), probe->diverged[i] ? "  diverged" : "");
    }
    std::cout << fmt::format(
        "  fits: log error ~ {} N (residual {}), log error ~ {} log N (residual {}); "
        "{:.2f} s\n",
        Num(probe->exponential_rate), Num(probe->exponential_residual), Num(probe->power_exponent),
        Num(probe->power_residual), probe->wall_seconds);
  }
  return kExitOk;
}

}  // namespace

Runner AddStabilityCommand(CLI::App& app) {
  auto args = std::make_shared<StabilityArgs>();
  CLI::App* cmd = app.add_subcommand(
      "stability",
      "Check Theorem stability-3rd-order (conditions I-III, margin, critical friction), the "
      "circular and path spectra and optionally probe flock stability by simulation.\n"
      "Exit status: 0 whatever the verdict (the verdict is data), 2 bad input.");
  args->fields.Register(*cmd, {FieldGroup::kModel});
  cmd->add_flag("--json", args->json,
                "print stable, conditions {I, II, III}, margin, critical_friction, rho_v_range, "
                "circular_max_real, path_max_real [, path_skipped] [, flock] as JSON");
  cmd->add_flag("--flock", args->flock,
                "simulate the leader step for a ladder of N and classify the growth of "
                "max_t |z_0 - z_N| as exponential or sub-exponential");
  cmd->add_option("--flock-n", args->flock_n,
                  "platoon sizes of the flock probe, comma separated and increasing (implies "
                  "--flock)")
      ->delimiter(',')
      ->default_str("25,50,100,200,400");
  cmd->add_option("--path-cap", args->path_cap,
                  "largest N for the dense path spectrum; its cost grows like (3N)^3: about "
                  "1 s at N = 250, 10 s at N = 500, many minutes at N = 2000")
      ->default_str("2000");
  cmd->add_flag("--no-path", args->no_path, "skip the dense path spectrum");
  cmd->footer(
      "The topology option is irrelevant here: the theorem and circular spectrum are for the "
      "ring, the path spectrum and flock probe for the path. With N above --path-cap and no "
      "--no-path, text mode exits 2; --json reports path_max_real = null and a path_skipped "
      "reason.");
  return [args]() { return RunStability(*args); };
}

}  // namespace platoon::cli
