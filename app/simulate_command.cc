#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/simulation/csv_writer.h"
#include "platoon/analysis/json.h"
#include "platoon/common/output_file.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct SimulateArgs {
  FieldOptions fields;
  std::string scenario_file;
  bool json = false;
};

int RunSimulate(const SimulateArgs& args) {
  SimulationSpec spec;
  if (!args.scenario_file.empty()) LoadSpecFile(spec, args.scenario_file);
  args.fields.Apply(spec);
  spec.Validate();

  const std::vector<double> times = SampleTimes(spec.t_end, spec.dt);
  std::optional<OutputFile> file;
  if (!spec.out.empty()) file.emplace(spec.out);
  std::ostream* csv = file ? &file->stream() : (args.json ? nullptr : &std::cout);
  std::unique_ptr<CsvTrajectoryWriter> writer;
  if (csv) {
    writer = std::make_unique<CsvTrajectoryWriter>(*csv, spec.SelectedVehicles(), spec.quantities);
    writer->WriteHeader();
  }
  Sampler sampler(spec.model, spec.scenario, times, [&](const StateView& state) {
    if (writer) writer->WriteRow(state);
  });
  ProgressObserver progress(sampler, spec.t_end, "simulate");
  InstallInterruptHandler();
  const SimulationResult result =
      Simulate(spec.model, spec.scenario, spec.t_end, spec.solver, progress);
  if (Interrupted()) {
    std::cerr << "platoon: interrupted; no output written\n";
    return kExitInterrupted;
  }
  if (file) file->Commit();
  if (csv == &std::cout) std::cout.flush();

  const std::int64_t rows = writer ? writer->rows() : 0;
  if (args.json) {
    nlohmann::json j = ToJson(result);
    j["command"] = "simulate";
    j["parameters"] = ToJson(spec);
    j["samples"] = rows;
    std::cout << j.dump(2) << '\n';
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
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate a platoon scenario with adaptive error control and write sampled trajectories "
      "as CSV.\nExit status: 0 completed, 2 bad input, 3 diverged or step limit.");
  cmd->add_option("scenario_file", args->scenario_file,
                  "TOML scenario file with the same field names (rho_x = 0.5, t_end = 500, "
                  "profile = [[0, 1], [60, 0]], ...); command-line options override it");
  args->fields.Register(
      *cmd, {FieldGroup::kModel, FieldGroup::kScenario, FieldGroup::kSolver, FieldGroup::kOutput});
  cmd->add_flag("--json", args->json,
                "print a JSON summary (parameters as used, status, solver statistics) on stdout; "
                "the CSV then needs --out");
  cmd->footer(
      "Without --out the CSV goes to stdout. CSV columns: t [s], then for each vehicle i the "
      "chosen quantities e_<i> (z_0 - z_i [m]), x_<i> [m], v_<i> [m/s].");
  return [args, cmd]() { return RunSimulate(*args); };
}

}  // namespace platoon::cli
