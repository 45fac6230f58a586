#include "platoon/analysis/family_transfer.h"

#include <algorithm>
#include <cmath>

#include "platoon/linalg/banded_lu.h"

namespace platoon {

using Complex = std::complex<double>;

FamilyTransfer::FamilyTransfer(const PlatoonParams& params) : model_(params) {
  rows_.reserve(static_cast<std::size_t>(params.n));
  for (std::int64_t i = 1; i <= params.n; ++i) rows_.push_back(model_.Row(i));
  // ||A||_inf over the followers' rows (the leader's inputs are not states).
  std::vector<double> sums(static_cast<std::size_t>(model_.blocks() * params.n), 0.0);
  model_.VisitLinear(
      [&](std::int64_t r, std::int64_t, double v) { sums[static_cast<std::size_t>(r)] += std::abs(v); },
      [](std::int64_t, int, double) {});
  pole_bound_ = *std::max_element(sums.begin(), sums.end());
}

template <class System>
void FamilyTransfer::Assemble(Complex s, System& a) const {
  const std::int64_t n = model_.n();
  for (std::int64_t i = 1; i <= n; ++i) {
    const FamilyRow& r = rows_[static_cast<std::size_t>(i - 1)];
    const std::int64_t row = i - 1;
    a.at(row, row) += model_.Own(s, i);
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& k = r.terms[static_cast<std::size_t>(t)];
      const Complex c = k.z + s * (k.v + s * k.a);
      if (k.j == 0) {
        a.rhs(row) += c;  // Z_0 = 1
      } else {
        a.at(row, k.j - 1) -= c;
      }
    }
    if (model_.feedforward()) {
      if (i == 1) {
        a.rhs(row) += model_.Feed(s, 0);
      } else {
        a.at(row, row - 1) -= model_.Feed(s, i - 1);
      }
    }
  }
}

bool FamilyTransfer::EvaluateAll(Complex s, std::vector<Complex>& out) const {
  const std::int64_t n = model_.n();
  BandedSystem<Complex> a(n, model_.params().look_ahead, 1);
  Assemble(s, a);
  if (!a.Solve()) return false;
  out.resize(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = a.rhs(i);
  return true;
}

std::optional<double> FamilyTransfer::ArgDeterminant(Complex s) const {
  const std::int64_t n = model_.n();
  BandedSystem<Complex> a(n, model_.params().look_ahead, 1);
  Assemble(s, a);
  if (!a.Factor()) return std::nullopt;
  // The sum of the pivots' arguments, reduced to (-pi, pi] as it goes (no overflow of a product).
  double arg = a.swaps() % 2 == 0 ? 0.0 : M_PI;
  for (std::int64_t k = 0; k < n; ++k) arg = std::remainder(arg + std::arg(a.at(k, k)), 2.0 * M_PI);
  return arg;
}

}  // namespace platoon
