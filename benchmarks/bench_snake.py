"""The continuum snake side by side with PyElastica, in one process on this machine.

PyElastica's continuum snake example (PyElastica 1.0 API) with the parameters of
``softloco run continuum-snake``: a 1 m Cosserat rod (radius 0.025 m, density 1000 kg/m^3,
E = 1e7 Pa, G = E / 1.5), gravity, its rod-plane contact with anisotropic friction
(k = 1, nu = 1e-6, kinetic (mu, 1.5 mu, 2 mu), mu = L / (T^2 g Fr), Fr = 0.1, no static
friction), MuscleTorques (beta spline 17.4, 48.5, 5.4, 14.7 N m, wavelength 0.97 m, period
2 s, ramped over one period), its analytical linear damper and its fixed-step PositionVerlet,
11.01 periods, recorded at 60 frames per second. With the example's damper (2e-3 1/s) the rod
lifts off the ground and PyElastica's state becomes NaN within 8 to 14 s at every step tried;
a damper 25 times stronger (0.05 1/s, a drag of 0.2 % of the friction) keeps it down, and
those runs are the reference. softloco runs the shipped
``continuum-snake.toml`` (a planar Kirchhoff beam with the penalty ground contact), with RK4
and with position Verlet (``simulate(method="verlet")``, PyElastica's scheme).

Printed: for each run the mean forward and lateral velocities as PyElastica's post-processing
computes them (``softloco.scenarios.continuum_snake.projected_velocity``), the wall time and
the steps; a convergence study of each code (PyElastica: time step and elements; softloco:
step, segments, contact points per segment and the friction regularization, and position
Verlet's observed order in its step), the relative
difference of the mean forward velocities of the finest runs and the ratio of wall times at
comparable accuracy. Numba compilation is excluded (a warm-up run of each code first).

Usage::

    python benchmarks/bench_snake.py            # full (about 15 minutes on a loaded machine)
    python benchmarks/bench_snake.py --quick    # smoke run (CI): both codes over 0.5 s
    python benchmarks/bench_snake.py --speed 3  # the speed pair only, alternately, 3 rounds
"""

import argparse
import contextlib
import io
import re
import time

import numpy as np

from softloco.io.modelfile import loads_model_file
from softloco.scenarios import continuum_snake as snake
from softloco.scenarios.files import scenario_file

LENGTH, RADIUS, DENSITY, YOUNG = 1.0, 0.025, 1000.0, 1e7
GRAVITY, PERIOD, FROUDE = -9.80665, 2.0, 0.1
SPLINE, WAVELENGTH = np.array([17.4, 48.5, 5.4, 14.7]), 0.97
FINAL_TIME = 11.01 * PERIOD


def pyelastica_snake(n_elem=50, dt=1e-4, final_time=FINAL_TIME, damping=2e-3):
    """PyElastica's example: ``(times, com positions, com velocities, wall time (s), steps)``,
    recorded every ``int(1 / (60 dt))`` steps as its callback does; ``damping`` (1/s) of its
    analytical linear damper (the example's 2e-3)."""
    import elastica as ea

    class Simulator(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping,
                    ea.CallBacks, ea.Contact):
        pass

    class Recorder(ea.CallBackBaseClass):
        def __init__(self, step_skip, record):
            super().__init__()
            self.every, self.record = step_skip, record

        def make_callback(self, system, time, current_step):
            if current_step % self.every == 0:
                self.record["time"].append(time)
                self.record["com"].append(system.compute_position_center_of_mass())
                self.record["velocity"].append(system.compute_velocity_center_of_mass())

    sim = Simulator()
    normal = np.array([0.0, 1.0, 0.0])
    rod = ea.CosseratRod.straight_rod(n_elem, np.zeros(3), np.array([0.0, 0.0, 1.0]), normal,
                                      LENGTH, RADIUS, DENSITY, youngs_modulus=YOUNG,
                                      shear_modulus=YOUNG / 1.5)
    sim.append(rod)
    sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.array([0.0, GRAVITY, 0.0]))
    sim.add_forcing_to(rod).using(ea.MuscleTorques, base_length=LENGTH, b_coeff=SPLINE,
                                  period=PERIOD, wave_number=2.0 * np.pi / WAVELENGTH,
                                  phase_shift=0.0, rest_lengths=rod.rest_lengths,
                                  ramp_up_time=PERIOD, direction=normal, with_spline=True)
    plane = ea.Plane(plane_origin=np.array([0.0, -RADIUS, 0.0]), plane_normal=normal)
    sim.append(plane)
    mu = LENGTH / (PERIOD**2 * abs(GRAVITY) * FROUDE)
    sim.detect_contact_between(rod, plane).using(
        ea.RodPlaneContactWithAnisotropicFriction, k=1.0, nu=1e-6, slip_velocity_tol=1e-8,
        static_mu_array=np.zeros(3), kinetic_mu_array=np.array([mu, 1.5 * mu, 2.0 * mu]))
    sim.dampen(rod).using(ea.AnalyticalLinearDamper, damping_constant=damping, time_step=dt)
    record = {"time": [], "com": [], "velocity": []}
    sim.collect_diagnostics(rod).using(Recorder, step_skip=int(1.0 / (60.0 * dt)),
                                       record=record)
    sim.finalize()
    steps = int(final_time / dt)
    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):   # PyElastica prints its final time
        ea.integrate(ea.PositionVerlet(), sim, final_time, steps, progress_bar=False)
    wall = time.perf_counter() - start
    return (np.array(record["time"]), np.array(record["com"]), np.array(record["velocity"]),
            wall, steps)


def softloco_snake(times, segments=50, gauss_points=1, slip_velocity=None, **settings):
    """softloco's shipped model at the sample ``times``, with ``segments``, ``gauss_points``
    contact points per segment and the friction regularization ``slip_velocity`` (m/s; the
    file's if None): ``(com positions, com velocities, wall time (s), steps, status)``."""
    spec = snake.snake_file(segments, gauss_points)
    if slip_velocity is not None:
        path = scenario_file("continuum-snake")
        text = re.sub(r"slip_velocity = [0-9.e+-]+", f"slip_velocity = {slip_velocity!r}",
                      spec.text)
        spec = loads_model_file(text, str(path), path.parent)
    trajectory = spec.simulate(duration=float(times[-1]), sample_times=times, samples=None,
                               **settings)
    position, velocity = snake.com_series(spec.model, trajectory)
    return (position, velocity, trajectory.statistics.wall_time, trajectory.statistics.steps,
            trajectory.status)


#: the window of the comparison when a run does not last (PyElastica's diverge): whole periods
#: after the ramp and the start of the gait
WINDOW = (2.0 * PERIOD, 5.0 * PERIOD)


def window_speed(times, position, window=WINDOW):
    """Mean speed (m/s) of the centre of mass over ``window`` (s, whole periods: the lateral
    oscillation cancels), ``|com(t1) - com(t0)| / (t1 - t0)``; NaN if the run did not last."""
    i0, i1 = (int(np.searchsorted(times, t)) for t in window)
    if i1 >= len(times) or not np.all(np.isfinite(position[i0:i1 + 1])):
        return float("nan")
    return float(np.linalg.norm(position[i1] - position[i0]) / (times[i1] - times[i0]))


def _means(times, position, velocity):
    """PyElastica's mean forward and lateral velocities, NaN for a run that diverged."""
    if not np.all(np.isfinite(position)):
        return float("nan"), float("nan")
    _, _, forward, lateral = snake.projected_velocity(times, position, velocity, PERIOD)
    return forward, lateral


def _diverged(times, position):
    bad = np.flatnonzero(~np.isfinite(position).all(axis=1))
    return "" if bad.size == 0 else f"  diverged at t = {times[bad[0]]:.2f} s"


def _row(code, case, times, position, velocity, wall, steps, status=""):
    forward, lateral = _means(times, position, velocity)
    window = window_speed(times, position)
    print(f"  {code:<10} {case:<34} forward {forward:+.5f}  lateral {lateral:+.5f}  "
          f"{WINDOW[0]:g}-{WINDOW[1]:g} s {window:.5f} m/s  wall {wall:7.1f} s  steps {steps}"
          f"{_diverged(times, position)}{status}")
    return forward, window, wall


def quick():
    """Both codes over 0.5 s (the ramp), softloco with the file's method (position Verlet)
    and with RK4: the centre of mass's travel and the wall times (compilation included on a first run
    of softloco)."""
    duration, dt = 0.5, 1e-4
    times, com, _, wall_e, steps = pyelastica_snake(dt=dt, final_time=duration)
    print(f"quick: {duration} s of the ramp; centre of mass travel (x, z), m")
    print(f"  PyElastica (dt {dt:g})  {com[-1, 0] - com[0, 0]:+.6e} {com[-1, 2] - com[0, 2]:+.6e}"
          f"  wall {wall_e:.2f} s, {steps} steps")
    for case, segments, settings in (("the file's, Verlet", 50, {}),
                                     ("RK4, 20 segm.", 20, {"method": "rk4", "dt": 1e-3})):
        position, _, wall_s, steps_s, status = softloco_snake(times, segments, **settings)
        print(f"  softloco ({case}) {position[-1, 0] - position[0, 0]:+.6e} "
              f"{position[-1, 2] - position[0, 2]:+.6e}  wall {wall_s:.2f} s, {steps_s} steps, "
              f"{status}")


#: PyElastica's runs: (elements, time step s, damper 1/s): the example's damper (2e-3 1/s),
#: whose runs diverge, and 25 times it (0.05 1/s), which keeps them on the ground
PYELASTICA_CASES = ((50, 1e-4, 2e-3), (50, 5e-5, 2e-3), (50, 1e-4, 0.05), (50, 5e-5, 0.05),
                    (50, 2.5e-5, 0.05), (100, 2.5e-5, 0.05))
#: position Verlet's step at 20 segments: 24 steps per sample of PyElastica's example (0.0166 s
#: apart), 6.92e-4 s, within its bound 2 / omega_max = 7.8e-4 s of the stiffest bending mode
VERLET_DT = 166e-4 / 24
#: softloco's runs: (segments, contact points per segment, v_eps m/s, method, step s)
SOFTLOCO_CASES = ((10, 1, 1e-2, "rk4", 5e-4), (20, 1, 1e-2, "rk4", 5e-4),
                  (20, 1, 1e-2, "rk4", 1e-3), (20, 1, 1e-2, "rk4", 1.1e-3),
                  (20, 1, 1e-2, "verlet", VERLET_DT), (20, 1, 1e-2, "verlet", VERLET_DT / 2),
                  (20, 1, 1e-2, "verlet", VERLET_DT / 4),
                  (20, 1, 3e-3, "rk4", 5e-4), (20, 1, 1e-3, "rk4", 2.5e-4),
                  (20, 3, 1e-2, "rk4", 5e-4), (50, 1, 1e-2, "rk4", 2.5e-4),
                  (50, 1, 1e-2, "verlet", 1.75e-4), (50, 1, 1e-3, "rk4", 1e-4))
#: the runs compared for speed at equal accuracy (about 1.5 % from each code's converged value):
#: PyElastica's example (50 elements, its step 1e-4 s) against softloco's 20 segments at RK4's
#: largest stable step (1e-3 s; 1.1e-3 s is past the stiffest bending mode's bound) and with
#: position Verlet
SPEED_RUNS = ((50, 1e-4, 0.05), (20, 1, 1e-2, "rk4", 1e-3), (20, 1, 1e-2, "verlet", VERLET_DT))


def _softloco_row(times, key):
    segments, gauss, slip, method, dt = key
    position, velocity, wall, steps, status = softloco_snake(times, segments, gauss, slip,
                                                             method=method, dt=dt)
    return _row("softloco", f"{segments} segm., {gauss} pt, v_eps {slip:g}, {method} {dt:.3g}",
                times, position, velocity, wall, steps,
                "" if status == "completed" else f"  {status}")


def _observed_order(values):
    """Order p of convergence of three results at steps h, h/2, h/4 (Richardson)."""
    return float(np.log2(abs(values[0] - values[1]) / abs(values[1] - values[2])))


def full():
    print(f"continuum snake, {FINAL_TIME} s simulated (11.01 periods); forward and lateral: "
          f"PyElastica's post-processing (m/s)")
    times = None
    pyelastica = {}
    for n_elem, dt, damping in PYELASTICA_CASES:
        run_times, com, velocity, wall, steps = pyelastica_snake(n_elem, dt, damping=damping)
        times = run_times if times is None else times
        pyelastica[(n_elem, dt, damping)] = _row(
            "PyElastica", f"{n_elem} elem., dt {dt:g} s, damper {damping:g}", run_times, com,
            velocity, wall, steps)
    for method, dt in (("rk4", 1e-3), ("verlet", VERLET_DT)):    # warm-up (compilation)
        softloco_snake(times[:31], 20, method=method, dt=dt)
    ours = {key: _softloco_row(times, key) for key in SOFTLOCO_CASES}
    verlet = [ours[(20, 1, 1e-2, "verlet", VERLET_DT / 2**k)][0] for k in range(3)]
    print(f"position Verlet, 20 segments: mean forward velocity at dt, dt/2, dt/4 "
          f"{verlet[0]:.8f} {verlet[1]:.8f} {verlet[2]:.8f}, relative changes per halving "
          f"{verlet[0] / verlet[1] - 1.0:+.1e} {verlet[1] / verlet[2] - 1.0:+.1e} (observed "
          f"order {_observed_order(verlet):.2f}; changes below 1e-5 are the floor set by the "
          f"unresolved bending modes)")
    for reference in PYELASTICA_CASES[2:]:
        theirs = pyelastica[reference]
        for key in (*SPEED_RUNS[1:], (50, 1, 1e-2, "rk4", 2.5e-4)):
            mine = ours[key]
            print(f"softloco {key[0]} segm. {key[3]} against PyElastica {reference[0]} elem., dt "
                  f"{reference[1]:g}, damper {reference[2]:g}: mean forward velocity "
                  f"{mine[0] / theirs[0] - 1.0:+.4f}, wall-time ratio {theirs[2] / mine[2]:.1f}")


def speed(rounds, final_time=FINAL_TIME):
    """The runs of :data:`SPEED_RUNS` alternately, ``rounds`` times over ``final_time`` (s):
    each round's mean forward velocities, wall times and their ratios, then the median ratios
    (the machine's load changes between rounds, less within one)."""
    (n_elem, dt, damping), *ours = SPEED_RUNS
    ratios = []
    for k in range(rounds):
        run_times, com, velocity, wall, steps = pyelastica_snake(n_elem, dt, final_time, damping)
        theirs = _row("PyElastica", f"{n_elem} elem., dt {dt:g} s, damper {damping:g}", run_times,
                      com, velocity, wall, steps)
        if k == 0:                                                # warm-up (compilation)
            for key in ours:
                softloco_snake(run_times[:31], key[0], method=key[3], dt=key[4])
        ratios.append([theirs[2] / _softloco_row(run_times, key)[2] for key in ours])
        print(f"  round {k + 1}: wall-time ratio "
              + ", ".join(f"{r:.1f} ({key[3]})" for r, key in zip(ratios[-1], ours, strict=True)),
              flush=True)
    for column, key in enumerate(ours):
        values = [r[column] for r in ratios]
        print(f"speed at equal accuracy, {key[3]} {key[4]:.3g} s: median wall-time ratio "
              f"{np.median(values):.1f} over {rounds} rounds (min {min(values):.1f}, "
              f"max {max(values):.1f})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run (CI)")
    parser.add_argument("--speed", type=int, metavar="ROUNDS",
                        help="only the speed pair, alternately, ROUNDS times")
    args = parser.parse_args()
    if args.quick:
        quick()
    elif args.speed:
        speed(args.speed)
    else:
        full()


if __name__ == "__main__":
    main()
