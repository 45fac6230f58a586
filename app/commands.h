#pragma once
// Each CLI command registers its options on a subcommand and returns a runner.

#include <CLI/CLI.hpp>

#include <functional>

namespace platoon::cli {

using Runner = std::function<int()>;

Runner AddSimulateCommand(CLI::App& app);
Runner AddStabilityCommand(CLI::App& app);
Runner AddWavesCommand(CLI::App& app);
Runner AddFrequencyCommand(CLI::App& app);
Runner AddTransientCommand(CLI::App& app);
Runner AddOptimizeCommand(CLI::App& app);
Runner AddSweepCommand(CLI::App& app);
Runner AddReproduceCommand(CLI::App& app);
Runner AddExportCommand(CLI::App& app);
Runner AddExploreCommand(CLI::App& app);

}  // namespace platoon::cli
