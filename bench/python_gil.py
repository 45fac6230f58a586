#!/usr/bin/env python3
"""The GIL release measured: two platoon.transient(n=1200) calls on two threads against the
same two calls one after the other (issue goal: at least 1.4x on 2 cores).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_gil.py [--build build] [--rounds 5]

python/tests/test_gil.py makes the same measurement but skips its assertion when other work
took more than a fifth of the machine; this script always prints every round, with the share
of the machine that other processes (and the hypervisor's steal time) took meanwhile, so that a
run on a quiet machine (rows with a small "others" share) confirms the speed-up.
"""

import argparse
import os
import sys
import threading
import time


def busy_jiffies():
    with open("/proc/stat") as stat:
        fields = [int(x) for x in stat.readline().split()[1:]]
    user, nice, system, idle, iowait, irq, softirq, steal = (fields + [0] * 8)[:8]
    return user + nice + system + irq + softirq + steal


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", help="the build directory")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--n", type=int, default=1200)
    args = parser.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    import platoon

    cores = len(os.sched_getaffinity(0))
    tick = os.sysconf("SC_CLK_TCK")

    def work():
        platoon.transient(n=args.n, error_rtol=1e-7)

    def timed(run):
        busy, cpu, start = busy_jiffies(), time.process_time(), time.perf_counter()
        run()
        wall = time.perf_counter() - start
        others = max(0.0, (busy_jiffies() - busy) / tick - (time.process_time() - cpu))
        return wall, others / (wall * cores)

    def two_threads():
        threads = [threading.Thread(target=work) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()

    work()  # warm up
    print(f"{cores} cores; platoon.transient(n={args.n}) twice")
    print("round  serial [s]  parallel [s]  speed-up  others (serial, parallel)")
    for k in range(args.rounds):
        serial, load_s = timed(lambda: (work(), work()))
        parallel, load_p = timed(two_threads)
        print(f"{k + 1:5d}  {serial:10.3f}  {parallel:12.3f}  {serial / parallel:7.2f}x"
              f"  {load_s:5.0%}, {load_p:5.0%}")


if __name__ == "__main__":
    main()
