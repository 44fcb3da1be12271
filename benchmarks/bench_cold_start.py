"""Cold start: the first run of the README's main command, its Numba kernels not yet compiled.

A fresh copy of the sources (``git clone`` of this repository's HEAD into a temporary folder,
so no ``__pycache__`` comes along) runs ``softloco run mav-hovering`` twice in a subprocess:
cold (an empty Numba cache) then warm (the cache the cold run wrote). For each, the wall time
and the CPU time of the process (user + system, ``resource.getrusage``): on a machine shared
with other work the CPU time is the reliable figure, the wall time grows with the load. The
difference cold - warm is the compilation. Target: the cold run under 60 s on a 2-core
machine (install excluded).

With ``--profile`` the cold run records Numba's compile events (``numba.core.event``) and
prints the functions whose compilation took longest (exclusive of the functions they compile
in turn, with the part of it inside LLVM), the share of the total spent inside LLVM
(optimisation and machine code; the rest is Numba's typing and lowering, in Python) and the
functions compiled more than once (several specialisations). ``--revision REV`` measures an
earlier commit instead of HEAD (before and after a change, from the same script).

Usage::

    python benchmarks/bench_cold_start.py              # full: the README's command
    python benchmarks/bench_cold_start.py --profile    # and where the compilation goes
    python benchmarks/bench_cold_start.py --speed 3    # and the warm simulation's time, 3 runs
    python benchmarks/bench_cold_start.py --quick      # smoke run (CI): 'softloco demo', short
    python benchmarks/bench_cold_start.py --revision 906a115   # an earlier commit (before/after)

``--speed N`` then runs the command N more times from the warm cache without its figures and
prints the time the simulation itself took in each (the compiled code's speed: an
optimisation level that compiles faster must not make it slower).
"""

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_SECONDS = 60.0

#: the child's code: runs the command line, optionally recording the compile events
CHILD = r"""
import collections, sys, time
profile = sys.argv[1] == "1"
if profile:
    from numba.core import event
    stack, exclusive, count = [], collections.Counter(), collections.Counter()
    in_llvm = collections.Counter()        # of a function's exclusive time, the part in LLVM

    class Recorder(event.Listener):
        def on_start(self, ev):
            stack.append([time.process_time(), 0.0, 0.0])

        def on_end(self, ev):
            start, children, llvm_spent = stack.pop()
            spent = time.process_time() - start
            function = ev.data["dispatcher"].py_func
            name = f"{function.__module__}.{function.__qualname__}"
            exclusive[name] += spent - children
            in_llvm[name] += llvm_spent
            count[name] += 1
            if stack:
                stack[-1][1] += spent

    class LLVMTime(event.Listener):      # CPU time in LLVM: parsing, optimisation, machine code
        total, since = 0.0, 0.0

        def on_start(self, ev):
            self.since = time.process_time()

        def on_end(self, ev):
            spent = time.process_time() - self.since
            self.total += spent
            if stack:
                stack[-1][2] += spent

    event.register("numba:compile", Recorder())
    llvm = LLVMTime()
    event.register("numba:llvm_lock", llvm)
from softloco.cli import main
code = main(sys.argv[2:])
if profile:
    print("compilation (CPU s, exclusive; of which in LLVM), the 25 longest:", file=sys.stderr)
    for name, spent in exclusive.most_common(25):
        print(f"  {spent:7.2f} s ({in_llvm[name]:6.2f})  x{count[name]}  {name}", file=sys.stderr)
    print(f"  total {sum(exclusive.values()):.1f} s in {sum(count.values())} compilations, "
          f"of which {llvm.total:.1f} s in LLVM", file=sys.stderr)
    several = sorted(name for name in count if count[name] > 1 and name.startswith("softloco"))
    print("softloco functions compiled more than once:", ", ".join(
        f"{name} x{count[name]}" for name in several) or "none", file=sys.stderr)
sys.exit(code)
"""


def fresh_copy(folder, revision=None):
    """Clone this repository's HEAD (or ``revision``) into ``folder`` (committed sources only,
    no caches)."""
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(folder)], check=True)
    if revision:
        subprocess.run(["git", "-C", str(folder), "checkout", "--quiet", revision], check=True)
    return folder


def timed_run(source, cache, arguments, workdir, profile=False):
    """(wall s, CPU s, stdout, stderr) of the command line run in a subprocess on
    ``source``'s package, with the Numba cache in ``cache``."""
    environment = {**os.environ, "PYTHONPATH": str(source / "src"), "NUMBA_CACHE_DIR": str(cache)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", CHILD, "1" if profile else "0", *arguments],
                          cwd=workdir, env=environment, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode != 0:
        sys.exit(f"the command failed ({done.returncode}):\n{done.stderr}")
    return wall, cpu, done.stdout, done.stderr


def simulation_seconds(report):
    """The seconds the simulation took, read off a run's report ('... simulated in 1.43 s')."""
    return float(re.search(r"simulated in ([0-9.]+) s", report).group(1))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: a short 'demo'")
    parser.add_argument("--profile", action="store_true", help="where the compilation goes")
    parser.add_argument("--speed", type=int, default=0, metavar="N",
                        help="N warm runs without figures: the simulation's time")
    parser.add_argument("--revision", metavar="REV",
                        help="measure this commit instead of HEAD (a before/after pair)")
    args = parser.parse_args()
    if args.quick and args.speed:
        parser.error("--speed times the README's command, not the --quick demo")
    arguments = (["demo", "--duration", "0.01", "--no-plots"] if args.quick
                 else ["run", "mav-hovering"])
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        source = fresh_copy(folder / "softloco", args.revision)
        cache = folder / "numba-cache"
        print(f"softloco {' '.join(arguments)}: fresh clone of {ROOT.name} "
              f"at {args.revision or 'HEAD'}, empty Numba cache; "
              f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
        cold_wall, cold_cpu, _, err = timed_run(source, cache, arguments, folder, args.profile)
        warm_wall, warm_cpu, report, _ = timed_run(source, cache, arguments, folder)
        speeds = [simulation_seconds(timed_run(source, cache, [*arguments, "--no-plots"],
                                               folder)[2]) for _ in range(args.speed)]
    print(f"  cold: {cold_wall:6.1f} s wall, {cold_cpu:6.1f} s CPU")
    print(f"  warm: {warm_wall:6.1f} s wall, {warm_cpu:6.1f} s CPU")
    print(f"  compilation (cold - warm): {cold_cpu - warm_cpu:6.1f} s CPU")
    if not args.quick:
        print(f"  cold CPU time / target {TARGET_SECONDS:.0f} s: {cold_cpu / TARGET_SECONDS:.2f}")
    print("the warm run's report:\n" + "\n".join(line for line in report.splitlines()
                                                  if not line.startswith("  /")))
    if speeds:
        print("warm simulation time, runs without figures: "
              + ", ".join(f"{seconds:.2f} s" for seconds in speeds))
    if args.profile:
        print("\n".join(line for line in err.splitlines() if not line.startswith("softloco:")))


if __name__ == "__main__":
    main()
