#!/usr/bin/python3
"""Peer comparison for `platoon frequency`: the H-infinity norm of the leader-to-last-vehicle
transfer function of the paper's path platoon.

Work: a = 2, gx = 6.2, gv = 10, rho_x = 0.5, rho_v = 0.4 (--rho-x, --rho-v to change),
G_N(s) = Z_N / Z_0 from (s^3 + a s^2) Z_i + gx (Lx Z)_i + s gv (Lv Z)_i = 0 with the leader's
Z_0 = 1 entering row 1, sup over omega >= 0 of |G_N(j omega)|.

platoon: `platoon frequency --n N --omega LO:HI:2000 --json` (stability by the argument
principle, then the log grid, omega = 0, omega -> inf, and Brent refinement of every local
maximum and around every near-axis pole). Peer: scipy.linalg.solve_banded (LAPACK ?gtsv for a
tridiagonal band, in place, no finiteness check) per frequency on the same 2000-point log grid, then every local maximum of
the sampled |G_N| refined with scipy.optimize.minimize_scalar(method="bounded", Brent's method)
on |G_N|^-2 (platoon's objective, quadratic next to a lightly damped pole) inside its two grid
intervals to xatol = 1e-11 omega (platoon's tolerance), skipping the "maxima" of the rounding
noise where |G_N| has underflowed below 1e-200 (platoon works with ln |G| and sees none there);
the peer decides no stability. The two norms must agree
to 1e-6. Then platoon alone at N = 10^5 (--big). Run from the repository root after building:

    /usr/bin/python3 bench/compare_hinf_scipy.py [--n 20000] [--big 100000] [--binary build/platoon]
"""
import argparse
import json
import os
import subprocess
import time

import numpy as np
import scipy
import scipy.linalg as sl
from scipy.optimize import minimize_scalar


def peer_magnitude(n, a, gx, gv, rho_x, rho_v):
    """|G_N(j omega)| by one banded solve of P(j omega) Z = -P_{1,0} Z_0 e_1."""
    ab = np.empty((3, n), complex)
    rhs = np.zeros(n, complex)

    def mag(omega):
        s = 1j * omega
        left = gx * (1 - rho_x) + s * gv * (1 - rho_v)
        right = gx * rho_x + s * gv * rho_v
        ab[0, 0] = 0.0
        ab[0, 1:] = -right                      # super-diagonal (rows 1..N-1)
        ab[1, :] = s ** 3 + a * s ** 2 + gx + s * gv
        ab[2, :-1] = -left                      # sub-diagonal (rows 2..N)
        ab[2, -2] = -(gx + s * gv)              # row N: regular boundary condition
        ab[2, -1] = 0.0
        rhs[:] = 0.0
        rhs[0] = left                           # the leader's Z_0 = 1 in row 1
        z = sl.solve_banded((1, 1), ab, rhs, overwrite_ab=True, overwrite_b=True,
                            check_finite=False)
        return abs(z[-1])

    return mag


def peer_hinf(mag, grid):
    start = time.perf_counter()
    g = np.array([mag(w) for w in grid])
    evaluations = len(grid)
    best, at = 1.0, 0.0  # |G_N(0)| = 1; |G_N(inf)| = 0
    j = int(np.argmax(g))
    if g[j] > best:
        best, at = g[j], grid[j]
    for j in range(len(grid)):
        left = g[j - 1] if j > 0 else -np.inf
        right = g[j + 1] if j + 1 < len(grid) else -np.inf
        if not (g[j] >= left and g[j] >= right) or g[j] - min(left, right) < 1e-12 * g[j]:
            continue
        if g[j] < 1e-200:
            continue  # |G_N| has underflowed (high frequencies): rounding noise, not peaks
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
        ref = g[j]
        res = minimize_scalar(lambda w: (ref / mag(w)) ** 2, bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-11 * grid[j], "maxiter": 200})
        evaluations += res.nfev
        value = ref / np.sqrt(res.fun)
        if value > best:
            best, at = value, res.x
    return best, at, evaluations, time.perf_counter() - start


def run_platoon(binary, n, omega, rho_x, rho_v):
    cmd = [binary, "frequency", "--n", str(n), "--rho-x", str(rho_x), "--rho-v", str(rho_v),
           "--json"] + (["--omega", omega] if omega else [])
    start = time.perf_counter()
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(proc.stdout), time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20000)
    parser.add_argument("--big", type=int, default=100000)
    parser.add_argument("--points", type=int, default=2000)
    parser.add_argument("--rho-x", type=float, default=0.5)
    parser.add_argument("--rho-v", type=float, default=0.4)
    parser.add_argument("--binary", default=os.path.join("build", "platoon"))
    parser.add_argument("--repeat", type=int, default=3, help="platoon runs; the fastest counts")
    args = parser.parse_args()
    a, gx, gv = 2.0, 6.2, 10.0
    n = args.n

    lo, hi = 1e-6, 31.0
    omega = f"{lo}:{hi}:{args.points}"
    grid = np.exp(np.linspace(np.log(lo), np.log(hi), args.points))
    grid[0], grid[-1] = lo, hi

    runs = [run_platoon(args.binary, n, omega, args.rho_x, args.rho_v) for _ in range(args.repeat)]
    result, pl_wall = min(runs, key=lambda r: r[1])
    pl_norm = result["hinf_norm"]
    sp_norm, sp_at, sp_evals, sp_wall = peer_hinf(
        peer_magnitude(n, a, gx, gv, args.rho_x, args.rho_v), grid)
    rel = abs(pl_norm - sp_norm) / sp_norm
    print(f"work: N = {n}, rho = ({args.rho_x}, {args.rho_v}), ||G_N||_inf on the {args.points}-"
          f"point log grid [{lo}, {hi}] rad/s plus refinement")
    print(f"platoon: {pl_norm:.12g} at omega = {result['peak_frequency']:.9g} in {pl_wall:.3f} s "
          f"(process wall time, best of {args.repeat}; stability: {result['stability_method']})")
    print(f"scipy:   {sp_norm:.12g} at omega = {sp_at:.9g} in {sp_wall:.2f} s "
          f"({sp_evals} solve_banded calls, scipy {scipy.__version__})")
    print(f"agreement: relative difference {rel:.2e} ({'OK' if rel <= 1e-6 else 'FAIL'}: 1e-6)")
    print(f"speed: platoon is {sp_wall / pl_wall:.1f}x faster (goal 30x); per evaluation scipy "
          f"{sp_wall / sp_evals * 1e3:.2f} ms")
    if args.big:
        big_runs = [run_platoon(args.binary, args.big, "", args.rho_x, args.rho_v)
                    for _ in range(args.repeat)]
        big, big_wall = min(big_runs, key=lambda r: r[1])
        print(f"platoon N = {args.big} (automatic grid, {big['points']} points): "
              f"{big['hinf_norm']:.12g} at omega = {big['peak_frequency']:.9g} in "
              f"{big_wall:.3f} s")


if __name__ == "__main__":
    main()
