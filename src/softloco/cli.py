"""The ``softloco`` command line."""

import argparse
import sys
import time
from pathlib import Path

import numpy as np


def _demo(args):
    from softloco.scenarios.floating_chain import run

    start = time.perf_counter()
    model, trajectory = run(duration=args.duration, dt=args.dt)
    elapsed = time.perf_counter() - start
    times, momentum = trajectory.time, trajectory.spatial_momentum
    energy = trajectory.kinetic_energy
    drift = np.abs(momentum - momentum[0]).max(axis=0)
    scale = np.abs(momentum[0]).max()
    stats = trajectory.statistics
    print(f"floating chain: {model.nb} bodies, {model.nv} joints, {stats.steps} RK4 steps "
          f"of {args.dt:g} s in {elapsed:.2f} s (integration {stats.wall_time:.3f} s)")
    print(f"  spatial momentum drift (max |h(t) - h(0)| / max |h(0)|): {drift.max() / scale:.3e}")
    print(f"  kinetic energy drift (max |E(t) - E(0)| / E(0)):          "
          f"{np.abs(energy - energy[0]).max() / energy[0]:.3e}")
    if args.no_plots:
        return 0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    from softloco.viz.invariants import plot_invariants

    path = plot_invariants(times, momentum, energy, out / "floating_chain_invariants.png")
    print(f"  figure written to {path}")
    return 0


def main(argv=None):
    """Entry point of the ``softloco`` command."""
    parser = argparse.ArgumentParser(
        prog="softloco",
        description="Locomotion dynamics of bio-inspired robots with soft appendages.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo = commands.add_parser(
        "demo", help="release a free-floating branching chain in space and report momentum drift",
        description="Release a free-floating branching chain in space (no gravity) with random "
                    "joint velocities, integrate it with RK4 and report how well the spatial "
                    "momentum and the energy are conserved.",
    )
    demo.add_argument("--duration", type=float, default=2.0, help="simulated time, s (default 2)")
    demo.add_argument("--dt", type=float, default=1e-3, help="time step, s (default 1e-3)")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--no-plots", action="store_true", help="do not write figures")
    demo.set_defaults(handler=_demo)
    args = parser.parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
