#pragma once
// Pieces shared by the CLI's commands: option registration from the field registry,
// progress reporting and interruption.

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "platoon/common/option_table.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"

namespace platoon::cli {

// Exit codes of the CLI.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      // I/O or internal failure
inline constexpr int kExitBadInput = 2;     // rejected input: the message names field, value, rule
inline constexpr int kExitNumerical = 3;    // run ended diverged or at the step limit
inline constexpr int kExitCheckFailed = 4;  // a check failed (reproduce: a stated number missed)
inline constexpr int kExitInterrupted = 130;

// "--rho-x" for the field or option "rho_x".
std::string OptionName(std::string_view field);

// The message for CLI11's ExtrasError, which lists the unexpected arguments last first ("not
// expected: 1e-9 --rtol"): an unknown option of the subcommand as `<field> = "<value>" is
// invalid: platoon <command> has no option --<name>`, other arguments in the order given.
std::string UnexpectedArgumentsMessage(const CLI::App& app, const CLI::ExtrasError& error, int argc,
                                       const char* const* argv);

// Adds one --<field> option per registered field of the given groups; values are collected as
// text and applied with SetField, so the library's validation speaks for the CLI.
class FieldOptions {
 public:
  // Registers the fields of `groups` and, besides, the fields named in `extra`.
  void Register(CLI::App& app, const std::vector<FieldGroup>& groups,
                const std::vector<std::string_view>& extra = {});
  // Applies the options given on the command line (they override a scenario file).
  void Apply(SimulationSpec& spec) const;

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> items_;  // repeated fields
  std::vector<std::pair<std::string, CLI::Option*>> options_;
};

// Registers the options of a command's table (platoon/commands) on its subcommand: values
// and positionals are collected as text, flags as booleans, repeated options as lists; Apply
// hands them to the table's setters, so the library's parsing and validation speak for the CLI.
template <typename Request>
class CommandOptions {
 public:
  // Registers the options of `table` for which `which` holds (all without it); called again
  // with the same table, it adds others, so that a command can place its own options between.
  void Register(CLI::App& app, const OptionTable<Request>& table,
                const std::function<bool(const OptionInfo&)>& which = {}) {
    table_ = &table;
    for (const auto& entry : table.entries()) {
      const OptionInfo& info = entry.info;
      if (which && !which(info)) continue;
      Slot& slot = slots_[info.name];
      CLI::Option* opt = nullptr;
      switch (info.kind) {
        case OptionKind::kValue:
          opt = app.add_option(OptionName(info.name), slot.text, info.help);
          break;
        case OptionKind::kPositional:
          opt = app.add_option(info.name, slot.text, info.help);
          break;
        case OptionKind::kFlag:
          opt = app.add_flag(OptionName(info.name), slot.flag, info.help);
          break;
        case OptionKind::kRepeated:
          opt = app.add_option(OptionName(info.name), slot.items, info.help);
          break;
      }
      if (info.type == ValueType::kInteger) opt->type_name("INT");
      if (info.type == ValueType::kReal) opt->type_name("FLOAT");
      if (!info.default_text.empty()) opt->default_str(info.default_text);
      if (!info.group.empty()) opt->group(info.group);
      slot.option = opt;
    }
  }

  // The CLI option registered for `name` (to mark it required, say), or nullptr.
  CLI::Option* option(const std::string& name) const {
    const auto found = slots_.find(name);
    return found == slots_.end() ? nullptr : found->second.option;
  }

  // Applies the options given on the command line, the positional first (a scenario file that
  // the other options override), then in table order.
  void Apply(Request& request) const {
    for (bool positional : {true, false}) {
      for (const auto& entry : table_->entries()) {
        const OptionInfo& info = entry.info;
        if ((info.kind == OptionKind::kPositional) != positional) continue;
        const auto found = slots_.find(info.name);
        if (found == slots_.end() || found->second.option->count() == 0) continue;
        const Slot& slot = found->second;
        switch (info.kind) {
          case OptionKind::kValue:
          case OptionKind::kPositional:
            entry.set(request, slot.text);
            break;
          case OptionKind::kFlag:
            entry.set(request, slot.flag ? "true" : "false");
            break;
          case OptionKind::kRepeated:
            for (const std::string& item : slot.items) entry.set(request, item);
            break;
        }
      }
    }
  }

 private:
  struct Slot {
    std::string text;
    bool flag = false;
    std::vector<std::string> items;
    CLI::Option* option = nullptr;
  };
  const OptionTable<Request>* table_ = nullptr;
  std::map<std::string, Slot> slots_;
};

// SIGINT and SIGTERM, from the start of main: until a command calls InstallInterruptHandler()
// a signal ends the process at once (exit 130) after removing the temporary files of every
// pending OutputFile, so no stage of a command leaves one behind. After it, the first signal
// only sets Interrupted(), which the command polls to stop cleanly; a second one ends the
// process as before.
void InstallSignalHandlers();
// Set by SIGINT/SIGTERM once InstallInterruptHandler() ran.
bool Interrupted();
void InstallInterruptHandler();

// The progress line of a run on stderr, when it is a terminal: called with the time each step
// reached (commands::SimulateSinks::progress); quiet for the first second, then at most every
// 0.25 s; ends the line when destroyed.
class ProgressLine {
 public:
  ProgressLine(double t_end, std::string label);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  void operator()(double t);

 private:
  double t_end_;
  std::string label_;
  bool tty_;
  double next_report_ = 0.0;
  bool printed_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace platoon::cli
