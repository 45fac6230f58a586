// Links platoon::io alone: a scenario's TOML text in, its JSON form out.
#include <cstdio>

#include "platoon/io/scenario_file.h"
#include "platoon/io/simulation_json.h"

int main() {
  platoon::SimulationSpec spec;
  platoon::LoadSpecText(spec, "n = 7\nt_end = 20\n", "consumer.toml");
  const nlohmann::json j = platoon::ToJson(spec);
  std::printf("n %d t_end %g\n", j.at("n").get<int>(), j.at("t_end").get<double>());
  return j.at("n") == 7 ? 0 : 1;
}
