#include "platoon/commands/waves.h"

#include <fmt/format.h>

#include <optional>

#include "platoon/analysis/applicability.h"
#include "platoon/commands/model_json.h"
#include "platoon/common/output_file.h"

namespace platoon::commands {

const CommandHelp& WavesHelp() {
  static const CommandHelp help{
      "waves",
      "Signal velocities c+- (eq. velc) and, for every mode m = 0..N of the circular system, "
      "the phase velocity -Im(nu)/phi [vehicles/s] and damping Re(nu) [1/s] of the three roots "
      "(eq. wvgen).",
      "Roots are listed per mode by real part, descending (not continued along branches). The "
      "m = 0 row has empty velocity cells (phi = 0). Order 2 has two roots per mode (two pairs "
      "of columns) and no c+- (c_plus, c_minus null with c_reason). The topology option is "
      "ignored (always the ring)."};
  return help;
}

const OptionTable<WavesRequest>& WavesOptions() {
  static const OptionTable<WavesRequest> table = [] {
    OptionTable<WavesRequest> t;
    AddSimulationFields(t, &WavesRequest::spec, {FieldGroup::kModel});
    AddText(t, "out",
            "CSV of the modes: m,phi,velocity_1,damping_1,...,damping_3 (written atomically)",
            [](WavesRequest& r) -> std::string& { return r.out; });
    return t;
  }();
  return table;
}

WavesReport RunWaves(const WavesRequest& request, bool spectrum) {
  WavesReport report;
  report.params = request.spec.ResolvedModel();
  RequirePaperMember(report.params, "waves");
  const PlatoonParams& p = report.params;
  p.Validate();
  RequireApplies(CircularSpectrumApplies(p), "the circular spectrum");
  // eq. velc is derived for the third-order vehicle; where it does not apply, c+- are absent
  // and the reason is reported instead.
  const Applicability velocities = SignalVelocitiesApply(p);
  if (velocities) {
    report.speeds = SignalVelocities(p);
  } else {
    report.speeds_reason = velocities.reason();
  }
  report.modes = p.vehicles();
  report.roots = p.order;
  std::optional<OutputFile> file;
  if (!request.out.empty()) file.emplace(request.out);
  if (spectrum || file) report.spectrum = CircularSpectrum(p);
  if (file) {
    WriteModesCsv(file->stream(), report.spectrum, report.roots);
    file->Commit();
  }
  return report;
}

void WriteModesCsv(std::ostream& os, const std::vector<CircularMode>& modes, int roots) {
  os << "m,phi";
  for (int r = 1; r <= roots; ++r) os << fmt::format(",velocity_{0},damping_{0}", r);
  os << '\n';
  for (const CircularMode& mode : modes) {
    os << fmt::format("{},{}", mode.m, FormatNumber(mode.phi));
    for (int r = 0; r < roots; ++r) {
      const std::complex<double>& nu = mode.nu[static_cast<std::size_t>(r)];
      const std::string velocity = mode.phi == 0.0 ? "" : FormatNumber(-nu.imag() / mode.phi);
      os << fmt::format(",{},{}", velocity, FormatNumber(nu.real()));
    }
    os << '\n';
  }
}

nlohmann::json ToJson(const WavesRequest& request, const WavesReport& r) {
  nlohmann::json j;
  j["c_plus"] = r.speeds ? nlohmann::json(r.speeds->c_plus) : nlohmann::json(nullptr);
  j["c_minus"] = r.speeds ? nlohmann::json(r.speeds->c_minus) : nlohmann::json(nullptr);
  if (!r.speeds) j["c_reason"] = r.speeds_reason;
  j["n"] = r.params.n;
  j["modes"] = r.modes;
  j["out"] = request.out.empty() ? nlohmann::json(nullptr) : nlohmann::json(request.out);
  j["parameters"] = ModelJson(r.params, request.spec.variation);
  return j;
}

}  // namespace platoon::commands
