// `platoon frequency`: transfer functions of the platoon (Bode data and plot), their H-infinity
// norms, local string stability, and the growth of the norm with N.

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "gnuplot.h"
#include "platoon/commands/frequency.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct FrequencyArgs {
  CommandOptions<commands::FrequencyRequest> options;
  bool json = false;
};

std::string NormText(const VehicleNorm& v) {
  const std::string norm = v.hinf_norm
                               ? FormatNumber(*v.hinf_norm)
                               : fmt::format("e^{:.6g} (beyond the double range)", v.log_hinf_norm);
  const std::string at = std::isinf(v.peak_frequency)
                             ? "the limit omega -> inf"
                             : fmt::format("omega = {} rad/s", FormatNumber(v.peak_frequency));
  return fmt::format("vehicle {}: ||G||_inf = {} at {}", v.vehicle, norm, at);
}

void PrintGrowth(const commands::FrequencyRequest& request, const commands::FrequencyRun& run) {
  const HinfGrowth& g = run.growth;
  std::cout << fmt::format("||G_N||_inf, input {}, output {}:\n", run.input.Name(),
                           FrequencyOutputName(run.output));
  for (const GrowthPoint& p : g.points) {
    if (!p.reason.empty()) {
      std::cout << fmt::format("  N = {}: no norm: {}\n", p.n, p.reason);
      continue;
    }
    std::cout << fmt::format(
        "  N = {}: {} (omega = {} rad/s)\n", p.n,
        p.hinf_norm ? FormatNumber(*p.hinf_norm) : fmt::format("e^{:.6g}", p.log_hinf_norm),
        FormatNumber(p.peak_frequency));
  }
  if (g.growth) {
    std::cout << fmt::format(
        "growth: {} (ln-ln slope p = {:.4g}, ln growth per vehicle r = {:.4g})\n",
        GrowthClassName(g.growth->growth_class), g.growth->exponent, g.growth->rate);
  } else {
    std::cout << "growth: not classified: " << g.reason << '\n';
  }
  if (!request.out.empty()) std::cout << "wrote " << request.out << '\n';
}

void PrintNorms(const commands::FrequencyRequest& request, const commands::FrequencyRun& run) {
  const HinfResult& r = run.norms;
  std::cout << fmt::format("input {}, output {}, N = {}\n", run.input.Name(),
                           FrequencyOutputName(run.output), run.params.n);
  if (r.stability.stable) {
    std::cout << fmt::format("stability ({}): {}\n", StabilityBasisName(r.stability.method),
                             *r.stability.stable ? "stable" : "not stable: " + r.stability.reason);
  } else {
    std::cout << fmt::format("stability ({}): undecided: {}\n",
                             StabilityBasisName(r.stability.method), r.stability.reason);
  }
  if (r.reason.empty()) {
    for (const VehicleNorm& v : r.per_vehicle) std::cout << NormText(v) << '\n';
  } else {
    std::cout << "H-infinity norm: none: " << r.reason << '\n';
  }
  if (run.output == FrequencyOutput::kGap) {
    if (r.local_string_stability) {
      const StringStability& s = *r.local_string_stability;
      std::cout << fmt::format(
          "local string stability: {} (worst ||G_i / G_(i-1)||_inf = {} at vehicle {}, omega = {} "
          "rad/s)\n",
          s.stable ? "yes" : "no", FormatNumber(s.worst_value), s.worst_vehicle,
          FormatNumber(s.worst_frequency));
    } else {
      std::cout << "local string stability: not evaluated: " << r.string_stability_reason << '\n';
    }
  }
  std::cout << fmt::format(
      "search grid: {} points in [{}, {}] rad/s{}\n", r.points, FormatNumber(r.omega_min),
      FormatNumber(r.omega_max),
      request.omega.empty() ? "" : " (the given grid, every interval cut to 250 per decade)");
  if (!request.out.empty()) std::cout << "wrote " << request.out << '\n';
  if (!request.plot.empty()) std::cout << "wrote " << request.plot << '\n';
}

// One N of the model family's route (commands::RunFamilyFrequency).
void PrintFamily(const commands::FrequencyRequest& request, const commands::FrequencyRun& run) {
  const FamilyFrequency& f = *run.family;
  std::cout << fmt::format("input leader, output {}, N = {} (the model family's analysis)\n",
                           run.gamma ? "gamma" : "position", run.params.n);
  if (f.stability.stable) {
    std::cout << fmt::format("stability ({}): {}\n", StabilityBasisName(f.stability.method),
                             *f.stability.stable ? "stable" : "not stable: " + f.stability.reason);
  } else {
    std::cout << fmt::format("stability ({}): undecided: {}\n",
                             StabilityBasisName(f.stability.method), f.stability.reason);
  }
  if (f.hinf_norm) {
    std::cout << fmt::format("||T_0N||_inf = {} at omega = {} rad/s\n", FormatNumber(*f.hinf_norm),
                             FormatNumber(f.peak_frequency));
  } else {
    std::cout << "H-infinity norm: none: " << f.reason << '\n';
  }
  if (f.string_stable) {
    std::cout << fmt::format(
        "string stable: {} (sup |Gamma_i| <= 1 for every i >= 2; worst {} at vehicle {}, omega "
        "= {} rad/s{})\n",
        *f.string_stable ? "yes" : "no", FormatNumber(f.worst.value), f.worst.vehicle,
        FormatNumber(f.worst.frequency),
        f.identical_following ? "; identical predecessor following: every Gamma_i, i >= 2, is Gamma"
                              : "");
  } else if (f.reason.empty()) {
    std::cout << "string stability: not evaluated: N = 1: no ratio Gamma_i with i >= 2\n";
  }
  std::cout << fmt::format(
      "search grid: {} points in [{}, {}] rad/s{}\n", f.points, FormatNumber(f.omega_min),
      FormatNumber(f.omega_max),
      request.omega.empty() ? "" : " (the given grid, every interval cut to 250 per decade)");
  if (!request.out.empty()) std::cout << "wrote " << request.out << '\n';
  if (!request.plot.empty()) std::cout << "wrote " << request.plot << '\n';
}

// --min-headway (analysis/minimum_headway.h).
void PrintMinimumHeadway(const commands::FrequencyRun& run) {
  const MinimumHeadway& m = *run.headway;
  std::cout << fmt::format("minimum string-stable headway, N = {} (the model family's analysis)\n",
                           run.params.n);
  if (!m.min_headway) {
    std::cout << "min headway: none: " << m.reason << '\n';
  } else if (!m.attained) {
    std::cout << fmt::format("min headway: 0 s (infimum): {}\n", m.reason);
  } else {
    std::cout << fmt::format(
        "min headway: {} s (not string stable at {} s; relative tolerance {})\n",
        FormatNumber(*m.min_headway), FormatNumber(m.lower), FormatNumber(m.rtol));
    if (m.at_minimum && m.at_minimum->string_stable) {
      const FamilyFrequency& f = *m.at_minimum;
      std::cout << fmt::format("at it: sup |Gamma_i| = {} at vehicle {}, omega = {} rad/s\n",
                               FormatNumber(f.worst.value), f.worst.vehicle,
                               FormatNumber(f.worst.frequency));
    }
  }
  std::cout << fmt::format("headway cap {} s; {} frequency analyses\n", FormatNumber(m.cap),
                           m.analyses);
}

int RunFrequency(const FrequencyArgs& args) {
  commands::FrequencyRequest request;
  args.options.Apply(request);
  InstallInterruptHandler();
  const commands::FrequencyRun run =
      commands::RunFrequency(request, /*bode=*/false, RenderBode, [] { return Interrupted(); });
  if (run.stopped) {
    std::cerr << "platoon: interrupted; no output written\n";
    return kExitInterrupted;
  }
  if (args.json) {
    std::cout << commands::ToJson(request, run).dump(2) << '\n';
  } else if (run.headway) {
    PrintMinimumHeadway(run);
  } else if (run.growth_mode) {
    PrintGrowth(request, run);
  } else if (run.family) {
    PrintFamily(request, run);
  } else {
    PrintNorms(request, run);
  }
  return kExitOk;
}

}  // namespace

Runner AddFrequencyCommand(CLI::App& app) {
  auto args = std::make_shared<FrequencyArgs>();
  const commands::CommandHelp& help = commands::FrequencyHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name),
      std::string(help.summary) +
          "\nExit status: 0 done (also when the platoon is unstable: the norm is then absent "
          "with the reason), 2 bad input, 130 interrupted.");
  const auto model = [](const OptionInfo& o) { return !o.group.empty(); };
  const auto own = [](const OptionInfo& o) { return o.group.empty(); };
  args->options.Register(*cmd, commands::FrequencyOptionsTable(), model);
  args->options.Register(*cmd, commands::FrequencyOptionsTable(), own);
  cmd->add_flag("--json", args->json,
                "print JSON: hinf_norm, peak_frequency (last listed vehicle), per_vehicle, "
                "local_string_stable (output gap), stable (reason when no norm); with --n-list "
                "{points, growth}");
  cmd->footer(std::string(help.footer));
  return [args]() { return RunFrequency(*args); };
}

}  // namespace platoon::cli
