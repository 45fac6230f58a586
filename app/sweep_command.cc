#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/sweep.h"
#include "platoon/common/csv_table.h"
#include "platoon/common/validation.h"
#include "platoon/io/transient_json.h"
#include "platoon/study/sweep.h"
#if PLATOON_WITH_MPI
#include "platoon/mpi/sweep.h"
#endif

namespace platoon::cli {
namespace {

struct SweepArgs {
  CommandOptions<commands::SweepRequest> options;
  bool json = false;
  bool mpi = false;
};

// The sweep's progress on stderr. On a terminal a live bar, redrawn at most every 0.1 s and
// ended by a newline when the printer goes; on anything else (a log file, a pipe) one line at
// most every 5 s and none for a sweep that ends sooner (the summary line follows anyway), so
// that a million-point sweep does not write a million lines.
class SweepProgressPrinter {
 public:
  static constexpr auto kTerminalInterval = std::chrono::milliseconds(100);
  static constexpr auto kLogInterval = std::chrono::seconds(5);

  SweepProgressPrinter()
      : tty_(::isatty(STDERR_FILENO) != 0), next_(std::chrono::steady_clock::now() + Interval()) {}
  ~SweepProgressPrinter() {
    if (drawn_) fmt::print(stderr, "\n");
  }
  SweepProgressPrinter(const SweepProgressPrinter&) = delete;
  SweepProgressPrinter& operator=(const SweepProgressPrinter&) = delete;

  void operator()(const SweepProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    const bool last = p.done == p.total;
    if (now < next_ && !(tty_ && last)) return;
    next_ = now + Interval();
    const double pct = 100.0 * static_cast<double>(p.done) / static_cast<double>(p.total);
    const double rate = static_cast<double>(p.done - p.reused) / std::max(p.elapsed_seconds, 1e-9);
    if (tty_) {
      const int width = 30;
      const int filled = static_cast<int>(width * p.done / std::max<std::int64_t>(1, p.total));
      fmt::print(stderr, "\rsweep [{}{}] {}/{} ({:.0f}%), {:.1f} points/s, ETA {:.0f} s ",
                 std::string(filled, '#'), std::string(width - filled, '.'), p.done, p.total, pct,
                 rate, p.eta_seconds);
      drawn_ = true;
    } else {
      fmt::print(stderr,
                 "sweep: {}/{} points ({:.0f}%), {:.1f} points/s, {:.0f} s elapsed, ETA {:.0f} s\n",
                 p.done, p.total, pct, rate, p.elapsed_seconds, p.eta_seconds);
    }
  }

 private:
  std::chrono::steady_clock::duration Interval() const {
    return tty_ ? std::chrono::steady_clock::duration(kTerminalInterval)
                : std::chrono::steady_clock::duration(kLogInterval);
  }
  bool tty_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point next_;
};

// What the sweep did, on stderr (and the --json summary on stdout), as the exit code.
int ReportSweep(const SweepArgs& args, const commands::SweepRequest& request,
                const SweepOutcome& o) {
  const std::vector<std::string> lines = commands::SweepMessages(request, o, args.json);
  // The summary line (or the JSON) comes after the per-metric and per-point lines.
  const std::size_t before = o.not_applicable.size() + o.failed.size();
  for (std::size_t i = 0; i < before; ++i) fmt::print(stderr, "{}\n", lines[i]);
  if (args.json) std::cout << commands::SweepJson(request, o).dump(2) << '\n';
  for (std::size_t i = before; i < lines.size(); ++i) fmt::print(stderr, "{}\n", lines[i]);
  if (o.interrupted) return kExitInterrupted;
  if (!o.failed.empty()) return kExitFailure;
  return kExitOk;
}

#if PLATOON_WITH_MPI
// Every rank parses the same command line and runs this; rank 0 alone writes the CSV, the
// messages and the summary. Each rank ends with the same exit code, rank 0's.
int RunMpiSweepCommand(const SweepArgs& args) {
  const mpi::Session session;
  int code = kExitOk;
  try {
    commands::SweepRequest request;
    SweepSpec spec;
    std::exception_ptr invalid;
    try {
      args.options.Apply(request);
      spec = commands::MakeSweepSpec(request, /*require_out=*/true);
    } catch (...) {
      invalid = std::current_exception();
    }
    session.Agree(invalid);
    InstallInterruptHandler();
    // Only rank 0 delivers rows, so only its printer prints.
    std::optional<SweepProgressPrinter> printer;
    if (session.root()) printer.emplace();
    const auto progress = [&](const SweepProgress& p) {
      if (printer) (*printer)(p);
    };
    mpi::MpiEvaluatorOptions options;
    options.threads = spec.threads;
    const SweepOutcome o = mpi::RunSweep(session, spec, request.out, request.resume, options,
                                         progress, [] { return Interrupted(); });
    if (session.root()) {
      printer.reset();  // ends the bar's line before the report
      code = ReportSweep(args, request, o);
    }
  } catch (const std::invalid_argument& e) {
    if (session.root()) std::cerr << "platoon: error: " << e.what() << "\n";
    code = kExitBadInput;
  } catch (const std::exception& e) {
    if (session.root()) std::cerr << "platoon: failure: " << e.what() << "\n";
    code = kExitFailure;
  }
  return session.Broadcast(code);
}
#endif

int RunSweepCommand(const SweepArgs& args) {
  if (args.mpi) {
#if PLATOON_WITH_MPI
    return RunMpiSweepCommand(args);
#else
    ThrowInvalid("mpi", "true",
                 "this platoon is built without MPI (PLATOON_WITH_MPI=OFF); rebuild it with "
                 "Open MPI installed");
#endif
  }
  commands::SweepRequest request;
  args.options.Apply(request);
  commands::SweepRunOptions options;
  options.require_out = true;
  options.keep_columns = false;
  std::optional<SweepProgressPrinter> printer(std::in_place);
  options.progress = [&printer](const SweepProgress& p) { (*printer)(p); };
  InstallInterruptHandler();
  const commands::SweepRun run =
      commands::RunSweepRequest(request, options, [] { return Interrupted(); });
  printer.reset();  // ends the bar's line before the report
  return ReportSweep(args, request, run.outcome);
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
  // How the process runs, not what it computes: like --json, no field of the request (the
  // Python module has no MPI).
  cmd->add_flag("--mpi", args->mpi,
                "distribute the points over the ranks of an MPI job (mpirun -n K platoon sweep "
                "--mpi ...): rank 0 writes the CSV; --threads per rank");
  args->options.Register(*cmd, commands::SweepOptions(), model);
  return [args]() { return RunSweepCommand(*args); };
}

}  // namespace platoon::cli
