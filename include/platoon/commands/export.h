#pragma once
// `export`: the platoon as a sparse state-space system (A, B, C, D) for chosen inputs and
// outputs (model/state_space.h), for other tools (scipy.signal, python-control, MATLAB).

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "platoon/commands/options.h"
#include "platoon/model/state_space.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::commands {

struct ExportRequest {
  SimulationSpec spec;            // the model fields
  std::string inputs = "leader";  // a comma list of StateSpaceInput::Parse
  std::string outputs = "error";  // a comma list of ParseStateSpaceOutput
  std::string vehicles;           // a comma list of followers; empty: 1..N
  std::string format = "npz";     // npz or mtx (io/state_space_files.h)
  std::string out;                // npz: the file; mtx: the prefix of OUT_A.mtx .. OUT_D.mtx
};

const CommandHelp& ExportHelp();
const OptionTable<ExportRequest>& ExportOptions();

// The model (ResolvedModel) and the state-space request of `request`, validated (std::
// invalid_argument naming the field); then AssembleStateSpace.
StateSpace RunExport(const ExportRequest& request);

// Writes `ss` as request.format to request.out (the CLI; the Python function returns the
// matrices): each file through OutputFile, so none is ever half-written, and the four
// MatrixMarket files are committed only once all four are written. Returns the paths written.
// Validates format and out (std::invalid_argument naming the field) before anything is
// assembled: call ValidateExportFiles first.
void ValidateExportFiles(const ExportRequest& request);
std::vector<std::string> WriteExport(const ExportRequest& request, const StateSpace& ss);

// n, states, inputs, outputs (their names), output_vehicles and the nonzeros of each matrix.
nlohmann::json ToJson(const ExportRequest& request, const StateSpace& ss);

}  // namespace platoon::commands
