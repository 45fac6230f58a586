#pragma once
// Spellings of long options: the Python spelling (rho_v for --rho-v) accepted as an alias, and
// the nearest option of a command suggested for one it does not have.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace platoon::cli {

// argv with every long option's name (before '=', up to a bare "--") written with '-' for '_'.
std::vector<std::string> HyphenatedArguments(int argc, const char* const* argv);

// The option of `command` nearest to `option` ("--vehicle" -> "--vehicles", "--rhov" ->
// "--rho-v"): the one at the least edit distance (optimal string alignment), if that is at most
// 2, or a third of the name's length for longer names; failing that, the one option whose name
// extends this one or that this one extends; none when two are equally near.
std::optional<std::string> NearestOption(const CLI::App& command, const std::string& option);

}  // namespace platoon::cli
