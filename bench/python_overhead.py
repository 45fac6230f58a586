#!/usr/bin/env python3
"""What calling through Python adds to the library: platoon.transient at N = 1200 and
platoon.simulate at N = 1200 over t in [0, 5000] (dt = 1, all vehicles, e) against the same
library calls timed from C++ (platoon_bench_python_overhead, built with the benchmarks).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--build build] [--repeats 15]

Rounds alternate C++ and Python so that both see the same machine load; each side is timed
warm (the C++ program's second call in its process). The figures are the fastest run of each
side (the least disturbed) and, for reference, the medians, by the wall clock and by the CPU
time of the calling thread (which the library runs in; less sensitive to other load).

Then the Result wrapper alone (platoon.X against platoon._core.X, which returns the plain dict)
and Result.to_pandas() / to_xarray() of the simulate result (5001 samples x 1201 vehicles).
"""

import argparse
import os
import statistics
import subprocess
import sys
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="the build directory")
    parser.add_argument("--repeats", type=int, default=15, help="rounds per case")
    parser.add_argument("--n", type=int, default=1200)
    parser.add_argument("--t-end", type=float, default=5000.0)
    args = parser.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    import platoon

    binary = os.path.join(args.build, "bench", "platoon_bench_python_overhead")
    cases = {
        "transient": ([str(args.n)], lambda: platoon.transient(n=args.n)),
        "simulate": ([str(args.n), repr(args.t_end)],
                     lambda: platoon.simulate(n=args.n, t_end=args.t_end)),
    }
    print(f"platoon {os.path.abspath(binary)} vs {platoon.__file__}")
    for name, (cpp_args, python_call) in cases.items():
        python_call()  # warm up: imports, first-touch of the allocator
        times = {"C++ wall": [], "C++ cpu": [], "Python wall": [], "Python cpu": []}
        for _ in range(args.repeats):
            # Two calls per process: the second is timed, warm like the Python process.
            out = subprocess.run([binary, name, *cpp_args, "2"], check=True, capture_output=True,
                                 text=True).stdout
            wall, cpu = map(float, out.splitlines()[1].split())
            times["C++ wall"].append(wall)
            times["C++ cpu"].append(cpu)
            cpu_start, start = time.thread_time(), time.perf_counter()
            result = python_call()
            times["Python wall"].append(time.perf_counter() - start)
            times["Python cpu"].append(time.thread_time() - cpu_start)
            del result
        for clock in ("wall", "cpu"):
            c, p = times["C++ " + clock], times["Python " + clock]
            print(f"{name} ({clock}): C++ {min(c) * 1e3:.1f} ms, Python {min(p) * 1e3:.1f} ms: "
                  f"{100 * (min(p) / min(c) - 1):+.1f}% (medians {statistics.median(c) * 1e3:.1f}"
                  f" / {statistics.median(p) * 1e3:.1f} ms: "
                  f"{100 * (statistics.median(p) / statistics.median(c) - 1):+.1f}%)")
    raw = {"transient": lambda: platoon._core.transient(n=args.n),
           "simulate": lambda: platoon._core.simulate(n=args.n, t_end=args.t_end)}
    for name, (_cpp_args, python_call) in cases.items():
        wrapped, plain = [], []
        for _ in range(args.repeats):
            for call, times in ((python_call, wrapped), (raw[name], plain)):
                start = time.thread_time()
                result = call()
                times.append(time.thread_time() - start)
                del result
        print(f"{name}: Result wrapper (CPU time): platoon {min(wrapped) * 1e3:.1f} ms, _core "
              f"{min(plain) * 1e3:.1f} ms: {100 * (min(wrapped) / min(plain) - 1):+.1f}%")
    r = cases["simulate"][1]()
    raw_result = raw["simulate"]()
    wrap = min(timed(lambda: platoon.Result("simulate", raw_result)) for _ in range(args.repeats))
    print(f"Result('simulate', dict) alone: {wrap * 1e6:.0f} us")
    for method in ("to_pandas", "to_xarray"):
        best = min(timed(getattr(r, method)) for _ in range(5))
        print(f"simulate result {tuple(r.e.shape)}: {method}() {best * 1e3:.1f} ms (wall, best of 5)")


def timed(call):
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


if __name__ == "__main__":
    main()
