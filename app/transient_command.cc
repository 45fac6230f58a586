#include <fmt/format.h>

#include <unistd.h>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/transient.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct TransientArgs {
  CommandOptions<commands::TransientRequest> options;
  bool json = false;
};

void PrintPoint(const commands::TransientPoint& point) {
  const TransientReport& r = point.report;
  const auto& m = r.measured;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto at = [nan](const std::vector<double>& v, std::size_t k) {
    return k < v.size() ? v[k] : nan;
  };
  const TransientPrediction p =
      r.predicted.value_or(TransientPrediction{nan, nan, nan, nan, nan, nan, nan});
  const auto num = [](double x, int digits) {
    return std::isfinite(x) ? fmt::format("{:.{}g}", x, digits) : std::string("-");
  };
  if (r.predicted) {
    fmt::print("N = {}: c+ = {:.6g}, c- = {:.6g} vehicles/s\n", point.n, p.c_plus, p.c_minus);
  } else {
    fmt::print("N = {}: predictions not applicable: {}\n", point.n, r.prediction_reason);
  }
  fmt::print(
      "  half period T      predicted {:<14} measured {}\n"
      "  first amplitude A1 predicted {:<14} measured {}\n"
      "  ratio A2/A1        predicted {:<14} measured {}\n"
      "  ratio A3/A2        predicted {:<14} measured {}\n"
      "  total abs error E  predicted {:<14} measured {}\n"
      "  simulated to t = {:.6g} s: {}, {} steps, {:.3f} s\n",
      num(p.half_period, 8), num(m.half_period_found ? m.half_period : nan, 8),
      num(p.first_amplitude, 8), num(at(m.amplitudes, 0), 8), num(p.amplitude_ratio, 8),
      num(at(m.amplitude_ratios, 0), 8), num(p.amplitude_ratio, 8),
      num(at(m.amplitude_ratios, 1), 8), num(p.total_abs_error, 8),
      m.status == SimulationStatus::kCompleted
          ? fmt::format("{:.10g} (tail {:.2g}, {})", m.total_abs_error, m.tail_estimate,
                        m.converged ? "converged" : "horizon reached")
          : fmt::format("- (not measured: the run ended {})", StatusName(m.status)),
      m.t_final,
      StatusName(m.status), m.stats.steps, m.stats.wall_seconds);
}

int RunTransient(const TransientArgs& args) {
  commands::TransientRequest request;
  args.options.Apply(request);
  InstallInterruptHandler();
  commands::TransientCallbacks callbacks;
  callbacks.start = [](std::int64_t n, std::size_t sizes) {
    if (sizes > 1 && ::isatty(2)) fmt::print(stderr, "transient: N = {} ...\n", n);
  };
  if (!args.json) callbacks.done = PrintPoint;
  const commands::TransientRun run = commands::RunTransient(
      request, [] { return Interrupted(); }, callbacks);
  if (run.stopped) {
    std::cerr << "platoon: interrupted; no output written\n";
    return kExitInterrupted;
  }
  if (args.json) std::cout << commands::ToJson(request, run).dump(2) << '\n';
  // A run that diverged or hit the step limit measured nothing: exit 3, as simulate does.
  for (const commands::TransientPoint& point : run.points) {
    const SimulationStatus status = point.report.measured.status;
    if (status != SimulationStatus::kCompleted) {
      std::cerr << fmt::format("platoon: transient at N = {} ended {} ({}); E, T and A are not "
                               "measured\n",
                               point.n, StatusName(status), StatusMeaning(status));
      return kExitNumerical;
    }
  }
  return kExitOk;
}

}  // namespace

Runner AddTransientCommand(CLI::App& app) {
  auto args = std::make_shared<TransientArgs>();
  const commands::CommandHelp& help = commands::TransientHelp();
  CLI::App* cmd = app.add_subcommand(std::string(help.name), std::string(help.summary));
  args->options.Register(*cmd, commands::TransientOptionsTable());
  cmd->add_flag("--json", args->json,
                "JSON {predicted, measured, relative_errors} (an array with --n-list)");
  return [args]() { return RunTransient(*args); };
}

}  // namespace platoon::cli
