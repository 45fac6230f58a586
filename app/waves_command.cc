// `platoon waves`: signal velocities (eq. velc) and the phase velocity and damping of every
// mode of the circular system (eq. wvgen), as in Fig. sigVel.

#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli_support.h"
#include "commands.h"
#include "platoon/commands/waves.h"
#include "platoon/common/validation.h"

namespace platoon::cli {
namespace {

struct WavesArgs {
  CommandOptions<commands::WavesRequest> options;
  bool json = false;
};

int RunWaves(const WavesArgs& args) {
  commands::WavesRequest request;
  args.options.Apply(request);
  const commands::WavesReport report = commands::RunWaves(request, /*spectrum=*/false);
  if (args.json) {
    std::cout << commands::ToJson(request, report).dump(2) << '\n';
    return kExitOk;
  }
  if (report.speeds) {
    std::cout << fmt::format(
        "signal velocities (eq. velc): c+ = {} vehicles/s, c- = {} vehicles/s\n",
        FormatNumber(report.speeds->c_plus), FormatNumber(report.speeds->c_minus));
  } else {
    std::cout << "signal velocities (eq. velc): not applicable: " << report.speeds_reason << '\n';
  }
  if (!request.out.empty()) {
    std::cout << fmt::format("wrote {} modes (m = 0..{}) to {}\n", report.modes, report.params.n,
                             request.out);
  } else {
    std::cout << "mode table not written (use --out FILE.csv)\n";
  }
  return kExitOk;
}

}  // namespace

Runner AddWavesCommand(CLI::App& app) {
  auto args = std::make_shared<WavesArgs>();
  const commands::CommandHelp& help = commands::WavesHelp();
  CLI::App* cmd = app.add_subcommand(
      std::string(help.name), std::string(help.summary) + "\nExit status: 0 done, 2 bad input.");
  const auto model = [](const OptionInfo& o) { return !o.group.empty(); };
  const auto own = [](const OptionInfo& o) { return o.group.empty(); };
  args->options.Register(*cmd, commands::WavesOptions(), model);
  cmd->add_flag("--json", args->json, "print c_plus, c_minus, n, modes, out as JSON");
  args->options.Register(*cmd, commands::WavesOptions(), own);
  cmd->footer(std::string(help.footer));
  return [args]() { return RunWaves(*args); };
}

}  // namespace platoon::cli
