#pragma once
// Pieces shared by the CLI's commands: option registration from the field registry,
// progress reporting and interruption.

#include <CLI/CLI.hpp>

#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "platoon/simulation/simulation_spec.h"
#include "platoon/simulation/simulator.h"

namespace platoon::cli {

// Exit codes of the CLI.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // I/O or internal failure
inline constexpr int kExitBadInput = 2;   // rejected input: the message names field, value, rule
inline constexpr int kExitNumerical = 3;  // run ended diverged or at the step limit
inline constexpr int kExitInterrupted = 130;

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
  std::vector<std::pair<std::string, CLI::Option*>> options_;
};

// Set by SIGINT/SIGTERM once InstallInterruptHandler() ran.
bool Interrupted();
void InstallInterruptHandler();

// Observer that forwards to another, prints progress to stderr when it is a terminal and
// stops the run on interruption.
class ProgressObserver : public StepObserver {
 public:
  ProgressObserver(StepObserver& inner, double t_end, std::string label);
  ~ProgressObserver() override;
  void OnStart(const std::vector<double>& y0) override { inner_.OnStart(y0); }
  void OnStep(const DenseStep& step) override;
  bool Done() const override { return Interrupted() || inner_.Done(); }

 private:
  StepObserver& inner_;
  double t_end_;
  std::string label_;
  bool tty_;
  double next_report_ = 0.0;
  bool printed_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace platoon::cli
