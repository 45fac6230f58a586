// `platoon waves`: signal velocities (eq. velc) and the phase velocity and damping of every
// mode of the circular system (eq. wvgen), as in Fig. sigVel.

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "cli_support.h"
#include "commands.h"
#include "platoon/analysis/applicability.h"
#include "platoon/analysis/circular_spectrum.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/common/output_file.h"
#include "platoon/common/validation.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::cli {
namespace {

struct WavesArgs {
  FieldOptions fields;
  bool json = false;
  std::string out;
};

// One CSV row per mode: m, phi, then per root c = -Im(nu)/phi and alpha = Re(nu)
// (eq. wvgen); `roots` is 3 for order 3 and 2 for the double integrator. At phi = 0 the
// velocity is undefined and its cell is empty.
void WriteModes(std::ostream& os, const std::vector<CircularMode>& modes, int roots) {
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

int RunWaves(const WavesArgs& args) {
  SimulationSpec spec;
  args.fields.Apply(spec);
  const PlatoonParams& p = spec.model;
  p.Validate();
  RequireApplies(CircularSpectrumApplies(p), "the circular spectrum");
  // eq. velc is derived for the third-order vehicle; where it does not apply, c+- are absent
  // and the reason is reported instead.
  const Applicability velocities = SignalVelocitiesApply(p);
  const std::optional<WaveSpeeds> w =
      velocities ? std::optional<WaveSpeeds>(SignalVelocities(p)) : std::nullopt;
  std::optional<OutputFile> file;
  if (!args.out.empty()) file.emplace(args.out);
  const std::int64_t modes = p.vehicles();
  if (file) {
    WriteModes(file->stream(), CircularSpectrum(p), p.order);
    file->Commit();
  }
  if (args.json) {
    nlohmann::json j;
    j["c_plus"] = w ? nlohmann::json(w->c_plus) : nlohmann::json(nullptr);
    j["c_minus"] = w ? nlohmann::json(w->c_minus) : nlohmann::json(nullptr);
    if (!w) j["c_reason"] = velocities.reason();
    j["n"] = p.n;
    j["modes"] = modes;
    j["out"] = file ? nlohmann::json(args.out) : nlohmann::json(nullptr);
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  if (w) {
    std::cout << fmt::format(
        "signal velocities (eq. velc): c+ = {} vehicles/s, c- = {} vehicles/s\n",
        FormatNumber(w->c_plus), FormatNumber(w->c_minus));
  } else {
    std::cout << "signal velocities (eq. velc): not applicable: " << velocities.reason() << '\n';
  }
  if (file) {
    std::cout << fmt::format("wrote {} modes (m = 0..{}) to {}\n", modes, p.n, args.out);
  } else {
    std::cout << "mode table not written (use --out FILE.csv)\n";
  }
  return kExitOk;
}

}  // namespace

Runner AddWavesCommand(CLI::App& app) {
  auto args = std::make_shared<WavesArgs>();
  CLI::App* cmd = app.add_subcommand(
      "waves",
      "Signal velocities c+- (eq. velc) and, for every mode m = 0..N of the circular system, "
      "the phase velocity -Im(nu)/phi [vehicles/s] and damping Re(nu) [1/s] of the three roots "
      "(eq. wvgen).\nExit status: 0 done, 2 bad input.");
  args->fields.Register(*cmd, {FieldGroup::kModel});
  cmd->add_flag("--json", args->json, "print c_plus, c_minus, n, modes, out as JSON");
  cmd->add_option("--out", args->out,
                  "CSV of the modes: m,phi,velocity_1,damping_1,...,damping_3 (written "
                  "atomically)");
  cmd->footer(
      "Roots are listed per mode by real part, descending (not continued along branches). The "
      "m = 0 row has empty velocity cells (phi = 0). Order 2 has two roots per mode (two pairs "
      "of columns) and no c+- (c_plus, c_minus null with c_reason). The topology option is "
      "ignored (always the ring).");
  return [args]() { return RunWaves(*args); };
}

}  // namespace platoon::cli
