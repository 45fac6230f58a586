#include "platoon/design/gain_optimizer.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <nlopt.hpp>

#include "platoon/analysis/transient.h"
#include "platoon/analysis/wave_speeds.h"
#include "platoon/common/validation.h"

namespace platoon {
namespace {

struct Constraint {
  std::string name;
  // g(x) <= 0 when satisfied; gradient written when grad is non-null.
  std::function<double(const double* x, double* grad)> g;
};

double Margin(double a, double gx, double gv) {
  return (a * gv - gx) / std::sqrt(2.0 * gv * gv * gv);
}

std::vector<Constraint> Constraints(const GainDesignProblem& p) {
  const double a = p.friction, eps = p.epsilon;
  std::vector<Constraint> c;
  c.push_back({"gx >= epsilon (condition I: gx > 0)", [eps](const double* x, double* g) {
                 if (g) g[0] = -1, g[1] = 0, g[2] = 0;
                 return eps - x[0];
               }});
  c.push_back({"gv >= epsilon (condition I: gv > 0)", [eps](const double* x, double* g) {
                 if (g) g[0] = 0, g[1] = -1, g[2] = 0;
                 return eps - x[1];
               }});
  // a - gx/gv >= eps, multiplied by gv > 0 to keep it linear.
  c.push_back(
      {"a - gx/gv >= epsilon (condition I: a > gx/gv)", [a, eps](const double* x, double* g) {
         if (g) g[0] = 1, g[1] = -(a - eps), g[2] = 0;
         return x[0] - (a - eps) * x[1];
       }});
  c.push_back({"beta_v <= (a gv - gx)/sqrt(2 gv^3) - epsilon (condition III, eq. modStabCrit)",
               [a, eps](const double* x, double* g) {
                 const double gx = x[0], gv = x[1];
                 const double s = std::sqrt(2.0 * gv * gv * gv);
                 if (g) {
                   g[0] = 1.0 / s;
                   g[1] = -(a / s - 1.5 * (a * gv - gx) / (s * gv));
                   g[2] = 1;
                 }
                 return x[2] - Margin(a, gx, gv) + eps;
               }});
  c.push_back({"beta_v >= epsilon (beta_v > 0)", [eps](const double* x, double* g) {
                 if (g) g[0] = 0, g[1] = 0, g[2] = -1;
                 return eps - x[2];
               }});
  return c;
}

double MaxViolation(const std::vector<Constraint>& cs, const double* x) {
  double worst = 0;
  for (const Constraint& c : cs) worst = std::max(worst, c.g(x, nullptr));
  return worst;
}

// The largest feasible beta_v for given gains: the criterion falls as beta_v grows.
double BestBeta(const GainDesignProblem& p, double gx, double gv) {
  return std::min(1.0, Margin(p.friction, gx, gv) - p.epsilon);
}

void FillDerived(const GainDesignProblem& p, GainDesign& d) {
  d.rho_v = (1.0 - d.beta_v) / 2.0;
  d.criterion = DesignCriterion(p.friction, d.gx, d.gv, d.beta_v);
  d.jhat = 2.0 * p.friction * std::sqrt(d.criterion);
  PlatoonParams params;
  params.friction = p.friction;
  params.gx = d.gx;
  params.gv = d.gv;
  params.rho_v = d.rho_v;
  const WaveSpeeds w = SignalVelocities(params);
  d.c_plus = w.c_plus;
  d.c_minus = w.c_minus;
}

void FillActive(const GainDesignProblem& p, GainDesign& d) {
  const double x[3] = {d.gx, d.gv, d.beta_v};
  const double tol = 1e-6 * std::max(1.0, p.gain_max);
  for (const Constraint& c : Constraints(p)) {
    if (std::abs(c.g(x, nullptr)) <= tol) d.active_constraints.push_back(c.name);
  }
  if (std::abs(d.gx - p.gain_max) <= tol) d.active_constraints.push_back("gx <= gain_max");
  if (std::abs(d.gv - p.gain_max) <= tol) d.active_constraints.push_back("gv <= gain_max");
  if (std::abs(d.beta_v - 1.0) <= 1e-9) d.active_constraints.push_back("beta_v <= 1 (rho_v >= 0)");
}

// Grid of (gx, gv) with the best beta_v; the feasible points seed the local solver.
std::vector<std::array<double, 3>> FeasibleStarts(const GainDesignProblem& p) {
  const auto cs = Constraints(p);
  std::vector<std::array<double, 3>> starts;
  if (p.gain_max < p.epsilon) return starts;
  const int steps = 24;
  for (int i = 0; i <= steps; ++i) {
    for (int j = 0; j <= steps; ++j) {
      const double gx = p.epsilon + (p.gain_max - p.epsilon) * i / steps;
      const double gv = p.epsilon + (p.gain_max - p.epsilon) * j / steps;
      const std::array<double, 3> x = {gx, gv, BestBeta(p, gx, gv)};
      if (MaxViolation(cs, x.data()) <= 0) starts.push_back(x);
    }
  }
  std::sort(starts.begin(), starts.end(), [&](const auto& l, const auto& r) {
    return DesignCriterion(p.friction, l[0], l[1], l[2]) <
           DesignCriterion(p.friction, r[0], r[1], r[2]);
  });
  if (starts.size() > 8) starts.resize(8);
  return starts;
}

struct NloptCallback {
  std::function<double(const double*, double*)> f;
};

double Trampoline(unsigned, const double* x, double* grad, void* data) {
  return static_cast<NloptCallback*>(data)->f(x, grad);
}

}  // namespace

void GainDesignProblem::Validate() const {
  RequirePositive("friction", friction);
  RequirePositive("gain_max", gain_max);
  RequireFinite("epsilon", epsilon);
  if (epsilon < 0) ThrowInvalid("epsilon", epsilon, "must be >= 0");
}

PlatoonParams GainDesign::Params(const PlatoonParams& base) const {
  PlatoonParams p = base;
  p.gx = gx;
  p.gv = gv;
  p.rho_x = 0.5;
  p.rho_v = rho_v;
  return p;
}

double DesignCriterion(double a, double gx, double gv, double beta_v) {
  return 1.0 / (gx * gx) + 2.0 * a / (gv * gv * beta_v * beta_v * gx);
}

GainDesign OptimizeGains(const GainDesignProblem& problem) {
  problem.Validate();
  GainDesign best;
  const auto starts = FeasibleStarts(problem);
  if (starts.empty()) {
    best.message = fmt::format(
        "infeasible: no gx, gv in [epsilon, gain_max] = [{}, {}] satisfy the tightened stability "
        "conditions with beta_v >= epsilon for friction a = {} (condition III needs "
        "(a gv - gx)/sqrt(2 gv^3) >= 2 epsilon); raise gain_max or lower epsilon",
        FormatNumber(problem.epsilon), FormatNumber(problem.gain_max),
        FormatNumber(problem.friction));
    return best;
  }
  const auto cs = Constraints(problem);
  const double lower_gain = std::max(problem.epsilon, 1e-9);
  best.criterion = std::numeric_limits<double>::infinity();
  nlopt::result best_result = nlopt::FAILURE;
  for (const auto& start : starts) {
    nlopt::opt opt(nlopt::LD_SLSQP, 3);
    opt.set_lower_bounds({lower_gain, lower_gain, std::max(problem.epsilon, 1e-9)});
    opt.set_upper_bounds({problem.gain_max, problem.gain_max, 1.0});
    const double a = problem.friction;
    NloptCallback objective{[a](const double* x, double* g) {
      const double gx = x[0], gv = x[1], b = x[2];
      if (g) {
        g[0] = -2.0 / (gx * gx * gx) - 2.0 * a / (gv * gv * b * b * gx * gx);
        g[1] = -4.0 * a / (gv * gv * gv * b * b * gx);
        g[2] = -4.0 * a / (gv * gv * b * b * b * gx);
      }
      return DesignCriterion(a, gx, gv, b);
    }};
    opt.set_min_objective(
        [](unsigned n, const double* x, double* g, void* d) { return Trampoline(n, x, g, d); },
        &objective);
    std::vector<NloptCallback> constraints;
    constraints.reserve(cs.size());
    for (const Constraint& c : cs) constraints.push_back({c.g});
    for (NloptCallback& c : constraints) {
      opt.add_inequality_constraint(
          [](unsigned n, const double* x, double* g, void* d) { return Trampoline(n, x, g, d); },
          &c, 1e-12);
    }
    opt.set_xtol_rel(1e-12);
    opt.set_ftol_rel(1e-15);
    opt.set_maxeval(2000);
    std::vector<double> x(start.begin(), start.end());
    double f = 0;
    nlopt::result result;
    try {
      result = opt.optimize(x, f);
    } catch (const std::exception&) {
      continue;  // a failed start (roundoff in SLSQP); the others decide
    }
    if (MaxViolation(cs, x.data()) > 1e-9 || !(f < best.criterion)) continue;
    best.gx = x[0];
    best.gv = x[1];
    best.beta_v = x[2];
    best.criterion = f;
    best_result = result;
  }
  if (!std::isfinite(best.criterion)) {
    best.message = "the solver failed from every start";
    return best;
  }
  best.feasible = true;
  best.converged = best_result > 0;
  best.message = fmt::format("NLopt SLSQP result code {}", static_cast<int>(best_result));
  FillDerived(problem, best);
  FillActive(problem, best);
  return best;
}

SimulatedDesign OptimizeSimulated(const GainDesignProblem& problem, std::int64_t n,
                                  int max_evaluations, const std::function<bool()>& stop) {
  RequireAtLeast("n", n, 1);
  RequireAtLeast("max_evaluations", max_evaluations, 1);
  SimulatedDesign out;
  out.proxy = OptimizeGains(problem);
  if (!out.proxy.feasible) {
    out.best = out.proxy;
    return out;
  }
  PlatoonParams base;
  base.n = n;
  base.friction = problem.friction;
  const auto simulated_e = [&](const double* x) {
    GainDesign d;
    d.gx = x[0];
    d.gv = x[1];
    d.beta_v = x[2];
    d.rho_v = (1.0 - x[2]) / 2.0;
    ++out.evaluations;
    const TransientReport r = AnalyzeTransient(d.Params(base), TransientOptions{}, stop);
    if (r.measured.status != SimulationStatus::kCompleted)
      return std::numeric_limits<double>::max();
    return r.measured.total_abs_error;
  };
  const double x0[3] = {out.proxy.gx, out.proxy.gv, out.proxy.beta_v};
  out.proxy_total_abs_error = simulated_e(x0);

  const auto cs = Constraints(problem);
  nlopt::opt opt(nlopt::LN_COBYLA, 3);
  const double lower_gain = std::max(problem.epsilon, 1e-9);
  opt.set_lower_bounds({lower_gain, lower_gain, std::max(problem.epsilon, 1e-9)});
  opt.set_upper_bounds({problem.gain_max, problem.gain_max, 1.0});
  if (stop && stop()) {
    out.best = out.proxy;
    return out;
  }
  NloptCallback objective{[&](const double* x, double*) {
    if (stop && stop()) throw nlopt::forced_stop();
    return simulated_e(x);
  }};
  opt.set_min_objective(
      [](unsigned k, const double* x, double* g, void* d) { return Trampoline(k, x, g, d); },
      &objective);
  std::vector<NloptCallback> constraints;
  constraints.reserve(cs.size());
  for (const Constraint& c : cs)
    constraints.push_back({[g = c.g](const double* x, double*) { return g(x, nullptr); }});
  for (NloptCallback& c : constraints) {
    opt.add_inequality_constraint(
        [](unsigned k, const double* x, double* g, void* d) { return Trampoline(k, x, g, d); }, &c,
        1e-10);
  }
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_rel(1e-4);
  opt.set_initial_step({0.05 * problem.gain_max, 0.05 * problem.gain_max, 0.02});
  std::vector<double> x(x0, x0 + 3);
  double f = out.proxy_total_abs_error;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(x, f);
  } catch (const std::exception& e) {
    out.best.message = e.what();
  }
  if (MaxViolation(cs, x.data()) > 1e-9 || !(f <= out.proxy_total_abs_error)) {
    x.assign(x0, x0 + 3);
    f = out.proxy_total_abs_error;
  }
  out.best.gx = x[0];
  out.best.gv = x[1];
  out.best.beta_v = x[2];
  out.best.feasible = true;
  out.best.converged = result > 0;
  if (out.best.message.empty()) {
    out.best.message = fmt::format("NLopt COBYLA result code {}", static_cast<int>(result));
  }
  FillDerived(problem, out.best);
  FillActive(problem, out.best);
  out.total_abs_error = f;
  out.improvement = 1.0 - f / out.proxy_total_abs_error;
  return out;
}

}  // namespace platoon
