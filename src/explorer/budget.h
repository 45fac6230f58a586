#pragma once
// The compute budget of one request (Limits, explorer/api.h), checked on the request as the
// command's option table built it and before any work. A breach throws std::invalid_argument in
// the form of every other bad value: "<field> = <value> is invalid: <the limit and why>".

#include <cstdint>
#include <string>
#include <string_view>

#include "platoon/explorer/api.h"
#include "platoon/simulation/simulation_spec.h"

namespace platoon::explorer {

// out, plot, vehicle_params, journal, resume, scenario_file ('-' or '_').
bool NamesFile(std::string_view name);
// The parameters of a request: their count, each text's length, and no option naming a file.
void CheckParameters(const Parameters& parameters, const Limits& limits);
// "\"<text>\"", the value of a message.
std::string Quoted(std::string_view text);

// N of the model within limits.max_n.
void CheckModel(const SimulationSpec& spec, const Limits& limits);
// N, t_end and the samples (rows x vehicles x quantities) within the limits.
void CheckSimulation(const SimulationSpec& spec, const Limits& limits);
// An N list (start:stop:count or a comma list; empty: none): at most max_sizes entries, each
// within max_n. Counted before it is expanded, so that a huge count allocates nothing.
void CheckSizeList(std::string_view field, const std::string& text, const Limits& limits);
// A grid "LO:HI:COUNT" of at most `max_count` points; empty passes.
void CheckGridCount(std::string_view field, const std::string& text, std::int64_t max_count);

}  // namespace platoon::explorer
