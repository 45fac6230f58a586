// The dispatch of the JSON API: options as text through each command's option table (the CLI's
// names, defaults and messages), the refusals of a network API (files, the compute budget),
// and the results as the commands' --json documents with the arrays a page plots.

#include "platoon/explorer/api.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "budget.h"
#include "endpoints.h"
#include "platoon/common/validation.h"

namespace platoon::explorer {
namespace {

Response Error(int status, std::string message) {
  return {status, nlohmann::json{{"error", std::move(message)}}};
}

}  // namespace

const std::vector<std::string>& Endpoints() {
  static const std::vector<std::string> names = {"stability", "waves",     "simulate", "transient",
                                                 "frequency", "map", "options"};
  return names;
}

Response Call(std::string_view endpoint, const Parameters& parameters, const Limits& limits,
              const commands::Stop& stop) {
  const std::vector<std::string>& names = Endpoints();
  if (std::find(names.begin(), names.end(), endpoint) == names.end()) {
    return Error(404, fmt::format("unknown endpoint \"{}\": the endpoints are {}",
                                  EscapeControl(endpoint), fmt::join(names, ", ")));
  }
  try {
    CheckParameters(parameters, limits);
    nlohmann::json body;
    if (endpoint == "stability") body = StabilityEndpoint(parameters, limits, stop);
    if (endpoint == "waves") body = WavesEndpoint(parameters, limits);
    if (endpoint == "simulate") body = SimulateEndpoint(parameters, limits, stop);
    if (endpoint == "transient") body = TransientEndpoint(parameters, limits, stop);
    if (endpoint == "frequency") body = FrequencyEndpoint(parameters, limits, stop);
    if (endpoint == "map") body = MapEndpoint(parameters, limits, stop);
    if (endpoint == "options") body = OptionsEndpoint();
    // A stopped command returns what it finished; that is not the answer that was asked.
    if (stop && stop()) {
      return Error(409, "cancelled: a newer request of the same kind arrived, or the server "
                        "is stopping");
    }
    return {200, std::move(body)};
  } catch (const std::invalid_argument& e) {
    return Error(400, e.what());
  } catch (const std::exception& e) {
    return Error(500, fmt::format("failure: {}", e.what()));
  }
}

}  // namespace platoon::explorer
