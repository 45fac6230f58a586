// `platoon stability`: Theorem stability-3rd-order, the circular and path spectra and,
// optionally, the numerical flock-stability probe.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <complex>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/stability.h"
#include "platoon/commands/stability.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct StabilityArgs {
  CommandOptions<commands::StabilityRequest> options;
  bool json = false;
};

const char* Holds(bool ok) { return ok ? "holds" : "FAILS"; }

// Six significant digits for reading; --json carries the full precision.
std::string Num(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : FormatNumber(x); }

int RunStability(const StabilityArgs& args) {
  commands::StabilityRequest request;
  args.options.Apply(request);
  // Text mode refuses an N above the path cap (exit 2, the message names the way out); JSON
  // mode reports the path spectrum as skipped so that scripts still get the rest.
  const commands::StabilityReport report =
      commands::RunStability(request, /*cap_is_error=*/!args.json);
  if (args.json) {
    std::cout << commands::ToJson(report).dump(2) << '\n';
    return kExitOk;
  }
  const PlatoonParams& p = report.params;
  const std::optional<PathSpectrum>& path = report.path;
  const std::optional<std::string>& path_skipped = report.path_skipped;
  const std::optional<FlockProbe>& probe = report.flock;
  const StabilityVerdict& poles = report.path_verdict;

  std::cout << fmt::format(
      "platoon stability: N = {}, a = {}, gx = {}, gv = {}, rho_x = {}, rho_v = {}{}\n", p.n,
      Num(p.friction), Num(p.gx), Num(p.gv), Num(p.rho_x), Num(p.rho_v),
      p.identical() ? "" : " (nominal; per-vehicle values differ)");
  std::cout << fmt::format("stable: {} (by {})\n",
                           report.stable ? (*report.stable ? "yes" : "no") : "undecided",
                           report.stable_basis);
  const StabilityVerdict& here = report.ring_verdict ? *report.ring_verdict : poles;
  std::cout << fmt::format(
      "stable for every N: {}; stable at this N: {} (the Theorem decides every N at once; the "
      "poles decide this platoon alone, which can be stable while longer ones are not)\n",
      report.conditions ? (report.conditions->stable ? "yes" : "no") : "not decided (theorem n/a)",
      here.stable ? (*here.stable ? "yes" : "no") : "undecided");
  if (report.conditions) {
    const StabilityConditions& c = *report.conditions;
    std::cout << "verdict: " << c.verdict << "\n\n";
    std::cout << "Theorem stability-3rd-order (circular system, all N):\n";
    std::cout << fmt::format("  I    a > 0, gx > 0, gv > 0, a > gx/gv           {}{}\n",
                             Holds(c.condition_i),
                             p.gv > 0 ? fmt::format(" (gx/gv = {})", Num(p.gx / p.gv)) : "");
    std::cout << fmt::format(
        "  II   rho_x = 1/2                                {} (rho_x = {})\n",
        Holds(c.condition_ii), Num(p.rho_x));
    std::cout << fmt::format(
        "  III  |1 - 2 rho_v| < (a gv - gx)/sqrt(2 gv^3)  {} (|1 - 2 rho_v| = {}, margin = {})\n",
        Holds(c.condition_iii), Num(std::abs(c.beta_v)), Num(c.margin));
    std::cout << fmt::format("  critical friction: {}\n",
                             c.critical_friction ? Num(*c.critical_friction) : "none");
    std::cout << fmt::format("  rho_v range for III: {}\n",
                             c.rho_v_range ? fmt::format("({}, {})", Num(c.rho_v_range->first),
                                                         Num(c.rho_v_range->second))
                                           : "empty");
  } else {
    std::cout << "Theorem stability-3rd-order: does not apply (" << report.theorem_reason
              << ")\n";
  }
  if (report.circular_max_real) {
    std::cout << fmt::format("circular spectrum: max Re(nu) over modes m = 1..N = {}\n",
                             Num(*report.circular_max_real));
  } else {
    std::cout << "circular spectrum: does not apply (" << report.circular_reason << ")\n";
  }
  std::cout << fmt::format(
      "path poles ({}): {}{}\n", StabilityBasisName(poles.method),
      poles.stable ? (*poles.stable ? "all in the open left half plane" : "NOT all stable")
                   : "undecided",
      poles.reason.empty() ? "" : " (" + poles.reason + ")");
  if (report.path_rightmost) {
    const RightmostRoot& m = *report.path_rightmost;
    if (m.root) {
      std::cout << fmt::format(
          "rightmost path pole (O(N): argument principle on shifted lines, Newton): {} {} {}j "
          "(none with Re >= {:.9g})\n",
          Num(m.root->real()), m.root->imag() < 0 ? "-" : "+", Num(std::abs(m.root->imag())),
          *m.upper);
    } else if (m.real_part) {
      std::cout << fmt::format("rightmost path pole: Re in [{}, {}] (the pole itself not refined)\n",
                               Num(*m.lower), Num(*m.upper));
    } else {
      std::cout << "rightmost path pole: not estimated (" << m.reason << ")\n";
    }
  }
  if (report.ring_verdict) {
    const StabilityVerdict& ring = *report.ring_verdict;
    std::cout << fmt::format(
        "ring poles ({}): {}{}\n", StabilityBasisName(ring.method),
        ring.stable ? (*ring.stable ? "all in the open left half plane" : "NOT all stable")
                    : "undecided",
        ring.reason.empty() ? "" : " (" + ring.reason + ")");
  }
  if (path) {
    std::cout << fmt::format(
        "path spectrum ({} eigenvalues, dense): max Re = {} (non-normal: eigenvalues do not "
        "bound the transient)\n",
        path->eigenvalues.size(), Num(path->max_real));
  } else {
    std::cout << "path spectrum: skipped (" << *path_skipped << ")\n";
  }
  if (report.delayed) {
    const commands::StabilityReport::Delayed& d = *report.delayed;
    if (d.unstable_roots >= 0) {
      std::cout << fmt::format(
          "delayed platoon (argument principle): {} characteristic roots with Re >= 0\n",
          d.unstable_roots);
    } else {
      std::cout << "delayed platoon (argument principle): " << (d.stable ? "not stable" : "undecided")
                << " (" << d.reason << ")\n";
    }
    if (d.rightmost.rightmost.empty()) {
      std::cout << "rightmost roots: not computed (" << d.rightmost.reason << ")\n";
    } else {
      std::cout << fmt::format("rightmost roots (Chebyshev collocation, {} nodes):", d.rightmost.nodes);
      for (const std::complex<double>& z : d.rightmost.rightmost) {
        std::cout << fmt::format(" {}{:+.6g}j", Num(z.real()), z.imag());
      }
      std::cout << '\n';
    }
  }
  if (report.critical) {
    const CriticalDelay& c = *report.critical;
    const std::string_view field = DelayKindField(report.critical_kind);
    if (c.delay) {
      std::cout << fmt::format(
          "critical {}: {} s, crossing frequency {} rad/s (roots with Re >= 0: {} just below, "
          "{} just above){}\n",
          field, Num(*c.delay), Num(*c.frequency), c.unstable_below, c.unstable_above,
          c.refined ? ""
                    : fmt::format("; not refined: the middle of the bracket [{}, {}] s, the "
                                  "frequency where |det P(j w)| is least",
                                  Num(c.bracket_low), Num(c.bracket_high)));
    } else {
      std::cout << fmt::format("critical {}: none ({})\n", field, c.reason);
    }
  }
  if (!report.flock_reason.empty()) {
    std::cout << "flock probe: not run (" << report.flock_reason << ")\n";
  }
  if (probe) {
    std::cout << fmt::format("flock probe (leader step, max_t |z_0 - z_N|): {}\n",
                             FlockGrowthName(probe->growth));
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
  const commands::CommandHelp& help = commands::StabilityHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name),
      std::string(help.summary) +
          "\nExit status: 0 whatever the verdict (the verdict is data), 2 bad input.");
  const auto model = [](const OptionInfo& o) { return !o.group.empty(); };
  const auto own = [](const OptionInfo& o) { return o.group.empty(); };
  args->options.Register(*cmd, commands::StabilityOptions(), model);
  cmd->add_flag("--json", args->json,
                "print stable, stable_basis, stable_every_n, stable_this_n, conditions {I, II, "
                "III}, margin, critical_friction, rho_v_range [, theorem_reason], "
                "circular_max_real [, circular_reason], path_stable, path_unstable_poles, "
                "path_rightmost_root, path_spectral_abscissa, path_spectral_abscissa_bracket, "
                "path_rightmost_method [, path_rightmost_reason] (the paper's member), "
                "path_max_real [, path_skipped] [, ring_stable, ring_unstable_poles, "
                "ring_stability_method (topology circular)] [, flock] [, delay_stable, "
                "unstable_roots, unstable_roots_method, rightmost_roots, rightmost_roots_method "
                "(delayed members)] [, critical_delay, crossing_frequency, critical_delay_refined, "
                "critical_delay_bracket (--critical-delay)] "
                "as JSON");
  args->options.Register(*cmd, commands::StabilityOptions(), own);
  cmd->footer(std::string(help.footer));
  return [args]() { return RunStability(*args); };
}

}  // namespace platoon::cli
