#pragma once
// The JSON API of `platoon explore`, without HTTP: each endpoint runs a command of the library
// (platoon/commands/) from options given as text, by the command's own option table, so that
// names, defaults, validation and messages are the CLI's. The server (explorer/server.h) maps
// a request's query or JSON body to Parameters and the Response back to HTTP.
//
// A network client is not trusted with the machine: the options that name files (out, plot,
// vehicle_params, a scenario file, ...) are refused, and every request has a compute budget
// (Limits) whose breach is a 400 naming the field, its value and the limit.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "platoon/commands/options.h"

namespace platoon::explorer {

// The compute budget of one request. The defaults keep one request at N = 250 well under a
// second and the largest one allowed (N = 10^4, coarse sampling) to seconds.
struct Limits {
  std::size_t max_body = 64 * 1024;   // bytes of a request body
  std::size_t max_parameters = 64;    // options in one request
  std::size_t max_value_length = 4096;  // characters of one option's text
  std::int64_t max_n = 10000;         // followers N (also every entry of an N list)
  double max_t_end = 5000.0;          // simulated time [s]
  std::int64_t max_cells = 2'000'000;  // samples x vehicles x quantities of a simulation
  std::int64_t max_sizes = 16;        // entries of an N list (n_list, flock_n)
  std::int64_t max_frequencies = 4000;  // points of a Bode grid
  std::int64_t max_grid = 41;         // points per axis of the stability map
  std::int64_t max_dense_n = 500;     // N of the dense (O(N^3)) path spectrum
};

// Options as text, in the order given; a name may repeat (repeated options such as
// disturbance, or a later value replacing an earlier one as on the command line).
using Parameters = std::vector<std::pair<std::string, std::string>>;

struct Response {
  int status = 200;     // 200; 400 bad input (body {"error": message}); 404 unknown endpoint;
                        // 409 cancelled by a newer request; 500 failure
  nlohmann::json body;  // the command's --json document (with arrays), or {"error": ...}
};

// The endpoints, /api/<name>: stability, waves, simulate, transient, frequency, map, options.
const std::vector<std::string>& Endpoints();

// Runs `endpoint` with `parameters`. `stop` is polled by the long computations (a newer request
// of the same kind, the server stopping); once it is true the result is a 409. Never throws for
// bad input: the message is the response.
Response Call(std::string_view endpoint, const Parameters& parameters, const Limits& limits,
              const commands::Stop& stop = {});

}  // namespace platoon::explorer
