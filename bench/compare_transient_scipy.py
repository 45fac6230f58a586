#!/usr/bin/python3
"""Peer comparison for `platoon transient`: the total absolute error E of the leader step.

platoon: `platoon transient --n N --json` (default integrator: the L-stable order-6 rational
method; exact |e_i| quadrature of the dense output, tail-controlled stop at error_rtol = 1e-6),
and the same with `--integrator dopri5` (the Boost.Odeint reference path), so the gain of the
custom integrator over the library is measured in the same run. Peer: scipy
solve_ivp(method="DOP853") on the sparse system matrix, same rtol = atol = 1e-8, dense sampling
every `--dt` seconds (t_eval, integrated in chunks to bound memory) over the same horizon,
trapezoid rule on |e_i|. Run from the repository root after building:

    /usr/bin/python3 bench/compare_transient_scipy.py [--n 1200] [--dt 0.5]
"""
import argparse
import json
import os
import subprocess
import time

import numpy as np
from scipy.integrate import solve_ivp

from compare_scipy import system_matrix


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1200)
    parser.add_argument("--dt", type=float, default=0.5)
    parser.add_argument("--binary", default=os.path.join("build", "platoon"))
    parser.add_argument("--radau", action="store_true",
                        help="also time scipy's implicit Radau with the sparse Jacobian")
    args = parser.parse_args()
    n = args.n

    def platoon(integrator):
        start = time.perf_counter()
        proc = subprocess.run([args.binary, "transient", "--n", str(n), "--json", "--integrator",
                               integrator], check=True, capture_output=True, text=True)
        return json.loads(proc.stdout)["measured"], time.perf_counter() - start

    measured, pl_wall = platoon("auto")
    pl_e = measured["total_abs_error"]
    horizon = measured["t_final"]
    ref, ref_wall = platoon("dopri5")

    m = n + 1
    mat = system_matrix(n, 2.0, 6.2, 10.0, 0.5, 0.4)
    fun = lambda t, y: mat @ y
    def scipy_peer(method, **options):
        """E by solve_ivp(method) sampled every dt (in chunks to bound memory) + trapezoid."""
        y = np.zeros(3 * m)
        y[m] = 1.0
        start = time.perf_counter()
        total = 0.0
        t0 = 0.0
        chunk = 500.0
        while t0 < horizon:
            t1 = min(horizon, t0 + chunk)
            t_eval = np.append(np.arange(t0, t1, args.dt), t1)
            sol = solve_ivp(fun, (t0, t1), y, method=method, rtol=1e-8, atol=1e-8, t_eval=t_eval,
                            **options)
            e = np.abs(sol.y[0][None, :] - sol.y[1:m, :])
            total += float(np.sum(np.trapz(e, sol.t, axis=1)))
            y = sol.y[:, -1]
            t0 = t1
        return total, time.perf_counter() - start

    total, sp_wall = scipy_peer("DOP853")
    if args.radau:
        radau_total, radau_wall = scipy_peer("Radau", jac=mat.tocsc())
    print(f"work: N = {n}, leader step, horizon {horizon:.1f} s (platoon's tail-controlled stop)")
    print(f"platoon: E = {pl_e:.10g} in {pl_wall:.2f} s ({measured['solver']['integrator']}, "
          f"{measured['solver']['steps']} steps)")
    print(f"platoon --integrator dopri5: E = {ref['total_abs_error']:.10g} in {ref_wall:.2f} s "
          f"({ref['solver']['steps']} steps, stop at {ref['t_final']:.1f} s)")
    print(f"scipy:   E = {total:.10g} in {sp_wall:.2f} s (DOP853, samples every {args.dt} s)")
    if args.radau:
        print(f"scipy Radau (sparse Jacobian): E = {radau_total:.10g} in {radau_wall:.2f} s; "
              f"platoon is {radau_wall / pl_wall:.1f}x faster")
    print(f"relative difference to scipy {abs(pl_e - total) / total:.2e}, to dopri5 "
          f"{abs(pl_e - ref['total_abs_error']) / ref['total_abs_error']:.2e}")
    print(f"speed-up: {sp_wall / pl_wall:.1f}x over scipy; the rational integrator is "
          f"{ref_wall / pl_wall:.1f}x faster than the dopri5 path")


if __name__ == "__main__":
    main()
