#include "platoon/analysis/delay_spectrum.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "platoon/common/validation.h"
#include "platoon/model/family.h"

namespace platoon {
namespace {

using Complex = std::complex<double>;
using Eigen::Index;

// Chebyshev points x_j = cos(j pi / M) on [-1, 1] and their differentiation matrix (Trefethen,
// Spectral Methods in MATLAB, cheb.m), the diagonal as minus the row's other entries.
Eigen::MatrixXd ChebyshevDifferentiation(int m, Eigen::VectorXd& x) {
  x.resize(m + 1);
  for (int j = 0; j <= m; ++j) x(j) = std::cos(std::numbers::pi * j / m);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(m + 1, m + 1);
  const auto c = [m](int i) { return (i == 0 || i == m ? 2.0 : 1.0) * (i % 2 == 0 ? 1.0 : -1.0); };
  for (int i = 0; i <= m; ++i) {
    double sum = 0.0;
    for (int j = 0; j <= m; ++j) {
      if (i == j) continue;
      d(i, j) = c(i) / c(j) / (x(i) - x(j));
      sum += d(i, j);
    }
    d(i, i) = -sum;
  }
  return d;
}

// The Lagrange basis l_0..l_M on the Chebyshev points at y in [-1, 1] (barycentric weights
// (-1)^j, halved at the ends).
Eigen::VectorXd LagrangeAt(const Eigen::VectorXd& x, double y) {
  const Index m = x.size() - 1;
  Eigen::VectorXd l = Eigen::VectorXd::Zero(m + 1);
  for (Index j = 0; j <= m; ++j) {
    if (std::abs(y - x(j)) < 1e-15) {
      l(j) = 1.0;
      return l;
    }
  }
  double total = 0.0;
  for (Index j = 0; j <= m; ++j) {
    const double w = (j % 2 == 0 ? 1.0 : -1.0) * (j == 0 || j == m ? 0.5 : 1.0);
    l(j) = w / (y - x(j));
    total += l(j);
  }
  return l / total;
}

std::vector<Complex> SortedEigenvalues(const Eigen::MatrixXd& g);

std::vector<Complex> GeneratorEigenvalues(const DelayEquation& eq, int m, double tau) {
  const Index n = eq.terms.front().a.rows();
  Eigen::VectorXd x;
  const Eigen::MatrixXd d = ChebyshevDifferentiation(m, x) * (2.0 / tau);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n * (m + 1), n * (m + 1));
  for (const DelayTerm& t : eq.terms) {
    // theta = -tau_k is y = 1 - 2 tau_k / tau on [-1, 1].
    const Eigen::VectorXd l = LagrangeAt(x, 1.0 - 2.0 * t.tau / tau);
    for (int j = 0; j <= m; ++j) {
      if (l(j) != 0.0) g.block(0, j * n, n, n) += l(j) * t.a;
    }
  }
  for (int i = 1; i <= m; ++i) {
    for (int j = 0; j <= m; ++j) {
      for (Index k = 0; k < n; ++k) g(i * n + k, j * n + k) = d(i, j);
    }
  }
  return SortedEigenvalues(g);
}

std::vector<Complex> SortedEigenvalues(const Eigen::MatrixXd& g) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(g, false).eigenvalues();
  std::vector<Complex> out(ev.data(), ev.data() + ev.size());
  std::sort(out.begin(), out.end(),
            [](Complex a, Complex b) { return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag(); });
  return out;
}

// The largest distance from each of `probe` to the nearest of `all`, relative to max(1, |z|).
double Distance(const std::vector<Complex>& probe, const std::vector<Complex>& all) {
  double worst = 0.0;
  for (const Complex& z : probe) {
    double nearest = HUGE_VAL;
    for (const Complex& y : all) nearest = std::min(nearest, std::abs(z - y));
    worst = std::max(worst, nearest / std::max(1.0, std::abs(z)));
  }
  return worst;
}

}  // namespace

void CollocationOptions::Validate() const {
  if (nodes < 2 || nodes > 200) ThrowInvalid("nodes", nodes, "must be in 2..200");
  if (count < 1) ThrowInvalid("count", count, "must be at least 1");
  RequirePositive("tolerance", tolerance);
  RequireAtLeast("max_size", max_size, 1);
  RequireFinite("convergence_margin", convergence_margin);
  if (convergence_margin < 0) ThrowInvalid("convergence_margin", convergence_margin, "must be >= 0");
}

CollocationRoots CollocationSpectrum(const DelayEquation& eq, const CollocationOptions& options) {
  options.Validate();
  CollocationRoots out;
  if (eq.terms.empty()) {
    out.reason = "the delay equation has no terms";
    return out;
  }
  const Index n = eq.terms.front().a.rows();
  double tau = 0.0;
  for (const DelayTerm& t : eq.terms) {
    if (t.a.rows() != n || t.a.cols() != n) ThrowInvalid("terms", "sizes", "must all be n x n");
    RequireFinite("tau", t.tau);
    if (t.tau < 0) ThrowInvalid("tau", t.tau, "must be >= 0");
    tau = std::max(tau, t.tau);
  }
  const auto take = [&](std::vector<Complex> roots) {
    out.unstable = 0;
    for (const Complex& z : roots) out.unstable += z.real() >= 0;
    roots.resize(std::min<std::size_t>(roots.size(), static_cast<std::size_t>(options.count)));
    out.rightmost = std::move(roots);
  };
  if (tau == 0.0) {
    if (n > options.max_size) {
      out.reason = fmt::format("the dense spectrum is solved up to size {}; here {}", options.max_size, n);
      return out;
    }
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (const DelayTerm& t : eq.terms) a += t.a;
    take(SortedEigenvalues(a));
    return out;
  }
  std::vector<Complex> previous;
  for (int m = options.nodes;; m += 4) {
    const std::int64_t size = static_cast<std::int64_t>(n) * (m + 1);
    if (size > options.max_size) {
      out.reason =
          previous.empty()
              ? fmt::format("the collocation matrix n (M + 1) = {} x {} = {} exceeds its cap {} "
                            "(a dense eigenvalue solve, O(size^3))",
                            n, m + 1, size, options.max_size)
              : fmt::format("the rightmost roots did not converge (two node counts differ by "
                            "{:.3g}, tolerance {:.3g}) before the matrix size cap {}",
                            out.agreement, options.tolerance, options.max_size);
      out.unstable = -1;
      return out;
    }
    std::vector<Complex> roots = GeneratorEigenvalues(eq, m, tau);
    if (!previous.empty()) {
      std::vector<Complex> probe;
      for (std::size_t k = 0; k < roots.size(); ++k) {
        if (k < static_cast<std::size_t>(options.count) ||
            roots[k].real() >= -options.convergence_margin) {
          probe.push_back(roots[k]);
        }
      }
      out.agreement = Distance(probe, previous);
      if (out.agreement <= options.tolerance) {
        out.nodes = m;
        take(std::move(roots));
        return out;
      }
    }
    previous = std::move(roots);
  }
}

DelayEquation FamilyDelayEquation(const PlatoonParams& params) {
  const FamilyModel model(params);
  const Index size = static_cast<Index>(model.blocks() * model.n());
  std::map<double, Eigen::MatrixXd> terms;
  terms.emplace(0.0, Eigen::MatrixXd::Zero(size, size));
  model.VisitDelayed(
      [&](std::int64_t r, std::int64_t c, double v, double tau) {
        auto it = terms.find(tau);
        if (it == terms.end()) it = terms.emplace(tau, Eigen::MatrixXd::Zero(size, size)).first;
        it->second(r, c) += v;
      },
      [](std::int64_t, int, double, double) {});
  DelayEquation eq;
  for (auto& [tau, a] : terms) eq.terms.push_back({tau, std::move(a)});
  return eq;
}

CollocationRoots FamilyRightmostRoots(const PlatoonParams& params, const CollocationOptions& options) {
  options.Validate();
  params.Validate();
  const std::int64_t n = params.blocks() * params.n;
  const std::int64_t size = n * (params.delayed() ? options.nodes + 1 : 1);
  if (size > options.max_size) {
    CollocationRoots out;
    out.reason = fmt::format(
        "the collocation matrix blocks x N x (M + 1) = {} x {} x {} = {} exceeds its cap {} (a "
        "dense eigenvalue solve, O(size^3))",
        params.blocks(), params.n, params.delayed() ? options.nodes + 1 : 1, size, options.max_size);
    return out;
  }
  return CollocationSpectrum(FamilyDelayEquation(params), options);
}

}  // namespace platoon
