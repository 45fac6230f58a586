#pragma once
// The symbol of the platoon's stencil: the characteristic roots of one vehicle's coupling rows
// for a wave e^{i phi k} along the platoon. On the ring they are the exact eigenvalues, mode by
// mode (Section 4); on a long path they are the limit of its pseudospectra (Reichel and
// Trefethen, Linear Algebra Appl. 1992), so a root with Re > 0 means that perturbations can
// grow along the path even where its eigenvalues are stable.

#include <array>
#include <complex>

namespace platoon {

// Eigenvalue of the circulant Laplacian (eq. lxc) for wave number phi, scaled by `gain`:
//   gain [1 - cos phi + i (1 - 2 rho) sin phi]   (eqs. characteristic3, lxTaylorSer).
// 1 - cos phi is evaluated as 2 sin^2(phi / 2), which keeps full relative accuracy for small
// phi, where the slow (signal-carrying) modes live.
std::complex<double> LaplacianEigenvalue(double gain, double rho, double phi);

// The three roots nu of nu^3 + a nu^2 + lv nu + lx = 0 (eq. chareqNoPlug), with
// lv = gv lambda_v(phi) and lx = gx lambda_x(phi).
//
// Cardano's formula in complex arithmetic (cube-root branch chosen so that no cancellation
// occurs) gives the root of largest modulus, which is well conditioned; the other two come
// from the deflated quadratic with the stable quadratic formula, and every root is then
// polished by Newton's method on the original cubic. This keeps full relative accuracy when
// two roots are O(phi) and one is near -a (small phi), where plain Cardano loses about half
// the digits of the small roots.
//
// Sorted by real part, descending, ties by imaginary part, descending.
std::array<std::complex<double>, 3> CubicRoots(double a, std::complex<double> lv,
                                               std::complex<double> lx);

// The two roots of nu^2 + lv nu + lx = 0 (order 2: M = [[0, I], [-gx Lx, -gv Lv]]), from the
// stable quadratic formula, polished, in CubicRoots's order; NaN in the third entry.
std::array<std::complex<double>, 3> QuadraticRoots(std::complex<double> lv,
                                                   std::complex<double> lx);

// One vehicle's coefficients in its symbol.
struct SymbolVehicle {
  double friction = 0.0, gx = 0.0, gv = 0.0, rho_x = 0.5, rho_v = 0.5;
  double leader_coupling = 0.0;  // W: adds W gx and W gv to the Laplacians' eigenvalues
};

// The largest real part of the characteristic roots at wave number phi: of eq. chareqNoPlug
// (order 3) or the quadratic (order 2) with lambda(phi) + W.
double SymbolMaxReal(const SymbolVehicle& vehicle, int order, double phi);

}  // namespace platoon
