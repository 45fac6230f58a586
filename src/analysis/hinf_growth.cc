#include "platoon/analysis/frequency.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <tuple>
#include <vector>

#include "line_fit.h"
#include "platoon/common/validation.h"

namespace platoon {

// ---------------------------------------------------------------------------------------------
// Growth with N

HinfGrowth ComputeHinfGrowth(const PlatoonParams& params, const FrequencyInput& input,
                             FrequencyOutput output, const std::vector<std::int64_t>& ns,
                             const FrequencyOptions& options, const std::function<bool()>& stop,
                             const PlatoonOfSize& platoon_of_size) {
  options.Validate();
  return ComputeGrowth(ns, [&](std::int64_t n) -> std::optional<GrowthPoint> {
    PlatoonParams p = platoon_of_size ? platoon_of_size(n) : params;
    p.n = n;
    const HinfResult r = ComputeHinf(p, input, output, {n}, options, stop);
    if (r.stopped) return std::nullopt;
    GrowthPoint point;
    point.n = n;
    const VehicleNorm& v = r.per_vehicle.front();
    if (r.reason.empty()) {
      point.hinf_norm = v.hinf_norm;
      point.log_hinf_norm = v.log_hinf_norm;
      point.peak_frequency = v.peak_frequency;
    } else {
      point.reason = r.reason;
    }
    return point;
  }, stop);
}

HinfGrowth ComputeGrowth(const std::vector<std::int64_t>& ns,
                         const std::function<std::optional<GrowthPoint>(std::int64_t n)>& norm_at,
                         const std::function<bool()>& stop) {
  if (ns.empty()) ThrowInvalid("n_list", "\"\"", "must list at least one N");
  for (std::int64_t n : ns) RequireAtLeast("n_list", n, 1);
  HinfGrowth growth;
  std::vector<double> log_n, n_values, log_norm;
  for (std::int64_t n : ns) {
    if (stop && stop()) {
      growth.stopped = true;
      growth.reason = "stopped";
      return growth;
    }
    const std::optional<GrowthPoint> computed = norm_at(n);
    if (!computed) {
      growth.stopped = true;
      growth.reason = "stopped";
      return growth;
    }
    const GrowthPoint& point = *computed;
    if (point.reason.empty()) {
      if (std::isfinite(point.log_hinf_norm)) {
        log_n.push_back(std::log(static_cast<double>(n)));
        n_values.push_back(static_cast<double>(n));
        log_norm.push_back(point.log_hinf_norm);
      }
    } else if (growth.reason.empty()) {
      growth.reason = fmt::format("N = {}: {}", n, point.reason);
    }
    growth.points.push_back(point);
  }
  if (!growth.reason.empty()) return growth;
  if (log_n.size() < 3) {
    growth.reason = "the growth class needs at least three sizes with a finite norm";
    return growth;
  }
  const double n_lo = *std::min_element(n_values.begin(), n_values.end());
  const double n_hi = *std::max_element(n_values.begin(), n_values.end());
  if (n_hi < 2.0 * n_lo) {
    growth.reason = "the growth class needs sizes spanning a factor of at least 2 in N";
    return growth;
  }
  GrowthFit fit;
  std::tie(fit.exponent, fit.power_residual) = detail::FitLine(log_n, log_norm);
  std::tie(fit.rate, fit.exponential_residual) = detail::FitLine(n_values, log_norm);
  const auto at = [&](double n) {
    return log_norm[static_cast<std::size_t>(std::find(n_values.begin(), n_values.end(), n) -
                                             n_values.begin())];
  };
  const double excess = at(n_hi) - at(n_lo) - std::log(100.0 * n_hi / n_lo);
  if (fit.exponent < 0.1) {
    fit.growth_class = GrowthClass::kBounded;
  } else if (fit.exponential_residual < fit.power_residual && excess > 0.0) {
    fit.growth_class = GrowthClass::kExponential;
  } else {
    fit.growth_class = GrowthClass::kPolynomial;
  }
  growth.growth = fit;
  return growth;
}

std::string_view GrowthClassName(GrowthClass growth_class) {
  switch (growth_class) {
    case GrowthClass::kBounded:
      return "bounded";
    case GrowthClass::kPolynomial:
      return "polynomial";
    case GrowthClass::kExponential:
      return "exponential";
  }
  return "polynomial";
}

}  // namespace platoon
