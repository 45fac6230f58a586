// `platoon explore`: the explorer's web page and JSON API on a local HTTP server
// (platoon/explorer/server.h) until Ctrl-C.

#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <spawn.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>

#include "cli_support.h"
#include "commands.h"

#if PLATOON_WITH_EXPLORER
#include "platoon/explorer/server.h"
#endif

extern char** environ;

namespace platoon::cli {
namespace {

struct ExploreArgs {
  std::string host = "127.0.0.1";
  int port = 8350;
  bool open = false;
};

#if PLATOON_WITH_EXPLORER
// The desktop's browser on the page; a machine without one only misses the convenience.
void OpenBrowser(const std::string& url) {
  const char* argv[] = {"xdg-open", url.c_str(), nullptr};
  pid_t pid = 0;
  if (::posix_spawnp(&pid, "xdg-open", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
    std::cerr << "platoon explore: could not run xdg-open; open " << url << " yourself\n";
  }
}
#endif

int RunExplore(const ExploreArgs& args) {
#if PLATOON_WITH_EXPLORER
  explorer::ServerOptions options;
  options.host = args.host;
  options.port = args.port;
  explorer::Server server(options);
  const int port = server.Bind();
  // A signal now sets Interrupted() instead of ending the process, so that the server stops
  // between requests and its threads are joined.
  InstallInterruptHandler();
  const bool v6 = args.host.find(':') != std::string::npos;
  const std::string url =
      fmt::format("http://{}:{}/", v6 ? "[" + args.host + "]" : args.host, port);
  std::cout << "platoon explore: serving " << url << " (Ctrl-C stops)" << std::endl;
  std::thread serving([&server] { server.Serve(); });
  if (args.open) OpenBrowser(url);
  while (!Interrupted()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.Stop();
  serving.join();
  std::cout << "platoon explore: stopped" << std::endl;
  return kExitOk;
#else
  (void)args;
  throw std::invalid_argument(
      "explore = \"not built\" is invalid: this platoon was built without the explorer (run "
      "scripts/install-deps.sh, which installs cpp-httplib and the page's npm packages, then "
      "reconfigure and rebuild)");
#endif
}

}  // namespace

Runner AddExploreCommand(CLI::App& app) {
  auto args = std::make_shared<ExploreArgs>();
  CLI::App* cmd = app.add_subcommand(
      "explore",
      "serve the interactive explorer: a local web page on the library (verdict, response, "
      "frequency and stability map panels) and its JSON API, until Ctrl-C.\nExit status: 0 "
      "stopped by Ctrl-C, 2 bad input (a port in use).");
  cmd->add_option("--port", args->port, "TCP port; 0: any free port (printed)")
      ->default_str("8350")
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--host", args->host,
                  "address to listen on; the default serves this machine only")
      ->default_str("127.0.0.1");
  cmd->add_flag("--open", args->open, "open the page in the desktop's browser (xdg-open)");
  cmd->footer(
      "The page and its scripts are embedded in the executable (nothing is fetched at run "
      "time). The API takes the options of the commands by their CLI names "
      "(/api/stability?n=100&rho-v=0.45) and refuses options that name files. See "
      "docs/explorer.md.");
  return [args]() { return RunExplore(*args); };
}

}  // namespace platoon::cli
