#include "platoon/analysis/family_transfer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "platoon/linalg/banded_lu.h"

namespace platoon {

using Complex = std::complex<double>;

FamilyTransfer::FamilyTransfer(const PlatoonParams& params) : model_(params) {
  model_.CacheRows();
  // A delay equation has infinitely many roots: no bound on all of them.
  if (!model_.delayed()) pole_bound_ = BalancedNorm();
}

// ||D^-1 A D||_inf for the diagonal D of Osborne's balancing (as LAPACK's gebal, on the sparse
// entries; the leader's inputs are not states): every pole lies within it, and balancing the
// states' very different scales (z, z', z'', U) makes it a bound close to the spectral radius.
double FamilyTransfer::BalancedNorm() const {
  struct Entry {
    std::size_t r, c;
    double v;
  };
  std::vector<Entry> entries;
  model_.VisitLinear(
      [&](std::int64_t r, std::int64_t c, double v) {
        if (v != 0.0) entries.push_back({static_cast<std::size_t>(r), static_cast<std::size_t>(c), std::abs(v)});
      },
      [](std::int64_t, int, double) {});
  const auto size = static_cast<std::size_t>(model_.blocks() * model_.n());
  std::vector<double> d(size, 1.0), row(size), col(size);
  for (int sweep = 0; sweep < 20; ++sweep) {
    std::fill(row.begin(), row.end(), 0.0);
    std::fill(col.begin(), col.end(), 0.0);
    for (const Entry& e : entries) {
      if (e.r == e.c) continue;
      const double scaled = e.v * d[e.c] / d[e.r];
      row[e.r] += scaled;
      col[e.c] += scaled;
    }
    bool changed = false;
    for (std::size_t i = 0; i < size; ++i) {
      if (row[i] == 0.0 || col[i] == 0.0) continue;
      // Scaling state i by f multiplies its column sum by f and divides its row sum by f.
      const double f = std::sqrt(row[i] / col[i]);
      if (f < 0.95 || f > 1.05) {
        d[i] *= f;
        changed = true;
      }
    }
    if (!changed) break;
  }
  std::fill(row.begin(), row.end(), 0.0);
  for (const Entry& e : entries) row[e.r] += e.v * d[e.c] / d[e.r];
  return *std::max_element(row.begin(), row.end());
}

namespace {

// e^{-s tau} for the rows' delays, remembering the last few: a row has at most three distinct
// delays (its own term's, the other vehicles' and the feedforward's, model/family.h), and with
// uniform delays every row has the same ones, so a platoon takes O(1) exponentials a frequency
// (O(1) a vehicle with per-vehicle delays). Entries are replaced round robin.
struct DelayFactors {
  Complex s;
  static constexpr int kSlots = 4;
  std::array<double, kSlots> tau{};
  std::array<Complex, kSlots> factor{};
  int used = 0, next = 0;
  Complex operator()(double t) {
    if (t == 0.0) return 1.0;
    for (int k = 0; k < used; ++k) {
      if (tau[static_cast<std::size_t>(k)] == t) return factor[static_cast<std::size_t>(k)];
    }
    const auto slot = static_cast<std::size_t>(next);
    tau[slot] = t;
    // On the axis (s = j w, every frequency sweep) e^{-j w t} is one sincos, without the
    // exponential of the real part that std::exp(complex) also takes.
    factor[slot] = s.real() == 0.0 ? Complex(std::cos(s.imag() * t), -std::sin(s.imag() * t))
                                   : std::exp(-s * t);
    used = std::max(used, next + 1);
    next = (next + 1) % kSlots;
    return factor[slot];
  }
};

}  // namespace

template <class System>
void FamilyTransfer::Assemble(Complex s, System& a) const {
  const std::int64_t n = model_.n();
  const bool delayed = model_.delayed();
  DelayFactors factors{s};
  for (std::int64_t i = 1; i <= n; ++i) {
    const FamilyRow& r = model_.rows()[static_cast<std::size_t>(i - 1)];
    const std::int64_t row = i - 1;
    a.at(row, row) += model_.Own(s, i);
    for (int t = 0; t < r.count; ++t) {
      const StencilTerm& k = r.terms[static_cast<std::size_t>(t)];
      Complex c = k.z + s * (k.v + s * k.a);
      // Delay-free rows are left as they were, bitwise.
      if (delayed) c *= factors(FamilyModel::LaplaceTermDelay(r, i, k));
      if (k.j == 0) {
        a.rhs(row) += c;  // Z_0 = 1
      } else {
        a.at(row, k.j - 1) -= c;
      }
    }
    if (model_.feedforward()) {
      const double previous = i == 1 ? 0.0 : model_.rows()[static_cast<std::size_t>(i - 2)].actuation;
      const Complex late =
          delayed ? factors(FamilyModel::LaplaceFeedDelay(r, previous)) : Complex(1.0);
      if (i == 1) {
        a.rhs(row) += late * model_.Feed(s, 0);
      } else {
        a.at(row, row - 1) -= late * model_.Feed(s, i - 1);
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

std::optional<FamilyTransfer::Determinant> FamilyTransfer::DeterminantAt(Complex s) const {
  const std::int64_t n = model_.n();
  BandedSystem<Complex> a(n, model_.params().look_ahead, 1);
  Assemble(s, a);
  if (!a.Factor()) return std::nullopt;
  // The pivots' product as m 2^e. A factor whose larger part leaves [2^-400, 2^400] (the
  // running product, or a pivot) is first rescaled by a power of 2 (exact), so the product of
  // two factors neither overflows nor leaves the normal range: one arg and one log at the end
  // instead of one per pivot, and a frexp only where the magnitudes call for it.
  Complex m = a.swaps() % 2 == 0 ? 1.0 : -1.0;
  long e = 0;
  const auto normal = [&e](Complex z) {
    const double big = std::max(std::abs(z.real()), std::abs(z.imag()));
    if (big <= 0x1p400 && big >= 0x1p-400) return z;
    int ex = 0;
    std::frexp(big, &ex);
    e += ex;
    return Complex(std::ldexp(z.real(), -ex), std::ldexp(z.imag(), -ex));
  };
  for (std::int64_t k = 0; k < n; ++k) m = normal(m * normal(a.at(k, k)));
  Determinant d;
  d.arg = std::arg(m);
  d.log_abs = std::log(std::abs(m)) + static_cast<double>(e) * std::numbers::ln2;
  return d;
}

bool FamilyTransfer::UnpivotedRatios(Complex s, std::vector<Complex>& out) const {
  const std::int64_t n = model_.n();
  BandedSystem<Complex> a(n, model_.params().look_ahead, 1);
  Assemble(s, a);
  if (!a.Factor(false)) return false;
  out.resize(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) {
    const Complex d = model_.Own(s, k + 1);
    if (d == 0.0) return false;
    out[static_cast<std::size_t>(k)] = a.at(k, k) / d;
  }
  return true;
}

}  // namespace platoon
