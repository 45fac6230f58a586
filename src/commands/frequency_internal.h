#pragma once
// What `frequency`'s two routes share (frequency.cc: the paper's member through its tuned
// transfer functions; frequency_family.cc: every other member of the model family).

#include <nlohmann/json.hpp>

#include <complex>
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "platoon/commands/frequency.h"
#include "platoon/common/output_file.h"

namespace platoon::commands::detail {

// `vehicles`: empty (the last, `last`), "all" (first..last) or a list of whole numbers there.
std::vector<std::int64_t> ParseVehicleList(const std::string& text, std::int64_t first,
                                           std::int64_t last);
// The sizes of request.n_list.
std::vector<std::int64_t> Sizes(const FrequencyRequest& request);
// The platoon of size N as the request gives it: its model with n = N, then its vehicle table
// and spread resolved for that N (the seed's streams draw vehicles 1..N of any size alike), so
// that a message names what was given, never the arrays of the unused default n. Refers to
// `request`, which must outlive it.
PlatoonOfSize ModelOfSize(const FrequencyRequest& request);
// The model of the run: request.spec.ResolvedModel(), or with n_list that of its first size.
PlatoonParams RunModel(const FrequencyRequest& request);
nlohmann::json NumberOrNull(const std::optional<double>& v);
// "n,hinf_norm,log_hinf_norm,peak_frequency", one row per size (empty cells without a norm).
void WriteGrowthCsv(std::ostream& os, const HinfGrowth& growth);
// {points, growth} (and reason without a class).
nlohmann::json GrowthJson(const HinfGrowth& growth);
// Fills `table` with `log_at(j, c)` = ln G (complex) of vehicle column c at grid[j]; false when
// `stop` said stop (polled every 64 rows).
bool FillBodeRows(const std::vector<std::int64_t>& vehicles, std::vector<double> grid,
                  const Stop& stop,
                  const std::function<bool(std::size_t j, std::vector<std::complex<double>>& logs)>&
                      logs_at,
                  BodeTable& table);

// The frequencies of an --omega list or an --omega-file, sorted ascending with repeats dropped
// (the Bode rows, whose continuous phase follows the grid upwards); empty for LO:HI:COUNT or
// the automatic grid. Each finite and > 0; not both options.
std::vector<double> ExplicitOmega(const FrequencyRequest& request);

// The --json's grid (omega_min, omega_max, points) and files (out, plot; null when not given).
void AddGridAndFiles(const FrequencyRequest& request, double omega_min, double omega_max,
                     std::int64_t points, nlohmann::json& j);
// The Bode table when `bode`, `file` or request.plot asks for it, filled by `fill` (false:
// stopped), then the CSV committed to `file` and the plot drawn. False when stopped.
bool FinishBode(const FrequencyRequest& request, bool bode, std::optional<OutputFile>& file,
                const DrawBode& draw, FrequencyRun& run,
                const std::function<bool(BodeTable& table)>& fill);

// The model family's route of RunFrequency (any member but the paper's, or output gamma).
FrequencyRun RunFamilyFrequency(const FrequencyRequest& request, const FrequencyOptions& grid,
                                bool bode, const DrawBode& draw, const Stop& stop);
nlohmann::json FamilyJson(const FrequencyRequest& request, const FrequencyRun& run);

}  // namespace platoon::commands::detail
