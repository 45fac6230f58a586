#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/simulate.h"
#include "platoon/simulation/simulator.h"

namespace platoon::cli {
namespace {

struct SimulateArgs {
  CommandOptions<commands::SimulateRequest> options;
  bool json = false;
};

int RunSimulate(const SimulateArgs& args) {
  commands::SimulateRequest request;
  args.options.Apply(request);
  const SimulationSpec& spec = request.spec;
  ProgressLine progress(spec.t_end, "simulate");
  commands::SimulateSinks sinks;
  sinks.csv = args.json ? nullptr : &std::cout;  // without --out
  sinks.keep_samples = false;
  sinks.progress = [&progress](double t) { progress(t); };
  InstallInterruptHandler();
  const commands::SampledRun run =
      commands::RunSimulation(spec, sinks, [] { return Interrupted(); });
  if (run.stopped) {
    std::cerr << "platoon: interrupted; no output written\n";
    return kExitInterrupted;
  }
  if (spec.out.empty() && !args.json) std::cout.flush();

  if (args.json) {
    std::cout << commands::SimulateJson(spec, run.result, run.rows).dump(2) << '\n';
  } else {
    std::cerr << commands::SimulateSummary(spec, run) << '\n';
  }
  return run.result.status == SimulationStatus::kCompleted ? kExitOk : kExitNumerical;
}

}  // namespace

Runner AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  const commands::CommandHelp& help = commands::SimulateHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name), std::string(help.summary) +
                                  "\nExit status: 0 completed, 2 bad input, 3 diverged or step "
                                  "limit.");
  args->options.Register(*cmd, commands::SimulateOptions());
  cmd->add_flag("--json", args->json,
                "print a JSON summary (parameters as used, status, solver statistics) on stdout; "
                "the CSV then needs --out");
  cmd->footer(std::string(help.footer));
  return [args, cmd]() { return RunSimulate(*args); };
}

}  // namespace platoon::cli
