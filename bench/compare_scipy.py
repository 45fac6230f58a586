#!/usr/bin/python3
"""End-to-end peer comparison: `platoon simulate` against scipy's solve_ivp on the same work.

Work: the paper's optimized path platoon (a = 2, gx = 6.2, gv = 10, rho_x = 0.5, rho_v = 0.4),
leader step, N = 1200, t in [0, 20000], rtol = atol = 1e-8, spacing errors of five vehicles
sampled every second. The peer is solve_ivp(method="DOP853") with the system matrix as a
scipy.sparse CSR matrix. platoon runs with its default integrator (auto: the rational method
here) and with --integrator dopri5 (the Boost.Odeint reference path). Accuracy is the largest
deviation of the sampled spacing errors from a refined run (platoon --integrator dopri5 at
rtol = atol = 1e-12). Run from the repository root after building:

    /usr/bin/python3 bench/compare_scipy.py [--n 1200] [--t-end 20000] [--json]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.integrate import solve_ivp


def system_matrix(n, a, gx, gv, rho_x, rho_v):
    """Sparse M of eq. overallSystemPath on (z, z', z''), blocks of n + 1."""
    m = n + 1

    def laplacian(rho):
        rows, cols, vals = [], [], []
        for i in range(1, m):
            last = i == m - 1
            rows += [i, i]
            cols += [i - 1, i]
            vals += [-1.0 if last else -(1.0 - rho), 1.0]
            if not last:
                rows.append(i)
                cols.append(i + 1)
                vals.append(-rho)
        return sp.csr_matrix((vals, (rows, cols)), shape=(m, m))

    eye = sp.identity(m, format="csr")
    zero = sp.csr_matrix((m, m))
    return sp.bmat([[zero, eye, zero], [zero, zero, eye],
                    [-gx * laplacian(rho_x), -gv * laplacian(rho_v), -a * eye]], format="csr")


def run_platoon(binary, args, n, t_end, tol, vehicles, out):
    cmd = [binary, "simulate", "--n", str(n), "--t-end", str(t_end), "--dt", "1",
           "--rtol", str(tol), "--atol", str(tol), "--vehicles", ",".join(map(str, vehicles)),
           "--out", out, "--json"] + args
    start = time.perf_counter()
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - start
    summary = json.loads(proc.stdout)
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    return wall, summary, data[:, 1:]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1200)
    parser.add_argument("--t-end", type=float, default=20000.0)
    parser.add_argument("--tol", type=float, default=1e-8)
    parser.add_argument("--platoon-tol", type=float, default=None,
                        help="tolerance of the default platoon run (default: --tol); e.g. 1e-11 "
                             "to compare at matched accuracy")
    parser.add_argument("--binary", default=os.path.join("build", "platoon"))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    n, t_end, tol = args.n, args.t_end, args.tol
    pl_tol = tol if args.platoon_tol is None else args.platoon_tol
    vehicles = sorted({1, n // 4, n // 2, 3 * n // 4, n})

    with tempfile.TemporaryDirectory() as tmp:
        ref_wall, _, ref = run_platoon(args.binary, ["--integrator", "dopri5"], n, t_end, 1e-12,
                                       vehicles, os.path.join(tmp, "ref.csv"))
        pl_wall, pl_summary, pl = run_platoon(args.binary, [], n, t_end, pl_tol, vehicles,
                                              os.path.join(tmp, "run.csv"))
        d5_wall, d5_summary, d5 = run_platoon(args.binary, ["--integrator", "dopri5"], n, t_end,
                                              tol, vehicles, os.path.join(tmp, "dopri5.csv"))

    m = n + 1
    mat = system_matrix(n, 2.0, 6.2, 10.0, 0.5, 0.4)
    y0 = np.zeros(3 * m)
    y0[m] = 1.0  # leader velocity (eq. initCond)
    t_eval = np.arange(0.0, t_end + 0.5, 1.0)
    start = time.perf_counter()
    sol = solve_ivp(lambda t, y: mat @ y, (0.0, t_end), y0, method="DOP853", rtol=tol, atol=tol,
                    t_eval=t_eval)
    sp_wall = time.perf_counter() - start
    if not sol.success:
        sys.exit(f"solve_ivp failed: {sol.message}")
    sp_e = (sol.y[0][None, :] - sol.y[vehicles, :]).T

    pl_err = float(np.max(np.abs(pl - ref)))
    d5_err = float(np.max(np.abs(d5 - ref)))
    sp_err = float(np.max(np.abs(sp_e - ref)))
    result = {
        "n": n, "t_end": t_end, "tol": tol, "vehicles": vehicles,
        "platoon": {"wall_seconds": pl_wall, "solver_seconds": pl_summary["solver"]["wall_seconds"],
                    "steps": pl_summary["solver"]["steps"], "max_error": pl_err,
                    "integrator": pl_summary["solver"]["integrator"], "tol": pl_tol},
        "platoon_dopri5": {"wall_seconds": d5_wall, "steps": d5_summary["solver"]["steps"],
                           "max_error": d5_err, "integrator": "dopri5 (Boost.Odeint)"},
        "scipy": {"wall_seconds": sp_wall, "steps_rhs_evaluations": int(sol.nfev),
                  "max_error": sp_err, "method": f"solve_ivp DOP853, scipy {scipy.__version__}"},
        "reference": {"rtol": 1e-12, "wall_seconds": ref_wall},
        "speedup": sp_wall / pl_wall,
        "speedup_dopri5": sp_wall / d5_wall,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"work: N = {n}, t in [0, {t_end:g}], rtol = atol = {tol:g}, "
          "errors vs platoon dopri5 at 1e-12")
    print(f"{'':16s} {'wall [s]':>10s} {'max |e - e_ref| [m]':>22s}")
    print(f"{'platoon':16s} {pl_wall:10.3f} {pl_err:22.3e}   ({pl_summary['solver']['integrator']}, "
          f"tol {pl_tol:g}, {pl_summary['solver']['steps']} steps)")
    print(f"{'platoon dopri5':16s} {d5_wall:10.3f} {d5_err:22.3e}   "
          f"({d5_summary['solver']['steps']} steps)")
    print(f"{'scipy':16s} {sp_wall:10.3f} {sp_err:22.3e}   ({sol.nfev} RHS evaluations)")
    print(f"speed-up over scipy: platoon {sp_wall / pl_wall:.1f}x, platoon dopri5 "
          f"{sp_wall / d5_wall:.1f}x")


if __name__ == "__main__":
    main()
