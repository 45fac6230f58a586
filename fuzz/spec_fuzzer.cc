// libFuzzer target for everything that reads user text: the TOML scenario reader, every field
// of the registry (numbers, integers, lists, ranges, profiles, disturbances, spreads) and the
// sweep axis parser. The contract under test: bad text throws std::invalid_argument, nothing
// else; any other exception, a crash or a sanitizer report is a finding.
//
// Input: the first byte picks the reader, the rest is its text.
//   0: a scenario file's text (LoadSpecText), then Validate()
//   1: "<field>=<value>" through SetField, then Validate()
//   2: "<field>=<value>" through AddField (the repeated form), then Validate()
//   3: "<param>=<spec>" through ParseSweepAxis

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "platoon/io/scenario_file.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/study/sweep_plan.h"

namespace {

void Run(std::uint8_t mode, std::string_view text) {
  platoon::SimulationSpec spec;
  const std::size_t eq = text.find('=');
  const std::string_view key = text.substr(0, eq);
  const std::string_view value =
      eq == std::string_view::npos ? std::string_view{} : text.substr(eq + 1);
  switch (mode % 4) {
    case 0:
      platoon::LoadSpecText(spec, text, "fuzz.toml");
      spec.Validate();
      break;
    case 1:
      platoon::SetField(spec, key, value);
      spec.Validate();
      break;
    case 2:
      platoon::AddField(spec, key, value);
      spec.Validate();
      break;
    default:
      platoon::ParseSweepAxis(key, value);
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    Run(data[0], std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  } catch (const std::invalid_argument&) {
    // rejected input, as it should be
  }
  return 0;
}
