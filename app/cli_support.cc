#include "cli_support.h"
#include "spelling.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

#include "platoon/common/output_file.h"

namespace platoon::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
volatile std::sig_atomic_t g_polled = 0;  // a command polls Interrupted()

void OnSignal(int) {
  if (g_polled != 0 && g_interrupted == 0) {
    g_interrupted = 1;
    return;
  }
  RemovePendingOutputFiles();
  static const char kMessage[] = "platoon: interrupted; no output written\n";
  [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  ::_exit(kExitInterrupted);
}

void Handle(int signal) {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  ::sigaction(signal, &action, nullptr);
}

}  // namespace

std::string OptionName(std::string_view field) {
  std::string name(field);
  std::replace(name.begin(), name.end(), '_', '-');
  return "--" + name;
}

std::string UnexpectedArgumentsMessage(const CLI::App& app, const CLI::ExtrasError& error, int argc,
                                       const char* const* argv) {
  const CLI::App* command = nullptr;
  int first = argc;
  for (int i = 1; i < argc && !command; ++i) {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (sub->get_name() == argv[i]) {
        command = sub;
        first = i + 1;
      }
    }
  }
  if (!command) return error.what();
  const std::string name = command->get_name();
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") break;
    if (arg.size() < 3 || arg.substr(0, 2) != "--") continue;
    const std::size_t eq = arg.find('=');
    const std::string option(arg.substr(0, eq));
    if (command->get_option_no_throw(option)) continue;
    std::string field = option.substr(2);
    std::replace(field.begin(), field.end(), '-', '_');
    std::string value;
    if (eq != std::string_view::npos) {
      value = fmt::format("\"{}\"", arg.substr(eq + 1));
    } else if (i + 1 < argc && std::string_view(argv[i + 1]).substr(0, 2) != "--") {
      value = fmt::format("\"{}\"", argv[i + 1]);
    } else {
      value = "(given)";
    }
    const std::optional<std::string> nearest = NearestOption(*command, option);
    return fmt::format(
        "{} = {} is invalid: `platoon {}` has no option {} ({}see platoon {} --help)", field,
        value, name, option, nearest ? fmt::format("did you mean {}? ", *nearest) : "", name);
  }
  // No unknown option: arguments the command takes none of (a second positional, a value of a
  // flag), listed as given.
  std::vector<std::string> extras = command->remaining();
  if (extras.empty()) return error.what();
  std::vector<std::string> quoted;
  for (const std::string& e : extras) quoted.push_back(fmt::format("\"{}\"", e));
  const bool several = extras.size() > 1;
  return fmt::format("{} = {} is invalid: `platoon {}` does not take {} (see platoon {} --help)",
                     several ? "arguments" : "argument", fmt::join(quoted, " "), name,
                     several ? "them" : "it", name);
}

void FieldOptions::Register(CLI::App& app, const std::vector<FieldGroup>& groups,
                            const std::vector<std::string_view>& extra) {
  const SimulationSpec defaults;
  for (const FieldInfo& info : SimulationFields()) {
    if (std::find(groups.begin(), groups.end(), info.group) == groups.end() &&
        std::find(extra.begin(), extra.end(), info.name) == extra.end()) {
      continue;
    }
    const std::string key(info.name);
    CLI::Option* opt =
        info.repeated ? app.add_option(OptionName(info.name), items_[key], std::string(info.help))
                      : app.add_option(OptionName(info.name), values_[key], std::string(info.help));
    std::string default_text = GetField(defaults, info.name);
    if (default_text.empty()) default_text = "none";
    opt->default_str(default_text)->group(std::string(FieldGroupName(info.group)));
    options_.emplace_back(key, opt);
  }
}

void FieldOptions::Apply(SimulationSpec& spec) const {
  for (const auto& [key, opt] : options_) {
    if (opt->count() == 0) continue;
    const auto repeated = items_.find(key);
    if (repeated == items_.end()) {
      SetField(spec, key, values_.at(key));
    } else {
      for (const std::string& item : repeated->second) AddField(spec, key, item);
    }
  }
}

bool Interrupted() { return g_interrupted != 0; }

void InstallSignalHandlers() {
  Handle(SIGINT);
  Handle(SIGTERM);
}

void InstallInterruptHandler() {
  g_polled = 1;
  InstallSignalHandlers();
}

ProgressLine::ProgressLine(double t_end, std::string label)
    : t_end_(t_end),
      label_(std::move(label)),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() {
  if (printed_) std::fputs("\n", stderr);
}

void ProgressLine::operator()(double t) {
  if (!tty_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < next_report_) return;
  next_report_ = elapsed + 0.25;
  if (elapsed < 1.0) return;  // short runs stay quiet
  const double fraction = std::clamp(t / t_end_, 0.0, 1.0);
  const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  fmt::print(stderr, "\r{}: t = {:.6g} / {:.6g} s ({:5.1f}%), {:.0f} s left   ", label_, t, t_end_,
             100.0 * fraction, eta);
  printed_ = true;
}

}  // namespace platoon::cli
