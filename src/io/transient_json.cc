#include "platoon/io/transient_json.h"

#include <string>

namespace platoon {

nlohmann::json ToJson(const TransientReport& r) {
  const TransientMeasurement& m = r.measured;
  nlohmann::json measured = {{"half_period", m.half_period_found ? nlohmann::json(m.half_period)
                                                                 : nlohmann::json(nullptr)},
                             {"amplitudes", m.amplitudes},
                             {"amplitude_ratios", m.amplitude_ratios},
                             {"total_abs_error", m.total_abs_error},
                             {"tail_estimate", m.tail_estimate},
                             {"converged", m.converged},
                             {"status", std::string(StatusName(m.status))},
                             {"t_final", m.t_final},
                             {"solver", ToJson(m.stats)}};
  nlohmann::json j = {{"predicted", nullptr}, {"measured", measured}, {"relative_errors", nullptr}};
  if (r.predicted) {
    const TransientPrediction& p = *r.predicted;
    j["predicted"] = {{"c_plus", p.c_plus},
                      {"c_minus", p.c_minus},
                      {"first_amplitude", p.first_amplitude},
                      {"amplitude_ratio", p.amplitude_ratio},
                      {"half_period", p.half_period},
                      {"jhat", p.jhat},
                      {"total_abs_error", p.total_abs_error}};
  } else {
    j["prediction_reason"] = r.prediction_reason;
  }
  if (r.relative_errors) {
    j["relative_errors"] = {{"first_amplitude", r.relative_errors->first_amplitude},
                            {"amplitude_ratios", r.relative_errors->amplitude_ratios},
                            {"half_period", r.relative_errors->half_period}};
  }
  return j;
}

}  // namespace platoon
