#!/usr/bin/env python3
"""`platoon sweep --mpi` under mpirun on one machine (CTest, only where PLATOON_WITH_MPI is on).

Each case exits 0 when it holds. The CSV of every MPI run is compared byte for byte with the
threaded sweep of the same grid; the kill case waits for rows in the journal (not for a time)
before it kills, so a slow or a fast machine only changes how many points are resumed."""

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

# A small grid with completed and diverged points (friction below about 1 diverges).
SMALL = ["--param", "friction", "--values", "0.4:2.8:4", "--param", "n", "--values", "10,20,30",
         "--metrics", "total_abs_error,half_period,stable,status"]
# Long enough (a few seconds on one core) to be killed mid-way. Frictions from 1.2: below
# about 1 these platoons are stable for their N with transients that grow toward the double
# range (E = 8.7e134 at a = 0.71, N = 400), measured over minutes (analysis/transient.h).
LONG = ["--param", "friction", "--values", "1.2:3:12", "--param", "n", "--values",
        "400,600,800", "--metrics", "total_abs_error,status"]


def env():
    e = dict(os.environ)
    e.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
             OMPI_MCA_rmaps_base_oversubscribe="1")
    return e


class Runner:
    def __init__(self, args, tmp):
        self.platoon, self.mpirun, self.tmp = args.platoon, args.mpirun, tmp

    def path(self, name):
        return os.path.join(self.tmp, name)

    def mpi(self, ranks, extra):
        return [self.mpirun, "--oversubscribe", "-n", str(ranks), self.platoon, "sweep", "--mpi"] \
            + extra

    def run(self, cmd, expect=0):
        r = subprocess.run(cmd, env=env(), capture_output=True, text=True, timeout=120)
        if r.returncode != expect:
            sys.exit(f"{cmd}: exit {r.returncode}, expected {expect}\n{r.stderr}")
        return r

    def reference(self, grid, name):
        out = self.path(name)
        self.run([self.platoon, "sweep", *grid, "--threads", "2", "--out", out])
        return read(out)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def check(condition, message):
    if not condition:
        sys.exit(message)


def same_bytes(r):
    ref = r.reference(SMALL, "ref.csv")
    for ranks, threads in [(1, 1), (2, 2), (3, 1)]:
        out = r.path(f"mpi{ranks}_{threads}.csv")
        p = r.run(r.mpi(ranks, [*SMALL, "--threads", str(threads), "--out", out, "--json"]))
        summary = json.loads(p.stdout)
        check(read(out) == ref, f"-n {ranks} --threads {threads}: CSV differs from the threaded")
        check(summary["ranks"] == ranks, f"ranks = {summary['ranks']}, expected {ranks}")
        check(summary["computed"] == summary["total"], "not every point was computed")
        check(summary["seconds_per_point"] > 0, "seconds_per_point")


def singleton(r):
    ref = r.reference(SMALL, "ref.csv")
    out = r.path("single.csv")
    p = r.run([r.platoon, "sweep", "--mpi", *SMALL, "--threads", "2", "--out", out, "--json"])
    check(json.loads(p.stdout)["ranks"] == 1, "a singleton is one rank")
    check(read(out) == ref, "singleton: CSV differs from the threaded")


def data_rows(path):
    try:
        with open(path, "rb") as f:
            return max(0, f.read().count(b"\n") - 1)
    except FileNotFoundError:
        return 0


def start_and_wait_for_rows(r, cmd, out, rows):
    job = subprocess.Popen(cmd, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           start_new_session=True)
    deadline = time.monotonic() + 120
    while data_rows(out + ".sweep.partial") < rows:  # the journal, until the sweep is complete
        check(job.poll() is None, "the job ended before it was killed")
        check(time.monotonic() < deadline, "no rows in the journal")
        time.sleep(0.01)
    return job


def session_pids(sid):
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if os.getsid(int(entry)) == sid:
                    pids.append(int(entry))
            except OSError:
                pass
    return pids


def kill_resume(r):
    ref = r.reference(LONG, "ref.csv")
    out = r.path("killed.csv")
    # kill -9 of the whole job: mpirun and every rank (each rank has its own process group).
    job = start_and_wait_for_rows(r, r.mpi(3, [*LONG, "--threads", "1", "--out", out]), out, 3)
    for pid in session_pids(job.pid):
        os.kill(pid, signal.SIGKILL)
    job.wait()
    kept = data_rows(out + ".sweep.partial")
    check(kept >= 3, f"the journal lost rows: {kept} after the kill")
    p = r.run(r.mpi(2, [*LONG, "--threads", "2", "--out", out, "--resume", "--json"]))
    check(json.loads(p.stdout)["reused"] >= kept - 1, "resume did not reuse the journal")
    check(read(out) == ref, "killed at -n 3, resumed at -n 2: CSV differs")

    # kill -9 of one worker rank: mpirun takes the job down; the sweep resumes without MPI.
    out = r.path("worker_killed.csv")
    job = start_and_wait_for_rows(r, r.mpi(3, [*LONG, "--threads", "1", "--out", out]), out, 3)
    workers = [pid for pid in session_pids(job.pid) if pid != job.pid]
    os.kill(max(workers), signal.SIGKILL)  # the last rank started
    job.wait(timeout=120)
    check(job.returncode != 0, "a killed rank must fail the job")
    r.run([r.platoon, "sweep", *LONG, "--threads", "2", "--out", out, "--resume"])
    check(read(out) == ref, "a worker killed, resumed without MPI: CSV differs")


def bad_input(r):
    other = r.path("other.csv")
    r.run([r.platoon, "sweep", "--param", "n", "--values", "10,20", "--out", other])
    before = read(other)
    p = r.run(r.mpi(2, [*SMALL, "--out", other, "--resume"]), expect=2)
    check(p.stderr.count("platoon: error:") == 1, "one message, from rank 0:\n" + p.stderr)
    check("is not this sweep's" in p.stderr, p.stderr)
    check(read(other) == before, "the other sweep's file was changed")
    out = r.path("bad.csv")
    p = r.run(r.mpi(3, ["--param", "friction", "--values", "1:2:x", "--out", out]), expect=2)
    check(p.stderr.count("platoon: error:") == 1, "one message, from rank 0:\n" + p.stderr)
    check("values (friction)" in p.stderr, p.stderr)
    check(not os.path.exists(out), "a rejected sweep wrote its file")
    p = r.run(r.mpi(2, [*SMALL, "--threads", "-1", "--out", out]), expect=2)
    check("threads = -1 is invalid" in p.stderr, p.stderr)


CASES = {"same_bytes": same_bytes, "singleton": singleton, "kill_resume": kill_resume,
         "bad_input": bad_input}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--platoon", required=True)
    parser.add_argument("--mpirun", required=True)
    parser.add_argument("case", choices=sorted(CASES))
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        CASES[args.case](Runner(args, tmp))
    print(f"{args.case}: ok")


if __name__ == "__main__":
    main()
