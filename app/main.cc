// The platoon command line: a thin layer that maps options to library calls and results and
// exceptions to output and exit codes.

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_support.h"
#include "spelling.h"
#include "commands.h"
#include "platoon/common/validation.h"
#include "platoon/common/version.h"

namespace {

// What went to stdout (a CSV, a JSON summary, the help) must have arrived: a full disk or a
// closed pipe is a failure, not a success with the data lost.
bool StdoutDelivered() {
  std::cout.flush();
  if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::cerr << "platoon: failure: writing standard output failed\n";
    return false;
  }
  return true;
}

int HelpExit(const CLI::App& app, const CLI::Error& e) {
  const int code = app.exit(e);
  return StdoutDelivered() ? code : platoon::cli::kExitFailure;
}

}  // namespace

// Every message goes through EscapeControl: CLI11's quote the command line, whose arguments may
// hold a newline or a CR.
int main(int argc, char** argv) {
  using namespace platoon::cli;
  InstallSignalHandlers();
  CLI::App app{
      "platoon: simulate, analyse and design vehicular platoons with different position and "
      "velocity asymmetries (Herman, Martinec, Veerman, Systems & Control Letters 2016).\n"
      "Units: time [s], position [m], velocity [m/s]."};
  app.set_version_flag("--version", std::string(platoon::Version()),
                       "print the version (CMake's project version) and exit");
  app.require_subcommand(1, 1);
  std::map<std::string, Runner> runners;
  runners["simulate"] = AddSimulateCommand(app);
  runners["stability"] = AddStabilityCommand(app);
  runners["waves"] = AddWavesCommand(app);
  runners["frequency"] = AddFrequencyCommand(app);
  runners["transient"] = AddTransientCommand(app);
  runners["optimize"] = AddOptimizeCommand(app);
  runners["sweep"] = AddSweepCommand(app);
  runners["reproduce"] = AddReproduceCommand(app);
  runners["export"] = AddExportCommand(app);
  runners["explore"] = AddExploreCommand(app);
  // The Python spelling of an option (--rho_v) is taken for the CLI's (--rho-v).
  std::vector<std::string> arguments = HyphenatedArguments(argc, argv);
  std::vector<char*> hyphenated;
  for (std::string& a : arguments) hyphenated.push_back(a.data());
  argv = hyphenated.data();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return HelpExit(app, e);
  } catch (const CLI::CallForVersion& e) {
    return HelpExit(app, e);
  } catch (const CLI::CallForAllHelp& e) {
    return HelpExit(app, e);
  } catch (const CLI::ExtrasError& e) {
    std::cerr << "platoon: error: "
              << platoon::EscapeControl(UnexpectedArgumentsMessage(app, e, argc, argv)) << "\n";
    return kExitBadInput;
  } catch (const CLI::ParseError& e) {
    std::cerr << "platoon: error: " << platoon::EscapeControl(e.what()) << "\n";
    return kExitBadInput;
  }
  try {
    for (const CLI::App* sub : app.get_subcommands()) {
      const int code = runners.at(sub->get_name())();
      return StdoutDelivered() ? code : kExitFailure;
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "platoon: error: " << platoon::EscapeControl(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "platoon: failure: " << platoon::EscapeControl(e.what()) << "\n";
    return kExitFailure;
  }
  return kExitFailure;
}
