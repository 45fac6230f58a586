#pragma once
// Banded (tridiagonal) LU factorizations for the platoon's nearest-neighbour operators, on any
// scalar type (double for the implicit integrator, std::complex<double> for transfer
// functions). Every solve is O(n).
//
// Storage: row i of A is sub[i] x_{i-1} + diag[i] x_i + sup[i] x_{i+1}. For a plain
// tridiagonal matrix sub[0] and sup[n-1] are ignored; for the cyclic (ring) matrix they are
// the corner entries A[0][n-1] and A[n-1][0].

#include <complex>
#include <cstdint>
#include <vector>

namespace platoon::linalg {

template <typename T>
struct TridiagonalRows {
  std::vector<T> sub, diag, sup;
  void Resize(std::int64_t n) {
    sub.assign(static_cast<std::size_t>(n), T(0));
    diag.assign(static_cast<std::size_t>(n), T(0));
    sup.assign(static_cast<std::size_t>(n), T(0));
  }
  std::int64_t size() const { return static_cast<std::int64_t>(diag.size()); }
};

// Thomas' algorithm: LU without pivoting. Backward stable for matrices that are diagonally
// dominant by rows (strictly, or weakly and irreducibly), which is what the integrator's
// solves (alpha I + beta Kx + delta Kv with alpha > 0 and non-negative couplings) and the
// steady errors (Kx, an irreducible M-matrix) are. The forward and back sweeps keep their
// running value in a register: they are latency-bound recurrences on the hottest loop.
template <typename T>
class ThomasLu {
 public:
  // Factors rows 0..n-1 of (sub, diag, sup). Returns false when a pivot is zero or not finite
  // (the matrix is then not of the kind this solver is for).
  bool Factor(const T* sub, const T* diag, const T* sup, std::int64_t n);
  // Solves A x = b in place (x holds b on entry).
  void Solve(T* x) const;
  // The same sweeps with the caller's passes fused into them, so that a row is touched while
  // it is in cache: b_i = rhs(i) is formed during the forward sweep, and back(i, x_i) is
  // called as soon as x_i is final (i descending) for whatever uses the solution. The
  // arithmetic is Solve()'s, so the result is bitwise the same.
  template <class Rhs, class Back>
  [[gnu::always_inline]] inline void SolveFused(T* __restrict x, Rhs&& rhs, Back&& back) const {
    const std::int64_t n = n_;
    if (n == 0) return;
    const T* __restrict lower = lower_.data();
    const T* __restrict inv_pivot = inv_pivot_.data();
    const T* __restrict upper = upper_.data();
    T g = rhs(std::int64_t{0});
    x[0] = g * inv_pivot[0];
    for (std::int64_t i = 1; i < n; ++i) {
      g = rhs(i) - lower[i] * g;
      x[i] = g * inv_pivot[i];
    }
    T y = x[n - 1];
    back(n - 1, y);
    for (std::int64_t i = n - 2; i >= 0; --i) {
      y = x[i] - upper[i] * y;
      x[i] = y;
      back(i, y);
    }
  }
  std::int64_t size() const { return n_; }

 private:
  std::int64_t n_ = 0;
  std::vector<T> lower_, inv_pivot_, upper_;
};

// LU with partial (row) pivoting, the algorithm of LAPACK's ?gttrf / ?gttrs: for any
// nonsingular tridiagonal matrix, e.g. s^3 I + s^2 A + Kx + s Kv on the imaginary axis, which
// need not be diagonally dominant. The row interchanges fill one extra super-diagonal.
template <typename T>
class PivotedTridiagonalLu {
 public:
  // Returns false when the matrix is singular (a zero pivot) or has non-finite entries.
  bool Factor(const T* sub, const T* diag, const T* sup, std::int64_t n);
  void Solve(T* x) const;
  std::int64_t size() const { return n_; }

 private:
  std::int64_t n_ = 0;
  std::vector<T> dl_, d_, du_, du2_;
  std::vector<char> swapped_;  // row i was interchanged with row i+1
};

// The cyclic tridiagonal matrix of the ring (corners sub[0] = A[0][n-1], sup[n-1] = A[n-1][0])
// by the Sherman-Morrison formula (Press et al., Numerical Recipes, 2.7): A = A' + w v^T with
// w = (g, 0, .., 0, A[n-1][0]), v = (1, 0, .., 0, A[0][n-1] / g), g = -diag[0], so that A' is
// tridiagonal and keeps the diagonal dominance of A; then x = y - (v.y)/(1 + v.z) z with
// A' y = b, A' z = w. Two unknowns (a ring of two) are solved directly. `Lu` is ThomasLu or
// PivotedTridiagonalLu.
template <typename T, template <typename> class Lu = ThomasLu>
class CyclicTridiagonalLu {
 public:
  bool Factor(const T* sub, const T* diag, const T* sup, std::int64_t n);
  void Solve(T* x) const;
  std::int64_t size() const { return n_; }

 private:
  std::int64_t n_ = 0;
  Lu<T> base_;
  std::vector<T> correction_;  // A'^{-1} w
  T corner_ = T(0);            // A[0][n-1] / g
  T denominator_ = T(1);       // 1 + v^T A'^{-1} w
  T pair_[4] = {};             // n = 2: the matrix, row major
};

extern template class ThomasLu<double>;
extern template class ThomasLu<std::complex<double>>;
extern template class PivotedTridiagonalLu<double>;
extern template class PivotedTridiagonalLu<std::complex<double>>;
extern template class CyclicTridiagonalLu<double, ThomasLu>;
extern template class CyclicTridiagonalLu<std::complex<double>, ThomasLu>;
extern template class CyclicTridiagonalLu<double, PivotedTridiagonalLu>;
extern template class CyclicTridiagonalLu<std::complex<double>, PivotedTridiagonalLu>;

}  // namespace platoon::linalg
