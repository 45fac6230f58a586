// `platoon export`: the platoon as a sparse state space (A, B, C, D), written as npz or
// MatrixMarket for other tools.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/export.h"

namespace platoon::cli {
namespace {

struct ExportArgs {
  CommandOptions<commands::ExportRequest> options;
  bool json = false;
};

int RunExport(const ExportArgs& args) {
  commands::ExportRequest request;
  args.options.Apply(request);
  // A bad format or a missing --out is refused before the assembly.
  commands::ValidateExportFiles(request);
  const StateSpace ss = commands::RunExport(request);
  const std::vector<std::string> paths = commands::WriteExport(request, ss);
  if (args.json) {
    nlohmann::json j = commands::ToJson(request, ss);
    j["format"] = request.format;
    j["files"] = paths;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::cout << fmt::format(
      "x' = A x + B u, y = C x + D u: {} states, inputs {}, {} outputs; nonzeros A {}, B {}, C "
      "{}, D {}\nwrote {}\n",
      ss.states.size(), fmt::join(ss.inputs, ","), ss.outputs.size(), ss.a.nonzeros(),
      ss.b.nonzeros(), ss.c.nonzeros(), ss.d.nonzeros(), fmt::join(paths, ", "));
  return kExitOk;
}

}  // namespace

Runner AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  const commands::CommandHelp& help = commands::ExportHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name), std::string(help.summary) + "\nExit status: 0 done, 2 bad input.");
  const auto model = [](const OptionInfo& o) { return !o.group.empty(); };
  const auto own = [](const OptionInfo& o) { return o.group.empty(); };
  args->options.Register(*cmd, commands::ExportOptions(), model);
  cmd->add_flag("--json", args->json,
                "print n, states, inputs, outputs, output_vehicles, nonzeros, format, files as "
                "JSON");
  args->options.Register(*cmd, commands::ExportOptions(), own);
  cmd->footer(std::string(help.footer));
  return [args]() { return RunExport(*args); };
}

}  // namespace platoon::cli
