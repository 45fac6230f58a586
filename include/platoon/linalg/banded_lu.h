#pragma once
// Gaussian elimination with partial pivoting on a band matrix (LAPACK's gbsv scheme): kl
// sub-diagonals and ku super-diagonals, the pivoting's fill kept in kl more super-diagonals.
// Cost O(n kl (kl + ku)); the model family's rows (model/family.h) have kl = look-ahead, ku = 1.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <vector>

namespace platoon {

template <typename T>
class BandedSystem {
 public:
  BandedSystem(std::int64_t n, int kl, int ku)
      : n_(n), kl_(kl), ku_(ku), width_(2 * kl + ku + 1),
        band_(static_cast<std::size_t>(n * width_), T(0)), rhs_(static_cast<std::size_t>(n), T(0)) {}

  std::int64_t size() const { return n_; }
  // Entry (i, j), |j - i| within the band (j - i in [-kl, ku]).
  T& at(std::int64_t i, std::int64_t j) { return band_[Index(i, j)]; }
  T& rhs(std::int64_t i) { return rhs_[static_cast<std::size_t>(i)]; }
  void Clear() {
    std::fill(band_.begin(), band_.end(), T(0));
    std::fill(rhs_.begin(), rhs_.end(), T(0));
  }

  // Solves in place: afterwards rhs(i) holds x_i. False on a zero pivot (singular matrix) or a
  // non-finite result.
  bool Solve() {
    if (!Factor()) return false;
    for (std::int64_t k = n_ - 1; k >= 0; --k) {
      T sum = rhs(k);
      const std::int64_t last_col = std::min<std::int64_t>(n_ - 1, k + ku_ + kl_);
      for (std::int64_t j = k + 1; j <= last_col; ++j) sum -= at(k, j) * rhs(j);
      rhs(k) = sum / at(k, k);
      using std::abs;
      if (!std::isfinite(abs(rhs(k)))) return false;
    }
    return true;
  }

  // The elimination alone (rhs carried along): afterwards the diagonal holds the pivots, whose
  // product times (-1)^swaps() is the determinant. False on a zero pivot. Without `pivoting`
  // no rows are exchanged (the pivots of A = LU, used where A is diagonally dominant).
  bool Factor(bool pivoting = true) {
    using std::abs;
    swaps_ = 0;
    for (std::int64_t k = 0; k < n_; ++k) {
      const std::int64_t last_row = std::min<std::int64_t>(n_ - 1, k + kl_);
      std::int64_t p = k;
      for (std::int64_t i = k + 1; i <= last_row && pivoting; ++i) {
        if (Larger(at(i, k), at(p, k))) p = i;
      }
      const std::int64_t last_col = std::min<std::int64_t>(n_ - 1, k + ku_ + kl_);
      if (p != k) {
        for (std::int64_t j = k; j <= last_col; ++j) std::swap(at(k, j), at(p, j));
        std::swap(rhs(k), rhs(p));
        ++swaps_;
      }
      const T pivot = at(k, k);
      if (pivot == T(0)) return false;
      const T inverse = Inverse(pivot);
      for (std::int64_t i = k + 1; i <= last_row; ++i) {
        const T l = at(i, k) * inverse;
        if (l == T(0)) continue;
        at(i, k) = T(0);
        for (std::int64_t j = k + 1; j <= last_col; ++j) at(i, j) -= l * at(k, j);
        rhs(i) -= l * rhs(k);
      }
    }
    return true;
  }
  std::int64_t swaps() const { return swaps_; }

 private:
  // |a| > |b|. For complex entries by the squared moduli (no hypot, the pivot search's cost in a
  // frequency sweep), by the moduli where a square overflows.
  static bool Larger(const T& a, const T& b) {
    using std::abs;
    if constexpr (requires { std::norm(a); }) {
      const double na = std::norm(a), nb = std::norm(b);
      if (std::isfinite(na) && std::isfinite(nb)) return na > nb;
    }
    return abs(a) > abs(b);
  }
  // 1 / p. For complex p as conj(p) / |p|^2, one real division (the library's complex division
  // scales every operand, a quarter of a frequency sweep's time), where |p|^2 is normal.
  static T Inverse(const T& p) {
    if constexpr (requires { std::conj(p).real(); }) {
      const double q = std::norm(p);
      if (std::isnormal(q)) return std::conj(p) / q;
    }
    return T(1) / p;
  }
  std::size_t Index(std::int64_t i, std::int64_t j) const {
    return static_cast<std::size_t>(i * width_ + (j - i + kl_));
  }
  std::int64_t n_;
  int kl_, ku_, width_;
  std::vector<T> band_, rhs_;
  std::int64_t swaps_ = 0;
};

}  // namespace platoon
