#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/json.h"
#include "platoon/common/csv_table.h"
#include "platoon/common/validation.h"
#include "platoon/study/sweep.h"

namespace platoon::cli {
namespace {

struct SweepArgs {
  FieldOptions fields;
  std::vector<std::string> params;
  std::vector<std::string> values;
  std::string metrics = "total_abs_error,half_period,stable";
  int threads = 0;
  std::string out;
  bool resume = false;
  bool json = false;
  TransientOptions transient;
};

int RunSweepCommand(const SweepArgs& args) {
  SimulationSpec model;
  args.fields.Apply(model);
  SweepSpec spec;
  spec.base = model.model;
  spec.threads = args.threads;
  spec.transient = args.transient;
  spec.transient.solver.integrator = model.solver.integrator;
  if (args.params.size() != args.values.size()) {
    ThrowInvalid("param", fmt::format("{} times", args.params.size()),
                 fmt::format("each --param needs one --values (got {})", args.values.size()));
  }
  for (std::size_t i = 0; i < args.params.size(); ++i) {
    spec.axes.push_back(ParseSweepAxis(args.params[i], args.values[i]));
  }
  spec.metrics = SplitCsvLine(args.metrics);
  if (args.out.empty()) ThrowInvalid("out", "\"\"", "a sweep needs --out FILE.csv");
  spec.Validate();

  InstallInterruptHandler();
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const auto progress = [&](const SweepProgress& p) {
    const double pct = 100.0 * static_cast<double>(p.done) / static_cast<double>(p.total);
    if (tty) {
      const int width = 30;
      const int filled = static_cast<int>(width * p.done / std::max<std::int64_t>(1, p.total));
      fmt::print(stderr, "\rsweep [{}{}] {}/{} ({:.0f}%), {:.0f} s elapsed, ETA {:.0f} s ",
                 std::string(filled, '#'), std::string(width - filled, '.'), p.done, p.total, pct,
                 p.elapsed_seconds, p.eta_seconds);
    } else {
      fmt::print(stderr, "sweep: {}/{} points ({:.0f}%), {:.1f} s elapsed, ETA {:.1f} s\n", p.done,
                 p.total, pct, p.elapsed_seconds, p.eta_seconds);
    }
  };
  const SweepOutcome o =
      RunSweep(spec, args.out, args.resume, progress, [] { return Interrupted(); });
  if (tty) fmt::print(stderr, "\n");
  for (const auto& [metric, reason] : o.not_applicable)
    fmt::print(stderr, "sweep: {} left empty where it does not apply: {}\n", metric, reason);
  for (const PointFailure& f : o.failed)
    fmt::print(stderr, "sweep: point {} failed: {}\n", f.point, f.message);
  if (args.json) {
    nlohmann::json failed = nlohmann::json::array();
    for (const PointFailure& f : o.failed)
      failed.push_back({{"index", f.index}, {"point", f.point}, {"error", f.message}});
    nlohmann::json j = {{"total", o.total},
                        {"computed", o.computed},
                        {"reused", o.reused},
                        {"interrupted", o.interrupted},
                        {"wall_seconds", o.wall_seconds},
                        {"out", args.out},
                        {"threads", spec.threads},
                        {"workers", o.workers},
                        {"not_applicable", o.not_applicable},
                        {"failed", failed}};
    std::cout << j.dump(2) << '\n';
  } else {
    fmt::print(stderr, "sweep: {} of {} points in {} ({} computed, {} reused), {:.2f} s\n",
               o.computed + o.reused, o.total, args.out, o.computed, o.reused, o.wall_seconds);
  }
  if (o.interrupted) {
    fmt::print(stderr, "sweep: interrupted; run again with --resume to finish\n");
    return kExitInterrupted;
  }
  if (!o.failed.empty()) {
    fmt::print(stderr, "sweep: {} points failed; run again with --resume to retry them\n",
               o.failed.size());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

Runner AddSweepCommand(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  std::string metric_help =
      "comma-separated metrics per point (a metric that does not apply "
      "to a point leaves its cell empty):";
  for (const Metric& m : MetricTable()) {
    metric_help += fmt::format("\n  {} [{}]: {} ({})", m.name, m.unit, m.help, NeedsText(m.needs));
  }
  std::string param_help = "parameter to sweep (repeat with --values for a grid):";
  for (const SweepableParam& p : SweepableParams())
    param_help += fmt::format("\n  {}: {}", p.name, p.help);
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Sweep model parameters over a grid and compute transient and stability metrics at every "
      "point, in parallel; the CSV is appended point by point and --resume completes an "
      "interrupted sweep.");
  cmd->add_option("--param", args->params, param_help)->required();
  cmd->add_option("--values", args->values,
                  "values of the matching --param: start:stop:count (e.g. 1.4:2.8:29) or a list "
                  "(0.34,0.36,0.38)")
      ->required();
  cmd->add_option("--metrics", args->metrics, metric_help)->capture_default_str();
  cmd->add_option("--threads", args->threads,
                  fmt::format("worker threads (0: all cores; at most the number of points and {})",
                              ThreadPoolEvaluator::kMaxThreads))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "CSV file: header = swept parameters, then the metrics")
      ->required();
  cmd->add_flag("--resume", args->resume, "keep the finished rows of --out and compute the rest");
  cmd->add_option("--error-rtol", args->transient.error_rtol, "relative accuracy of E")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print a JSON summary on stdout");
  args->fields.Register(*cmd, {FieldGroup::kModel}, {"integrator"});
  return [args]() { return RunSweepCommand(*args); };
}

}  // namespace platoon::cli
