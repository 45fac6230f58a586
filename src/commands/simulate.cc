#include "platoon/commands/simulate.h"

#include <fmt/format.h>

#include <cmath>

#include <optional>

#include "platoon/commands/model_json.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/io/scenario_file.h"
#include "platoon/io/simulation_json.h"
#include "platoon/io/trajectory_csv.h"

namespace platoon::commands {
namespace {

// Forwards to `inner` and stops the run once `stop` says so.
class StoppableObserver : public StepObserver {
 public:
  StoppableObserver(StepObserver& inner, const Stop& stop) : inner_(inner), stop_(stop) {}
  void OnStart(const std::vector<double>& y0) override { inner_.OnStart(y0); }
  void OnStep(const DenseStep& step) override { inner_.OnStep(step); }
  bool Done() const override {
    if (!stopped_ && stop_ && stop_()) stopped_ = true;
    return stopped_ || inner_.Done();
  }
  bool stopped() const { return stopped_; }

 private:
  StepObserver& inner_;
  const Stop& stop_;
  mutable bool stopped_ = false;
};

// Forwards to `inner` and reports each step's end time to `progress`.
class ProgressForward : public StepObserver {
 public:
  ProgressForward(StepObserver& inner, const std::function<void(double)>& progress)
      : inner_(inner), progress_(progress) {}
  void OnStart(const std::vector<double>& y0) override { inner_.OnStart(y0); }
  void OnStep(const DenseStep& step) override {
    inner_.OnStep(step);
    progress_(step.t1());
  }
  bool Done() const override { return inner_.Done(); }

 private:
  StepObserver& inner_;
  const std::function<void(double)>& progress_;
};

}  // namespace

const CommandHelp& SimulateHelp() {
  static const CommandHelp help{
      "simulate",
      "Simulate a platoon scenario with adaptive error control and write sampled trajectories "
      "as CSV.",
      "Without --out the CSV goes to stdout. CSV columns: t [s], then for each vehicle i the "
      "chosen quantities e_<i> (z_0 - z_i [m]), x_<i> [m], v_<i> [m/s].",
      "The result holds the samples: t and, per chosen quantity, an array of one column per "
      "chosen vehicle (the vehicles array names them), e (z_0 - z_i [m]), x [m], v [m/s]; with "
      "out= the CSV is also written to that file."};
  return help;
}

const OptionTable<SimulateRequest>& SimulateOptions() {
  static const OptionTable<SimulateRequest> table = [] {
    OptionTable<SimulateRequest> t;
    t.Add({"scenario_file", "",
           "TOML scenario file with the same field names (rho_x = 0.5, "
           "t_end = 500, profile = [[0, 1], [60, 0]], ...); command-line options override it",
           OptionKind::kPositional, ""},
          [](SimulateRequest& r, std::string_view path) {
            r.scenario_file = std::string(path);
            LoadSpecFile(r.spec, r.scenario_file);
          });
    AddSimulationFields(
        t, &SimulateRequest::spec,
        {FieldGroup::kModel, FieldGroup::kScenario, FieldGroup::kSolver, FieldGroup::kOutput});
    return t;
  }();
  return table;
}

nlohmann::json SimulateJson(const SimulationSpec& spec, const SimulationResult& result,
                            std::int64_t samples) {
  nlohmann::json j = ToJson(result);
  j["command"] = "simulate";
  nlohmann::json parameters = ToJson(spec);
  parameters.erase("per_vehicle");
  parameters.update(ModelJson(spec.ResolvedModel(), spec.variation, VehiclesCsvPath(spec.out)));
  j["parameters"] = parameters;
  j["samples"] = samples;
  return j;
}

SampledRun RunSimulation(const SimulationSpec& spec, const SimulateSinks& sinks, const Stop& stop) {
  spec.Validate();
  const PlatoonParams model = spec.ResolvedModel();
  SampledRun run;
  SampledTrajectories& s = run.samples;
  const SampleGrid times = SampleTimes(spec.t_end, spec.dt);
  const std::vector<std::int64_t> vehicles = spec.SelectedVehicles();
  const std::size_t columns = vehicles.size();
  if (sinks.keep_samples) {
    s.vehicles = vehicles;
    s.quantities = spec.quantities;
    s.t.reserve(times.size());
    s.values.resize(s.quantities.size());
    for (std::vector<double>& v : s.values) v.resize(times.size() * columns);
  }

  std::optional<OutputFile> file;
  if (!spec.out.empty()) file.emplace(spec.out);
  CheckVehiclesCsv(model, VehiclesCsvPath(spec.out));  // written after the run, checked now
  std::ostream* csv = file ? &file->stream() : sinks.csv;
  std::optional<CsvTrajectoryWriter> writer;
  if (csv) {
    writer.emplace(*csv, vehicles, spec.quantities);
    writer->WriteHeader();
  }
  Sampler sampler(model, spec.scenario, times, [&](const StateView& state) {
    if (sinks.keep_samples) {
      const std::size_t row = s.t.size();
      s.t.push_back(state.t());
      for (std::size_t q = 0; q < s.quantities.size(); ++q) {
        double* out = s.values[q].data() + row * columns;
        switch (s.quantities[q]) {
          case Quantity::kSpacingError:
            for (std::size_t c = 0; c < columns; ++c) out[c] = state.e(s.vehicles[c]);
            break;
          case Quantity::kPosition:
            for (std::size_t c = 0; c < columns; ++c) out[c] = state.x(s.vehicles[c]);
            break;
          case Quantity::kVelocity:
            for (std::size_t c = 0; c < columns; ++c) out[c] = state.v(s.vehicles[c]);
            break;
          case Quantity::kGap:
            // The leader has no predecessor: NaN marks the missing value (the CSV's empty cell).
            for (std::size_t c = 0; c < columns; ++c) {
              out[c] = s.vehicles[c] == 0 ? std::nan("") : state.g(s.vehicles[c]);
            }
            break;
          case Quantity::kAcceleration:
            for (std::size_t c = 0; c < columns; ++c) out[c] = state.a(s.vehicles[c]);
            break;
        }
      }
    }
    if (writer) writer->WriteRow(state);
  });
  std::optional<ProgressForward> progress;
  if (sinks.progress) progress.emplace(sampler, sinks.progress);
  StoppableObserver observer(progress ? static_cast<StepObserver&>(*progress) : sampler, stop);
  run.result = Simulate(model, spec.scenario, spec.t_end, spec.solver, observer);
  // A stop that came after the last poll still keeps the file from being committed.
  run.stopped = observer.stopped() || (stop && stop());
  if (sinks.keep_samples) {
    for (std::vector<double>& v : s.values) v.resize(s.t.size() * columns);
  }
  run.rows = writer ? writer->rows() : 0;
  if (file && !run.stopped) file->Commit();
  return run;
}

SampledRun SimulateSampled(const SimulationSpec& spec, const Stop& stop) {
  return RunSimulation(spec, {}, stop);
}

std::string SimulateSummary(const SimulationSpec& spec, const SampledRun& run) {
  const SimulationResult& result = run.result;
  return fmt::format(
      "simulate: {} at t = {} s; {}, {} steps ({} rejected), {:.3f} s{}{}",
      StatusName(result.status),
      FormatNumber(result.t_final), IntegratorName(result.stats.integrator), result.stats.steps,
      result.stats.rejected_steps, result.stats.wall_seconds,
      spec.out.empty() ? "" : fmt::format("; wrote {} rows to {}", run.rows, spec.out),
      result.status == SimulationStatus::kCompleted
          ? ""
          : fmt::format(" ({})", StatusMeaning(result.status)));
}

}  // namespace platoon::commands
