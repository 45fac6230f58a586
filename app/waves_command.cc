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
#include "platoon/analysis/circular_spectrum.h"
#include "platoon/common/output_file.h"
#include "platoon/simulation/simulation_spec.h"
#include "platoon/common/validation.h"
#include "platoon/analysis/wave_speeds.h"

namespace platoon::cli {
namespace {

struct WavesArgs {
  FieldOptions fields;
  bool json = false;
  std::string out;
};

// One CSV row per mode: m, phi, then per root c = -Im(nu)/phi and alpha = Re(nu)
// (eq. wvgen). At phi = 0 the velocity is undefined and written as nan.
void WriteModes(std::ostream& os, const std::vector<CircularMode>& modes) {
  os << "m,phi,velocity_1,damping_1,velocity_2,damping_2,velocity_3,damping_3\n";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const CircularMode& mode : modes) {
    os << fmt::format("{},{}", mode.m, mode.phi);
    for (const std::complex<double>& nu : mode.nu) {
      const double velocity = mode.phi == 0.0 ? nan : -nu.imag() / mode.phi;
      os << fmt::format(",{},{}", velocity, nu.real());
    }
    os << '\n';
  }
}

int RunWaves(const WavesArgs& args) {
  SimulationSpec spec;
  args.fields.Apply(spec);
  const PlatoonParams& p = spec.model;
  p.Validate();
  std::optional<OutputFile> file;
  if (!args.out.empty()) file.emplace(args.out);
  // eq. velc is derived for the third-order vehicle; for order 2 it does not apply.
  const WaveSpeeds w = p.order == 3 ? SignalVelocities(p) : WaveSpeeds{};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double c_plus = p.order == 3 && w.real ? w.c_plus : nan;
  const double c_minus = p.order == 3 && w.real ? w.c_minus : nan;
  const std::int64_t modes = p.vehicles();
  if (file) {
    WriteModes(file->stream(), CircularSpectrum(p));
    file->Commit();
  }
  if (args.json) {
    nlohmann::json j;
    j["c_plus"] = c_plus;  // NaN is written as null
    j["c_minus"] = c_minus;
    j["n"] = p.n;
    j["modes"] = modes;
    j["out"] = file ? nlohmann::json(args.out) : nlohmann::json(nullptr);
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::cout << fmt::format("signal velocities (eq. velc): c+ = {} vehicles/s, c- = {} vehicles/s\n",
                           FormatNumber(c_plus), FormatNumber(c_minus));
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
      "m = 0 row has velocity nan (phi = 0). Order 2 has two roots per mode (the third columns "
      "are nan) and no c+-. The topology option is ignored (always the ring).");
  return [args]() { return RunWaves(*args); };
}

}  // namespace platoon::cli
