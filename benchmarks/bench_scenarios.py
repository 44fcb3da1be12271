"""Wall time of the paper's two applications, against the paper's own timings.

1. Dead fish in the vortex street, one vortex period (0.437 s simulated) at the paper's
   resolution (50 segments, 6 Gauss points, 64 vortices). The paper: about 60 s per period in C
   (predictor-corrector of order 5, step 1e-6 s). Targets: faster than real time (under
   0.437 s of wall time), under 60 us per evaluation.
2. Hovering MAV, 10 flapping cycles (0.4 s simulated), floating-frame wings. The paper: under 1 s
   per cycle with MATLAB's ode45. Target: under 0.4 s in all.
3. Swimming eel (softloco run eel-swimming), 10 tail-beat cycles of 0.5 s from rest, 30
   segments, 4 Gauss points, with resistive drag. Target: faster than real time (wall time per
   cycle under the 0.5 s period).
4. The same MAV under its hover controller (the controlled variant), 10 cycles. Target: under
   0.5 s in all.

For each, the split of one right-hand-side evaluation between its compiled stages, timed one
by one at a state of the run: tree kinematics, point kinematics, the ambient flow, the loads'
per-point densities, their projection onto the bodies and modes, and the dynamics kernel.
Each stage is called from Python there, which unboxes its arguments at every call (the load
table's many arrays: about 6 us of the fish's load densities); for the fish, the point stages
are also timed in compiled loops, as the step loop calls them (CPU clock).

Accuracy of each timed run: the maximum deviation of the positions it reports (the fish's
centre line, the MAV's centre and tip twist) from a tight-tolerance run of the same case
(100 times tighter for the fish, rtol 1e-7, whose Radau runs grow costly beyond; rtol 1e-10 for
the MAV), relative to the motion's range. Numba compilation is excluded (a warm-up run first).

Usage::

    python benchmarks/bench_scenarios.py           # full
    python benchmarks/bench_scenarios.py --quick   # smoke run (CI): a fraction of each case
"""

import argparse
import math
import time
import timeit

import numba
import numpy as np

import softloco
from softloco.dynamics.kernels import dynamics_passes, kinematics_pass
from softloco.dynamics.points import new_point_motion, point_kinematics, project_point_loads
from softloco.loads.flows import flow_into
from softloco.loads.points import (
    compile_point_loads,
    evaluate_point_loads,
    new_point_scratch,
    point_load_densities,
)
from softloco.scenarios import dead_fish_kvs, eel_swimming, mav_hovering
from softloco.scenarios.mav_control import HoverControl

FISH_PAPER_SECONDS_PER_PERIOD = 60.0
MAV_PAPER_SECONDS_PER_CYCLE = 1.0


def _timed(function, **options):
    """``(result, wall s, CPU s)`` of ``function(**options)``: the process's CPU time is what
    the wall time is on a quiet machine (the run is single-threaded), on a loaded one less."""
    start, cpu = time.perf_counter(), time.process_time()
    result = function(**options)
    return result, time.perf_counter() - start, time.process_time() - cpu


def _deviation(a, b):
    """max |a - b| / range(b)."""
    return float(np.abs(a - b).max() / max(np.ptp(b), 1e-300))


def _best(function, number=200, repeat=7):
    """Best time (s) of one call over ``repeat`` rounds of ``number`` calls."""
    function()
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


@numba.njit
def _repeat(n, stage, args):
    """``stage(*args)`` n times in a compiled loop (no Python call between them)."""
    for _ in range(n):
        stage(*args)


def _best_compiled(stage, args, number=2000, repeat=5):
    """Best CPU time (s, the thread's clock) of one call of ``stage(*args)`` in a compiled
    loop, over ``repeat`` rounds of ``number`` calls."""
    _repeat(2, stage, args)
    best = math.inf
    for _ in range(repeat):
        start = time.thread_time()
        _repeat(number, stage, args)
        best = min(best, time.thread_time() - start)
    return best / number


def evaluation_split(model, loads, state, t, compiled=False):
    """Microseconds of each compiled stage of one evaluation at ``state``, time ``t``, each
    called from Python (its arguments unboxed at every call); with ``compiled``, the point
    stages again in compiled loops, as the step loop calls them."""
    table, _, _ = compile_point_loads(model, loads)
    points = model.point_table
    motion, scratch = new_point_motion(points), new_point_scratch(points.body.shape[0])
    workspace = softloco.Workspace(model)
    kinematics = softloco.forward_kinematics(model, state)
    poses, twists = kinematics.body_pose, kinematics.body_twist
    NE = points.shapes.shape[3]
    wrench, added = np.zeros((model.nb, 6)), np.zeros((model.nb, 6, 6))
    force, modal = np.zeros(model.nv), np.zeros((model.nb, NE, 6 + NE))
    gravity = np.asarray(model.gravity, dtype=float)
    positions = np.ascontiguousarray(poses[points.body, :3, 3])
    stages = {
        "tree kinematics": lambda: kinematics_pass(model.data, workspace.data, state.base_pose,
                                                   state.base_twist, state.q, state.dq),
        "point kinematics": lambda: point_kinematics(points, model.modal_index, poses, twists,
                                                     state.q, state.dq, motion),
        "ambient flow": lambda: [flow_into(table.flows, f, positions, t, scratch.velocity,
                                           scratch.gradient, scratch.rate)
                                 for f in range(table.flows.kind.shape[0])],
        "load densities": lambda: point_load_densities(table, motion, t, gravity, scratch,
                                                        True),   # the flow left out
        "projection": lambda: project_point_loads(points, model.modal_index, motion,
                                                  scratch.density, scratch.added, True, wrench,
                                                  added, force, modal),
        "dynamics passes": lambda: dynamics_passes(
            model.data, workspace.data, state.q, state.dq, workspace.free,
            workspace.zero_coordinates, force, False, workspace.zero_twist, wrench, added, modal,
            False),
    }
    times = {name: 1e6 * _best(stage) for name, stage in stages.items()}
    print("  split of one evaluation (us): " + ", ".join(
        f"{name} {value:.1f}" for name, value in times.items())
        + f"; sum {sum(times.values()):.1f}", flush=True)
    if not compiled:
        return
    modal_index = model.modal_index
    loops = {
        "point kinematics": (point_kinematics, (points, modal_index, poses, twists, state.q,
                                                state.dq, motion)),
        "load densities": (point_load_densities, (table, motion, t, gravity, scratch, True)),
        "projection": (project_point_loads, (points, modal_index, motion, scratch.density,
                                             scratch.added, True, wrench, added, force, modal)),
        "all point loads": (evaluate_point_loads, (table, points, modal_index, gravity, t, poses,
                                                   twists, state.q, state.dq, motion, scratch,
                                                   wrench, added, force, modal, False)),
    }
    times = {name: 1e6 * _best_compiled(*loop) for name, loop in loops.items()}
    times["ambient flow"] = 1e6 * sum(
        _best_compiled(flow_into, (table.flows, f, positions, t, scratch.velocity,
                                   scratch.gradient, scratch.rate))
        for f in range(table.flows.kind.shape[0]))
    print("  point stages in compiled loops (us, CPU clock): " + ", ".join(
        f"{name} {times[name]:.1f}" for name in ("point kinematics", "ambient flow",
                                                 "load densities", "projection"))
        + f"; all point loads (evaluate_point_loads) {times['all point loads']:.1f}", flush=True)


def bench_fish(fraction, rtol):
    p = dead_fish_kvs.FishParameters()
    period = 2 * math.pi / p.passage_frequency
    duration = fraction * period
    options = dict(duration=duration)
    dead_fish_kvs.run(duration=0.01, segments=50)                  # compile
    run, wall, cpu = _timed(dead_fish_kvs.run, rtol=rtol, atol=1e-3 * rtol, **options)
    s = run.trajectory.statistics
    print(f"dead fish, {duration:.3f} s simulated ({fraction:g} vortex period), 50 segments x 6 "
          f"Gauss points, 64 vortices, Radau IIA rtol {rtol:g}:")
    print(f"  wall {wall:.2f} s, CPU {cpu:.2f} s ({s.steps} steps, {s.rejected} rejected, "
          f"{s.rhs_evaluations} evaluations ({s.rhs_evaluations / max(s.steps, 1):.1f} per "
          f"step), {s.jacobians} Jacobians (whole or their velocity columns), "
          f"{s.lu_decompositions} LU pairs, "
          f"{1e6 * wall / max(s.rhs_evaluations, 1):.0f} us per evaluation); "
          f"{wall / duration:.2f} s of wall time per simulated second")
    per_period = wall / fraction
    print(f"  per vortex period: {per_period:.2f} s; paper (C): {FISH_PAPER_SECONDS_PER_PERIOD:.0f} s "
          f"-> {FISH_PAPER_SECONDS_PER_PERIOD / per_period:.0f}x faster; target < 1 s: "
          f"{'met' if per_period < 1.0 else 'NOT met'}", flush=True)
    print(f"  targets: faster than real time {'met' if wall < duration else 'NOT met'}; under "
          f"60 us per evaluation "
          f"{'met' if wall / max(s.rhs_evaluations, 1) < 60e-6 else 'NOT met'}")
    evaluation_split(run.model, dead_fish_kvs.loads(p, p.street(True)),
                     run.trajectory.state(run.trajectory.time.size // 2),
                     float(run.trajectory.time[run.trajectory.time.size // 2]), compiled=True)
    reference = dead_fish_kvs.run(rtol=1e-2 * rtol, atol=1e-5 * rtol, **options)
    error = _deviation(run.centre_line, reference.centre_line)
    print(f"  centre-line deviation from an rtol {1e-2 * rtol:g} run: {error:.2e} of its range",
          flush=True)


def bench_mav(cycles, rtol):
    p = mav_hovering.MavParameters.calibrated()
    mav_hovering.run(duration=0.002)                               # compile
    run, wall, cpu = _timed(mav_hovering.run, cycles=cycles, rtol=rtol, atol=1e-3 * rtol)
    reference = mav_hovering.run(cycles=cycles, rtol=1e-10, atol=1e-13)
    position = run.trajectory.base_pose[:, :3, 3]
    error = max(_deviation(position, reference.trajectory.base_pose[:, :3, 3]),
                _deviation(run.twist, reference.twist))
    s = run.trajectory.statistics
    print(f"hovering MAV, {cycles:g} flapping cycles ({cycles * p.period:.3f} s simulated), FFA "
          f"wings, DOPRI5 rtol {rtol:g}:")
    print(f"  wall {wall:.2f} s, CPU {cpu:.2f} s ({s.steps} steps, {s.rhs_evaluations} "
          f"evaluations); per cycle "
          f"{wall / cycles:.3f} s; paper (MATLAB): < {MAV_PAPER_SECONDS_PER_CYCLE:g} s per cycle; "
          f"target < 0.4 s for 10 cycles: {'met' if wall * 10 / cycles < 0.4 else 'NOT met'} "
          f"({1e6 * wall / max(s.rhs_evaluations, 1):.0f} us per evaluation)")
    middle = run.trajectory.time.size // 2
    evaluation_split(run.model, mav_hovering.aerodynamic_loads(p), run.trajectory.state(middle),
                     float(run.trajectory.time[middle]))
    print(f"  position and twist deviation from an rtol 1e-10 run: {error:.2e} of their range")


def bench_controlled_mav(cycles, rtol):
    """The hover controller's MAV (softloco.scenarios.mav_control), 10 cycles. Target: under
    0.5 s in all. The same variant flown open loop beside it: the controller's share of the
    cost (steps, evaluations, wall time)."""
    control = HoverControl()
    mav_hovering.run("controlled", duration=0.002, control=control)          # compile
    mav_hovering.run("controlled", duration=0.002)
    run, wall, cpu = _timed(mav_hovering.run, parameters="controlled", cycles=cycles,
                            rtol=rtol, atol=1e-3 * rtol, control=control)
    free, free_wall, _ = _timed(mav_hovering.run, parameters="controlled", cycles=cycles,
                                rtol=rtol, atol=1e-3 * rtol)
    reference = mav_hovering.run("controlled", cycles=cycles, rtol=1e-10, atol=1e-13,
                                 control=control)
    error = max(_deviation(run.trajectory.base_pose[:, :3, 3],
                           reference.trajectory.base_pose[:, :3, 3]),
                _deviation(run.twist, reference.twist))
    s, f = run.trajectory.statistics, free.trajectory.statistics
    print(f"controlled MAV (hover controller), {cycles:g} cycles, DOPRI5 rtol {rtol:g}:")
    print(f"  wall {wall:.2f} s, CPU {cpu:.2f} s ({s.steps} steps, {s.rejected} rejected, "
          f"{s.rhs_evaluations} evaluations, {1e6 * wall / max(s.rhs_evaluations, 1):.0f} us per "
          f"evaluation); "
          f"target < 0.5 s for 10 cycles: {'met' if wall * 10 / cycles < 0.5 else 'NOT met'} "
          f"(ratio {wall * 10 / cycles / 0.5:.2f})")
    print(f"  the same variant open loop: wall {free_wall:.2f} s ({f.steps} steps, {f.rejected} "
          f"rejected, {f.rhs_evaluations} evaluations); closed / open loop: wall "
          f"{wall / free_wall:.2f}, evaluations {s.rhs_evaluations / f.rhs_evaluations:.2f}")
    print(f"  position and twist deviation from an rtol 1e-10 run: {error:.2e} of their range")


def bench_eel(cycles, rtol):
    p = eel_swimming.EelParameters()
    eel_swimming.run(duration=0.01, segments=30)                    # compile
    run, wall, cpu = _timed(eel_swimming.run, cycles=cycles, segments=30, rtol=rtol,
                            atol=1e-3 * rtol)
    s = run.trajectory.statistics
    per_cycle = s.wall_time / cycles
    print(f"swimming eel, {cycles:g} cycles ({cycles * p.period:.2f} s simulated), 30 segments x 4 "
          f"Gauss points, Radau IIA rtol {rtol:g}:")
    print(f"  integration {s.wall_time:.2f} s ({s.steps} steps, {s.rhs_evaluations} evaluations, "
          f"{1e6 * s.wall_time / max(s.rhs_evaluations, 1):.0f} us per evaluation); run with its "
          f"metrics {wall:.2f} s (CPU {cpu:.2f} s)")
    print(f"  per cycle {per_cycle:.3f} s against the period {p.period:g} s: "
          f"{p.period / per_cycle:.1f}x faster than real time; target faster than real time: "
          f"{'met' if per_cycle < p.period else 'NOT met'}", flush=True)
    reference = eel_swimming.run(cycles=cycles, segments=30, rtol=1e-2 * rtol, atol=1e-5 * rtol)
    print(f"  midline deviation from an rtol {1e-2 * rtol:g} run: "
          f"{_deviation(run.midline, reference.midline):.2e} of its range", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: a fraction of each case")
    args = parser.parse_args()
    bench_fish(0.1 if args.quick else 1.0, rtol=1e-5)
    bench_mav(1 if args.quick else 10, rtol=1e-6)
    bench_eel(1 if args.quick else 10, rtol=1e-6)
    for rtol in (1e-5, 1e-6):          # the controlled run's default, and the open-loop run's
        bench_controlled_mav(1 if args.quick else 10, rtol=rtol)


if __name__ == "__main__":
    main()
