#include "platoon/commands/export.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <memory>
#include <sstream>

#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/io/state_space_files.h"

namespace platoon::commands {

namespace {

// The items of a comma list, blanks around each item dropped.
std::vector<std::string> Items(std::string_view text) {
  std::vector<std::string> items;
  std::stringstream ss{std::string(text)};
  for (std::string item; std::getline(ss, item, ',');) {
    const std::size_t begin = std::min(item.find_first_not_of(" \t"), item.size());
    const std::size_t end = item.find_last_not_of(" \t") + 1;
    items.push_back(item.substr(begin, end > begin ? end - begin : 0));
  }
  return items;
}

}  // namespace

const CommandHelp& ExportHelp() {
  static const CommandHelp help{
      "export",
      "The platoon as a sparse linear state-space system x' = A x + B u, y = C x + D u for "
      "chosen inputs and outputs (every delay-free member of the model family; on the ring the "
      "paper's).",
      "The state is the followers' (z_i, z_i'[, z_i''][, U_i]) (on the ring every vehicle's), "
      "block by block, then the "
      "leader's z_0 (and z_0') where the input is the leader's velocity (acceleration); where "
      "an input's derivative enters the dynamics (the leader's position, a force on the "
      "order-3 vehicle) the state is shifted by a multiple of the input, so that "
      "C (sI - A)^-1 B + D is the frequency command's transfer function."};
  return help;
}

const OptionTable<ExportRequest>& ExportOptions() {
  static const OptionTable<ExportRequest> table = [] {
    using R = ExportRequest;
    OptionTable<R> t;
    AddSimulationFields(t, &R::spec, {FieldGroup::kModel});
    AddText(t, "inputs",
            "the inputs u, a list of: leader (the leader's position z_0 [m]), leader_velocity "
            "(z_0' [m/s]), leader_acceleration (z_0'' [m/s^2]), disturbance:K (a force d_K "
            "[m/s^2] on vehicle K; the ring's only input); at most one leader input",
            [](R& r) -> std::string& { return r.inputs; });
    AddText(t, "outputs",
            "the output quantities, a list of: error (e_i = z_0 - z_i [m]), position (z_i "
            "[m]), velocity (z_i' [m/s]), each for every chosen vehicle",
            [](R& r) -> std::string& { return r.outputs; });
    AddText(
        t, "vehicles",
        "the vehicles whose outputs y holds, a list such as 1,10,20 (default: all of 1..N; on the "
        "ring 0..N)",
        [](R& r) -> std::string& { return r.vehicles; });
    AddText(t, "format",
            "npz (one zip of .npy arrays: A_row, A_col, A_data, A_shape, ... and the names) or "
            "mtx (MatrixMarket, one file per matrix)",
            [](R& r) -> std::string& { return r.format; });
    AddText(t, "out",
            "npz: the file; mtx: the prefix of OUT_A.mtx, OUT_B.mtx, OUT_C.mtx, OUT_D.mtx "
            "(written atomically; required on the command line, in Python without it nothing is "
            "written)",
            [](R& r) -> std::string& { return r.out; });
    return t;
  }();
  return table;
}

void ValidateExportFiles(const ExportRequest& request) {
  if (request.format != "npz" && request.format != "mtx") {
    ThrowInvalid("format", fmt::format("\"{}\"", request.format), "must be npz or mtx");
  }
  if (request.out.empty()) ThrowInvalid("out", "\"\"", "must name the file to write");
}

std::vector<std::string> WriteExport(const ExportRequest& request, const StateSpace& ss) {
  ValidateExportFiles(request);
  if (request.format == "npz") {
    OutputFile file(request.out);
    WriteStateSpaceNpz(file.stream(), ss);
    file.Commit();
    return {request.out};
  }
  const std::string names =
      fmt::format("states {}; inputs {}; outputs {}", fmt::join(ss.states, ","),
                  fmt::join(ss.inputs, ","), fmt::join(ss.outputs, ","));
  const std::pair<const char*, const SparseTriplets*> matrices[] = {
      {"A", &ss.a}, {"B", &ss.b}, {"C", &ss.c}, {"D", &ss.d}};
  std::vector<std::unique_ptr<OutputFile>> files;
  std::vector<std::string> paths;
  for (const auto& [name, m] : matrices) {
    paths.push_back(fmt::format("{}_{}.mtx", request.out, name));
    files.push_back(std::make_unique<OutputFile>(paths.back()));
    // The names in A's file only: the others' would repeat them.
    WriteMatrixMarket(files.back()->stream(), *m,
                      fmt::format("platoon export: {} of x' = A x + B u, y = C x + D u{}", name,
                                  name == std::string_view("A") ? "; " + names : ""));
  }
  for (auto& f : files) f->Commit();
  return paths;
}

StateSpace RunExport(const ExportRequest& request) {
  const PlatoonParams params = request.spec.ResolvedModel();
  params.Validate();
  StateSpaceRequest ss;
  ss.inputs.clear();
  ss.outputs.clear();
  for (const std::string& item : Items(request.inputs)) {
    ss.inputs.push_back(StateSpaceInput::Parse("inputs", item));
  }
  for (const std::string& item : Items(request.outputs)) {
    ss.outputs.push_back(ParseStateSpaceOutput("outputs", item));
  }
  for (const std::string& item : Items(request.vehicles)) {
    std::int64_t v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size()) {
      ThrowInvalid("vehicles", fmt::format("\"{}\"", request.vehicles),
                   "every vehicle must be an integer");
    }
    ss.vehicles.push_back(v);
  }
  return AssembleStateSpace(params, ss);
}

nlohmann::json ToJson(const ExportRequest& request, const StateSpace& ss) {
  nlohmann::json j;
  j["n"] = request.spec.model.n;
  j["states"] = ss.states;
  j["inputs"] = ss.inputs;
  j["outputs"] = ss.outputs;
  j["output_vehicles"] = ss.output_vehicles;
  j["nonzeros"] = {{"A", ss.a.nonzeros()},
                   {"B", ss.b.nonzeros()},
                   {"C", ss.c.nonzeros()},
                   {"D", ss.d.nonzeros()}};
  return j;
}

}  // namespace platoon::commands
