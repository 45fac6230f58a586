#include "platoon/linalg/tridiagonal.h"

#include <cmath>

namespace platoon::linalg {
namespace {

// |re| + |im| for complex values (LAPACK's CABS1): the pivot choice needs only a comparable
// size, not the modulus.
double Magnitude(double x) { return std::abs(x); }
double Magnitude(const std::complex<double>& x) { return std::abs(x.real()) + std::abs(x.imag()); }

template <typename T>
bool Usable(const T& pivot) {
  const double m = Magnitude(pivot);
  return m != 0.0 && std::isfinite(m);
}

}  // namespace

template <typename T>
bool ThomasLu<T>::Factor(const T* sub, const T* diag, const T* sup, std::int64_t n) {
  n_ = n;
  lower_.resize(static_cast<std::size_t>(n));
  inv_pivot_.resize(static_cast<std::size_t>(n));
  upper_.resize(static_cast<std::size_t>(n));
  if (n == 0) return true;
  T pivot = diag[0];
  if (!Usable(pivot)) return false;
  inv_pivot_[0] = T(1) / pivot;
  upper_[0] = n > 1 ? sup[0] * inv_pivot_[0] : T(0);
  for (std::int64_t i = 1; i < n; ++i) {
    lower_[i] = sub[i] * inv_pivot_[i - 1];
    pivot = diag[i] - lower_[i] * sup[i - 1];
    if (!Usable(pivot)) return false;
    inv_pivot_[i] = T(1) / pivot;
    upper_[i] = i + 1 < n ? sup[i] * inv_pivot_[i] : T(0);
  }
  return true;
}

template <typename T>
void ThomasLu<T>::Solve(T* __restrict x) const {
  const std::int64_t n = n_;
  if (n == 0) return;
  const T* __restrict lower = lower_.data();
  const T* __restrict inv_pivot = inv_pivot_.data();
  const T* __restrict upper = upper_.data();
  T g = x[0];
  x[0] = g * inv_pivot[0];
  for (std::int64_t i = 1; i < n; ++i) {
    g = x[i] - lower[i] * g;
    x[i] = g * inv_pivot[i];
  }
  T y = x[n - 1];
  for (std::int64_t i = n - 2; i >= 0; --i) {
    y = x[i] - upper[i] * y;
    x[i] = y;
  }
}

template <typename T>
bool PivotedTridiagonalLu<T>::Factor(const T* sub, const T* diag, const T* sup, std::int64_t n) {
  n_ = n;
  const auto size = static_cast<std::size_t>(n);
  d_.assign(diag, diag + n);
  dl_.assign(size > 0 ? size - 1 : 0, T(0));  // dl_[i] = A[i+1][i]
  du_.assign(size > 0 ? size - 1 : 0, T(0));  // du_[i] = A[i][i+1]
  du2_.assign(size > 1 ? size - 2 : 0, T(0));
  swapped_.assign(size, 0);
  for (std::int64_t i = 0; i + 1 < n; ++i) {
    dl_[i] = sub[i + 1];
    du_[i] = sup[i];
  }
  for (std::int64_t i = 0; i + 1 < n; ++i) {
    if (Magnitude(d_[i]) >= Magnitude(dl_[i])) {
      if (!Usable(d_[i])) return false;
      const T fact = dl_[i] / d_[i];
      dl_[i] = fact;
      d_[i + 1] -= fact * du_[i];
    } else {
      // Interchange rows i and i+1; the second super-diagonal fills in.
      const T fact = d_[i] / dl_[i];
      d_[i] = dl_[i];
      dl_[i] = fact;
      const T temp = du_[i];
      du_[i] = d_[i + 1];
      d_[i + 1] = temp - fact * d_[i + 1];
      if (i + 2 < n) {
        du2_[i] = du_[i + 1];
        du_[i + 1] = -fact * du_[i + 1];
      }
      swapped_[i] = 1;
    }
  }
  return n == 0 || Usable(d_[n - 1]);
}

template <typename T>
void PivotedTridiagonalLu<T>::Solve(T* x) const {
  const std::int64_t n = n_;
  if (n == 0) return;
  for (std::int64_t i = 0; i + 1 < n; ++i) {
    if (!swapped_[i]) {
      x[i + 1] -= dl_[i] * x[i];
    } else {
      const T temp = x[i];
      x[i] = x[i + 1];
      x[i + 1] = temp - dl_[i] * x[i];
    }
  }
  x[n - 1] /= d_[n - 1];
  if (n > 1) x[n - 2] = (x[n - 2] - du_[n - 2] * x[n - 1]) / d_[n - 2];
  for (std::int64_t i = n - 3; i >= 0; --i) {
    x[i] = (x[i] - du_[i] * x[i + 1] - du2_[i] * x[i + 2]) / d_[i];
  }
}

template <typename T, template <typename> class Lu>
bool CyclicTridiagonalLu<T, Lu>::Factor(const T* sub, const T* diag, const T* sup,
                                        std::int64_t n) {
  n_ = n;
  if (n == 1) return base_.Factor(sub, diag, sup, 1);
  if (n == 2) {  // each member is the other's left and right neighbour
    pair_[0] = diag[0];
    pair_[1] = sub[0] + sup[0];
    pair_[2] = sub[1] + sup[1];
    pair_[3] = diag[1];
    return Usable(pair_[0] * pair_[3] - pair_[1] * pair_[2]);
  }
  const T top_corner = sub[0];         // A[0][n-1]
  const T bottom_corner = sup[n - 1];  // A[n-1][0]
  const T g = -diag[0];
  if (!Usable(g)) return false;
  std::vector<T> modified(diag, diag + n);
  modified[0] = diag[0] - g;
  modified[n - 1] = diag[n - 1] - bottom_corner * top_corner / g;
  if (!base_.Factor(sub, modified.data(), sup, n)) return false;
  correction_.assign(static_cast<std::size_t>(n), T(0));
  correction_[0] = g;
  correction_[n - 1] = bottom_corner;
  base_.Solve(correction_.data());
  corner_ = top_corner / g;
  denominator_ = T(1) + correction_[0] + corner_ * correction_[n - 1];
  return Usable(denominator_);
}

template <typename T, template <typename> class Lu>
void CyclicTridiagonalLu<T, Lu>::Solve(T* __restrict x) const {
  const std::int64_t n = n_;
  if (n <= 1) {
    base_.Solve(x);
    return;
  }
  if (n == 2) {
    const T det = pair_[0] * pair_[3] - pair_[1] * pair_[2];
    const T x0 = x[0], x1 = x[1];
    x[0] = (pair_[3] * x0 - pair_[1] * x1) / det;
    x[1] = (pair_[0] * x1 - pair_[2] * x0) / det;
    return;
  }
  base_.Solve(x);
  const T factor = (x[0] + corner_ * x[n - 1]) / denominator_;
  const T* __restrict z = correction_.data();
  for (std::int64_t i = 0; i < n; ++i) x[i] -= factor * z[i];
}

template class ThomasLu<double>;
template class ThomasLu<std::complex<double>>;
template class PivotedTridiagonalLu<double>;
template class PivotedTridiagonalLu<std::complex<double>>;
template class CyclicTridiagonalLu<double, ThomasLu>;
template class CyclicTridiagonalLu<std::complex<double>, ThomasLu>;
template class CyclicTridiagonalLu<double, PivotedTridiagonalLu>;
template class CyclicTridiagonalLu<std::complex<double>, PivotedTridiagonalLu>;

}  // namespace platoon::linalg
