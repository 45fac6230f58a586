#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/simulate.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/io/trajectory_csv.h"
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
  spec.Validate();
  const PlatoonParams model = spec.ResolvedModel();

  const SampleGrid times = SampleTimes(spec.t_end, spec.dt);
  std::optional<OutputFile> file;
  if (!spec.out.empty()) file.emplace(spec.out);
  std::ostream* csv = file ? &file->stream() : (args.json ? nullptr : &std::cout);
  std::unique_ptr<CsvTrajectoryWriter> writer;
  if (csv) {
    writer = std::make_unique<CsvTrajectoryWriter>(*csv, spec.SelectedVehicles(), spec.quantities);
    writer->WriteHeader();
  }
  Sampler sampler(model, spec.scenario, times, [&](const StateView& state) {
    if (writer) writer->WriteRow(state);
  });
  ProgressObserver progress(sampler, spec.t_end, "simulate");
  InstallInterruptHandler();
  const SimulationResult result = Simulate(model, spec.scenario, spec.t_end, spec.solver, progress);
  if (Interrupted()) {
    std::cerr << "platoon: interrupted; no output written\n";
    return kExitInterrupted;
  }
  if (file) file->Commit();
  if (csv == &std::cout) std::cout.flush();

  const std::int64_t rows = writer ? writer->rows() : 0;
  if (args.json) {
    std::cout << commands::SimulateJson(spec, result, rows).dump(2) << '\n';
  } else {
    std::cerr << fmt::format("simulate: {} at t = {} s; {}, {} steps ({} rejected), {:.3f} s{}\n",
                             StatusName(result.status), FormatNumber(result.t_final),
                             IntegratorName(result.stats.integrator), result.stats.steps,
                             result.stats.rejected_steps, result.stats.wall_seconds,
                             file ? fmt::format("; wrote {} rows to {}", rows, spec.out) : "");
  }
  return result.status == SimulationStatus::kCompleted ? kExitOk : kExitNumerical;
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
