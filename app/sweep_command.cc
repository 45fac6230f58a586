#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/json.h"
#include "platoon/commands/sweep.h"
#include "platoon/common/csv_table.h"
#include "platoon/common/validation.h"
#include "platoon/study/sweep.h"

namespace platoon::cli {
namespace {

struct SweepArgs {
  CommandOptions<commands::SweepRequest> options;
  bool json = false;
};

int RunSweepCommand(const SweepArgs& args) {
  commands::SweepRequest request;
  args.options.Apply(request);
  const SweepSpec spec = commands::MakeSweepSpec(request, /*require_out=*/true);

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
      RunSweep(spec, request.out, request.resume, progress, [] { return Interrupted(); });
  if (tty) fmt::print(stderr, "\n");
  for (const auto& [metric, reason] : o.not_applicable)
    fmt::print(stderr, "sweep: {} left empty where it does not apply: {}\n", metric, reason);
  for (const PointFailure& f : o.failed)
    fmt::print(stderr, "sweep: point {} failed: {}\n", f.point, f.message);
  if (args.json) {
    std::cout << commands::SweepJson(request, o).dump(2) << '\n';
  } else {
    fmt::print(stderr, "sweep: {} of {} points in {} ({} computed, {} reused), {:.2f} s\n",
               o.computed + o.reused, o.total, request.out, o.computed, o.reused, o.wall_seconds);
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
  const commands::CommandHelp& help = commands::SweepHelp();
  CLI::App* cmd = app.add_subcommand(std::string(help.name), std::string(help.summary));
  const auto own = [](const OptionInfo& o) { return o.group.empty(); };
  const auto model = [](const OptionInfo& o) { return !o.group.empty(); };
  args->options.Register(*cmd, commands::SweepOptions(), own);
  for (const char* name : {"param", "values", "out"}) args->options.option(name)->required();
  cmd->add_flag("--json", args->json, "print a JSON summary on stdout");
  args->options.Register(*cmd, commands::SweepOptions(), model);
  return [args]() { return RunSweepCommand(*args); };
}

}  // namespace platoon::cli
