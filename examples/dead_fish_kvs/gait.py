"""Does the dead fish show the Karman gait, and how does that depend on what the paper leaves
open: the vortex core radius, the street's phase at release and the fish's initial lateral
offset? Prints the gait table of docs/reproduction.md (the metrics of
``softloco.scenarios.dead_fish_kvs.karman_gait``).

Usage: python examples/dead_fish_kvs/gait.py [--periods 5]
"""

import argparse
from dataclasses import replace

from softloco.integrate import DivergenceError
from softloco.scenarios import dead_fish_kvs as fish

P = fish.FishParameters()
CASES = [
    ("default: r_c = 15 mm, x0 = 0, on the centreline", {}, {}),
    ("r_c = 20 mm", {"core_radius": 0.020}, {}),
    ("r_c = 10 mm", {"core_radius": 0.010}, {}),
    ("r_c = 5 mm", {"core_radius": 0.005}, {}),
    ("street phase x0 = L/4", {"phase": P.spacing / 4}, {}),
    ("street phase x0 = L/2", {"phase": P.spacing / 2}, {}),
    ("street phase x0 = 3L/4", {"phase": 3 * P.spacing / 4}, {}),
    ("initial lateral offset +10 mm", {}, {"lateral_offset": 0.010}),
    ("initial lateral offset -10 mm", {}, {"lateral_offset": -0.010}),
    ("initial lateral offset +20 mm", {}, {"lateral_offset": 0.020}),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=float, default=5.0)
    args = parser.parse_args()
    print(f"| case ({args.periods:g} vortex periods) | dominant lateral frequency (rad/s) | "
          "ratio to omega_s | lateral power within 15 % of omega_s | nose wander max abs(y) (m) "
          "| locked | between the rows (+-0.035 m) | upstream displacement (m) |")
    print("|---|---|---|---|---|---|---|---|")
    for label, changes, options in CASES:
        try:
            m = fish.run(replace(P, **changes), periods=args.periods, **options).metrics
        except DivergenceError as error:
            print(f"| {label} | diverged at t = {error.time:.2f} s ({error.quantity}) |||||||")
            continue
        print(f"| {label} | {m['gait_lateral_frequency_rad_s']:.1f} | "
              f"{m['gait_frequency_ratio']:.2f} | {m['gait_power_share_at_passage']:.2f} | "
              f"{m['gait_nose_wander_m']:.3f} | {'yes' if m['gait_locked'] else 'no'} | "
              f"{'yes' if m['gait_between_rows'] else 'no'} | "
              f"{m['upstream_displacement_m']:+.3f} |", flush=True)


if __name__ == "__main__":
    main()
