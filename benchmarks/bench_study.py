"""The study engine's cost on this machine: throughput with 1 and 2 workers, the per-case
overhead against a plain loop, the start-up of the cluster and the warm-up.

The cases are a pendulum model file (one revolute arm on a clamped base) integrated by RK4 at a
fixed step, so that every case costs the same, about 1 s (``--quick``: 0.1 s), result file
included. Measured:

1. a plain loop: the cases run one after the other in this process by the very function a
   worker runs (read the model with the case's value, simulate, write the HDF5 file);
2. the same cases as a study on a LocalCluster of 1 worker, then of 2: cases per second, and
   their ratio (goal: at least 1.8 on 2 cores);
3. the engine's overhead per case: (study with 1 worker - plain loop) / plain loop (goal:
   under 5% for cases of 1 s); and, from the 1-worker study alone, its wall time minus the
   time the cases report for their own runs (submission, transfer, records, summary), which
   the machine's load affects far less than a difference of two runs;
4. the start-up of a LocalCluster and the warm-up of its workers (the kernels are
   already compiled: loading the on-disk cache), and of this process's warm-up.

Each measurement is the best of ``--rounds`` rounds (2). The machine's other load (its load
average is printed) moves these figures: they are indications, not tests.

Usage::

    python benchmarks/bench_study.py           # 8 cases of about 1 s
    python benchmarks/bench_study.py --quick   # smoke run (CI): 4 cases of about 0.1 s
"""

import argparse
import os
import tempfile
import time
from pathlib import Path

from softloco.study import load_study
from softloco.study.designs import cases, target_values
from softloco.study.engine import Cluster, run_cases, warm
from softloco.study.records import Store

PENDULUM = """\
format = "softloco-model 1"
[model]
gravity = [0.0, 0.0, -9.81]
[bodies.base]
mass = 1.0
inertia = [0.01, 0.01, 0.01]
[bodies.arm]
parent = "base"
joint = { kind = "RevoluteJoint", axis = [0.0, 1.0, 0.0] }
mass = 0.1
com = [0.1, 0.0, 0.0]
inertia = [1e-5, 1e-4, 1e-4]
[simulation]
duration = 1.0
method = "rk4"
dt = 1e-4
fixed_base = true
samples = 201
"""

STUDY = """\
format = "softloco-study 1"
name = "bench"
[target]
model = "pendulum.toml"
options = {{ "simulation.duration" = {duration!r} }}
[parameters.angle]
path = "initial_state.q.arm"
low = 0.1
high = 1.0
count = {count}
[design]
kind = "grid"
"""


def _seconds_per_case(folder):
    """The simulated duration (s) of a pendulum case of about 1 s of wall time."""
    (folder / "pendulum.toml").write_text(PENDULUM)
    (folder / "probe.toml").write_text(STUDY.format(duration=1.0, count=1))
    study = load_study(folder / "probe.toml")
    values = target_values(study, cases(study)[0].values)
    warm(study.target, values)
    start = time.perf_counter()
    study.target.run(values, str(folder / "probe.h5"))
    return 1.0 / (time.perf_counter() - start)


def _plain_loop(study, folder, rounds):
    """The best wall time (s) over ``rounds`` of the cases run one after the other here."""
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for case in cases(study):
            study.target.run(target_values(study, case.values), str(folder / f"{case.id}.h5"))
        best = min(best, time.perf_counter() - start)
    return best


def _study(study, folder, workers, rounds):
    """(start-up s, warm-up s, best wall s over ``rounds`` of the cases, the engine's time
    per case outside the cases' own runs in that round) of the study on ``workers``
    workers."""
    todo = cases(study)
    with Cluster(workers=workers) as cluster:
        start = time.perf_counter()
        cluster.warm(study.target, target_values(study, todo[0].values))
        warmup = time.perf_counter() - start
        best, outside = float("inf"), None
        for k in range(rounds):
            store = Store(study, folder / f"study-{workers}-{k}")
            start = time.perf_counter()
            run_cases(cluster, study, store, todo, None, len(todo))
            wall = time.perf_counter() - start
            if wall < best:
                inside = sum(r["elapsed_s"] for r in store.records.values()) / workers
                best, outside = wall, (wall - inside) / len(todo)
        return cluster.startup_s, warmup, best, outside


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 cases of about 0.1 s")
    parser.add_argument("--rounds", type=int, default=2,
                        help="rounds of each measurement, the best kept (default 2)")
    args = parser.parse_args()
    count, wall = (4, 0.1) if args.quick else (8, 1.0)
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        start = time.perf_counter()
        duration = wall * _seconds_per_case(folder)
        here_warmup = time.perf_counter() - start
        (folder / "study.toml").write_text(STUDY.format(duration=duration, count=count))
        study = load_study(folder / "study.toml")
        loop = _plain_loop(study, folder, args.rounds)
        startup1, warmup1, one, outside = _study(study, folder, 1, args.rounds)
        startup2, warmup2, two, _ = _study(study, folder, 2, args.rounds)
    print(f"study engine: {count} cases of {loop / count:.3f} s each (plain loop), "
          f"{duration:.3g} s simulated by RK4 each; best of {args.rounds} rounds; load "
          f"average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  throughput   1 worker : {count / one:6.3f} cases/s")
    print(f"  throughput   2 workers: {count / two:6.3f} cases/s")
    print(f"  ratio 2 / 1 workers   : {one / two:6.2f}   (goal >= 1.8)")
    print(f"  overhead per case     : {100 * (one - loop) / loop:+6.1f} %  of the plain loop "
          f"(1 worker; goal < 5% for 1 s cases)")
    print(f"  engine time per case  : {1e3 * outside:6.1f} ms outside the case's own run "
          f"({100 * outside * count / one:.1f} % of the 1-worker study; same run, so the "
          "load cancels)")
    print(f"  cluster start-up      : {startup1:6.2f} s (1 worker), {startup2:.2f} s "
          "(2 workers)")
    print(f"  warm-up               : {warmup1:6.2f} s (1 worker), {warmup2:.2f} s (2 workers),"
          f" {here_warmup:.2f} s in this process (cache loaded)")


if __name__ == "__main__":
    main()
