#!/usr/bin/python3
"""Peer comparison for `platoon transient`: the total absolute error E of the leader step.

platoon: `platoon transient --n N --json` (dopri5, exact |e_i| quadrature of the dense output,
tail-controlled stop at error_rtol = 1e-6). Peer: scipy solve_ivp(method="DOP853") on the sparse
system matrix, same rtol = atol = 1e-8, dense sampling every `--dt` seconds (t_eval, integrated
in chunks to bound memory) over the same horizon, trapezoid rule on |e_i|. Run from the
repository root after building:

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
    args = parser.parse_args()
    n = args.n

    start = time.perf_counter()
    proc = subprocess.run([args.binary, "transient", "--n", str(n), "--json"], check=True,
                          capture_output=True, text=True)
    pl_wall = time.perf_counter() - start
    report = json.loads(proc.stdout)
    pl_e = report["measured"]["total_abs_error"]
    horizon = report["measured"]["t_final"]

    m = n + 1
    mat = system_matrix(n, 2.0, 6.2, 10.0, 0.5, 0.4)
    y = np.zeros(3 * m)
    y[m] = 1.0
    fun = lambda t, y: mat @ y
    start = time.perf_counter()
    total = 0.0
    t0 = 0.0
    chunk = 500.0
    while t0 < horizon:
        t1 = min(horizon, t0 + chunk)
        t_eval = np.append(np.arange(t0, t1, args.dt), t1)
        sol = solve_ivp(fun, (t0, t1), y, method="DOP853", rtol=1e-8, atol=1e-8, t_eval=t_eval)
        e = np.abs(sol.y[0][None, :] - sol.y[1:m, :])
        total += float(np.sum(np.trapz(e, sol.t, axis=1)))
        y = sol.y[:, -1]
        t0 = t1
    sp_wall = time.perf_counter() - start
    print(f"work: N = {n}, leader step, horizon {horizon:.1f} s (platoon's tail-controlled stop)")
    print(f"platoon: E = {pl_e:.10g} in {pl_wall:.2f} s")
    print(f"scipy:   E = {total:.10g} in {sp_wall:.2f} s (DOP853, samples every {args.dt} s)")
    print(f"relative difference {abs(pl_e - total) / total:.2e}; speed-up {sp_wall / pl_wall:.1f}x")


if __name__ == "__main__":
    main()
