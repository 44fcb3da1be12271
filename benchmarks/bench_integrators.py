"""Benchmark softloco's integrators against PyElastica and against a published MATLAB timing.

1. Stiff cantilever, free vibration (E = 1 GPa, 50 elements, L = 1 m, r = 1 cm, rho = 1000):
   PyElastica (position Verlet at dt = 1e-5 s, the step its stability needs here) and softloco
   (planar geometrically exact chain of 50 segments, Radau and DOP853) from the same initial
   velocity field, the first Euler-Bernoulli cantilever mode. Accuracy is the tip deflection
   against the exact small-amplitude solution ``w(l, t) = V0 / omega_1 phi(l) sin(omega_1 t)``
   (max error over the run / amplitude). softloco runs the loosest tolerance of a ladder whose
   error is at most PyElastica's, so the two are compared at equal accuracy; both are timed in
   this run after warm-up (Numba compilation excluded). Target: ratio >= 10.
2. Free-floating "flying" Cosserat rod with 15 degrees of freedom (a base segment and three
   strain joints of 3 rotational strains each) over 7 s of simulated time, thrown spinning
   under gravity (SoRoSim's published case: 7 s in about 1 s with ode45 at its default
   tolerances, rtol 1e-3 and atol 1e-6, which the first row uses too). Target: < 0.2 s.
   A row at rtol 1e-6 shows that the steps follow the dynamics, not round-off.
3. Damped 3-D rod (a clamped 0.4 m rod of 4 x 2 mm elliptic section, inextensible Kirchhoff
   strains, viscous damping, gravity) of 16, 32 and 64 segments over 0.1 s with Radau IIA at
   rtol 1e-6: steps, evaluations and wall time. Multi-DoF strain joints once lost their digits
   in long chains and the integrators chased the noise (14,000 Radau steps at 16 segments);
   the step count should now grow only as the rod's stiffest modes do.

Usage::

    python benchmarks/bench_integrators.py           # full
    python benchmarks/bench_integrators.py --quick   # smoke run (CI): shorter runs

PyElastica is the ``bench`` extra (``pip install -e ".[bench]"``); without it, part 1 times
softloco alone.
"""

import argparse
import time

import numpy as np

import softloco

try:
    import elastica as ea
except ImportError:
    ea = None

LENGTH, RADIUS, DENSITY, YOUNG = 1.0, 0.01, 1000.0, 1e9
BETA_L = 1.875104068711961
PE_DT = 1e-5
TOLERANCES = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6)


def mode_shape(x):
    """First clamped-free Euler-Bernoulli mode phi(x) and phi'(x), phi(l) = 2."""
    b = BETA_L / LENGTH
    sigma = (np.cosh(BETA_L) + np.cos(BETA_L)) / (np.sinh(BETA_L) + np.sin(BETA_L))
    phi = np.cosh(b * x) - np.cos(b * x) - sigma * (np.sinh(b * x) - np.sin(b * x))
    dphi = b * (np.sinh(b * x) + np.sin(b * x) - sigma * (np.cosh(b * x) - np.cos(b * x)))
    return phi, dphi


def beam_constants():
    area, second_moment = np.pi * RADIUS**2, np.pi * RADIUS**4 / 4
    EI, mu = YOUNG * second_moment, DENSITY * area
    return EI, mu, BETA_L**2 * np.sqrt(EI / (mu * LENGTH**4)), second_moment


def exact_tip(times, v0):
    """Exact small-amplitude tip deflection (m) for the initial velocity v0 phi(x)."""
    omega = beam_constants()[2]
    return v0 / omega * mode_shape(LENGTH)[0] * np.sin(omega * times)


def tip_error(tip, times, v0):
    exact = exact_tip(times, v0)
    return np.abs(tip - exact).max() / np.abs(exact).max()


def softloco_cantilever(segments):
    """Chain of rigid segments on revolute joints (stiffness EI/h, root 2 EI/h at the clamp)."""
    EI, mu, _, second_moment = beam_constants()
    h = LENGTH / segments
    m = mu * h
    rotary = DENSITY * second_moment * h
    inertia = np.diag([2 * rotary, m * h * h / 12 + rotary, m * h * h / 12 + rotary])
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    parent = "clamp"
    for j in range(segments):
        joint = softloco.RevoluteJoint((0, 0, 1), stiffness=(2.0 if j == 0 else 1.0) * EI / h)
        parent = b.add_body(f"s{j}", parent, joint,
                            softloco.RigidInertia(m, com=(h / 2, 0, 0), rotational_inertia=inertia),
                            placement=softloco.translation((0.0 if j == 0 else h, 0, 0)))
    return b.build()


def run_softloco(model, v0, duration, samples, method, rtol):
    """Tip deflection (samples,) and wall time of one softloco run."""
    segments = model.nv
    h = LENGTH / segments
    mids = (np.arange(segments) + 0.5) * h
    rate = v0 * mode_shape(mids)[1]                     # absolute segment rotation rates
    dq = np.diff(rate, prepend=0.0)
    state = softloco.State(np.eye(4), np.zeros(6), np.zeros(segments), dq)
    start = time.perf_counter()
    trajectory = softloco.simulate(model, state, duration, method=method, rtol=rtol,
                                   atol=rtol * 1e-3, fixed_base=True, samples=samples,
                                   progress=False)
    elapsed = time.perf_counter() - start
    angles = np.cumsum(trajectory.q, axis=1)
    return h * np.sin(angles).sum(axis=1), elapsed, trajectory.statistics


def run_pyelastica(v0, duration, samples, segments):
    """Tip deflection (samples,) and wall time of PyElastica at dt = PE_DT."""
    class Simulator(ea.BaseSystemCollection, ea.Constraints):
        pass

    simulator = Simulator()
    rod = ea.CosseratRod.straight_rod(
        segments, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), LENGTH,
        RADIUS, DENSITY, youngs_modulus=YOUNG, shear_modulus=YOUNG / 3.0)
    simulator.append(rod)
    simulator.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,),
                                   constrained_director_idx=(0,))
    nodes = np.linspace(0.0, LENGTH, segments + 1)
    mids = 0.5 * (nodes[1:] + nodes[:-1])
    rod.velocity_collection[1, :] = v0 * mode_shape(nodes)[0]
    world_rate = np.zeros((3, segments))
    world_rate[2] = v0 * mode_shape(mids)[1]
    rod.omega_collection[:] = np.einsum("ijk,jk->ik", rod.director_collection, world_rate)
    simulator.finalize()
    stepper = ea.PositionVerlet()
    steps_per_sample = int(round(duration / (samples - 1) / PE_DT))
    tip = [rod.position_collection[1, -1]]
    t = 0.0
    start = time.perf_counter()
    for _ in range(samples - 1):
        for _ in range(steps_per_sample):
            t = stepper.step(simulator, t, PE_DT)
        tip.append(rod.position_collection[1, -1])
    return np.array(tip), time.perf_counter() - start


def cantilever_benchmark(quick):
    EI, mu, omega, _ = beam_constants()
    period = 2 * np.pi / omega
    duration = (0.25 if quick else 1.0) * period
    duration = round(duration / PE_DT / 20) * 20 * PE_DT
    samples = 21
    v0 = 1e-3 * LENGTH * omega / 2          # tip amplitude 1 mm (linear regime)
    times = np.linspace(0.0, duration, samples)
    model = softloco_cantilever(50)
    print(f"stiff cantilever: E = {YOUNG:g} Pa, 50 elements, omega_1 = {omega:.3f} rad/s, "
          f"{duration:.4f} s simulated")
    run_softloco(model, v0, duration / 10, 3, "radau", 1e-3)   # warm-up (compilation)
    rows = []
    target = None
    if ea is not None:
        run_pyelastica(v0, 20 * PE_DT, 3, 50)                  # warm-up
        tip, elapsed = run_pyelastica(v0, duration, samples, 50)
        target = tip_error(tip, times, v0)
        rows.append(("pyelastica", f"dt={PE_DT:g}", int(round(duration / PE_DT)), elapsed,
                     target))
    best = {}
    for method in ("radau", "dop853"):
        for rtol in TOLERANCES:
            tip, elapsed, stats = run_softloco(model, v0, duration, samples, method, rtol)
            error = tip_error(tip, times, v0)
            rows.append((f"softloco {method}", f"rtol={rtol:g}", stats.steps, elapsed, error))
            if target is None or error <= target:
                best[method] = (elapsed, error, rtol)
                break
            if method == "dop853":
                break   # stability-bound: tighter tolerances cost more, not less
    print(f"  {'code':<18}{'setting':<14}{'steps':>8}{'wall [s]':>11}{'tip error':>12}")
    for code, setting, steps, elapsed, error in rows:
        print(f"  {code:<18}{setting:<14}{steps:>8}{elapsed:>11.4f}{error:>12.3e}")
    if target is not None and "radau" in best:
        pe_time = rows[0][3]
        ratio = pe_time / best["radau"][0]
        print(f"  ratio PyElastica / softloco radau at equal tip accuracy "
              f"(rtol {best['radau'][2]:g}): {ratio:.1f}x (target >= 10)")
    else:
        print("  no equal-accuracy ratio (PyElastica missing or no tolerance reached it)")


def flying_rod():
    """Base segment + 3 segments on 3-DoF rotational strain joints: 6 + 9 = 15 DoF."""
    length, radius, density, young = 0.4, 0.01, 1000.0, 1e6
    segments = 4
    h = length / segments
    second_moment = np.pi * radius**4 / 4
    m = density * np.pi * radius**2 * h
    inertia = np.diag([2 * density * second_moment * h, m * h * h / 12, m * h * h / 12])
    bending, torsion = young * second_moment / h, young / 3.0 * 2 * second_moment / h
    basis = np.zeros((6, 3))
    basis[3:, :] = np.eye(3)
    stiffness = np.diag([torsion, bending, bending])
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, -9.81))
    body = softloco.RigidInertia(m, com=(h / 2, 0, 0), rotational_inertia=inertia)
    parent = b.add_base("s0", body)
    for j in range(1, segments):
        joint = softloco.ExponentialJoint(basis, stiffness=stiffness, damping=stiffness * 1e-3)
        parent = b.add_body(f"s{j}", parent, joint, body, placement=softloco.translation((h, 0, 0)))
    return b.build()


def flying_rod_benchmark(quick):
    model = flying_rod()
    dof = 6 + model.nv
    duration = 1.0 if quick else 7.0
    rng = np.random.default_rng(1)
    state = softloco.State(np.eye(4), np.array([1.0, 0.0, 3.0, 2.0, 5.0, 1.0]),
                           rng.normal(0, 0.1, model.nq), rng.normal(0, 1.0, model.nv))
    softloco.simulate(model, state, 0.01, progress=False)   # warm-up
    print(f"flying Cosserat rod: {dof} DoF, {duration:g} s simulated (ode45's defaults are "
          f"rtol 1e-3, atol 1e-6)")
    for method, rtol, atol in (("dopri5", 1e-3, 1e-6), ("dop853", 1e-3, 1e-6),
                               ("dop853", 1e-6, 1e-9)):
        start = time.perf_counter()
        trajectory = softloco.simulate(model, state, duration, method=method, rtol=rtol,
                                       atol=atol, samples=141, progress=False)
        elapsed = time.perf_counter() - start
        print(f"  {method:<7} rtol {rtol:g}: {elapsed:.4f} s wall, {trajectory.statistics.steps} steps, "
              f"{trajectory.statistics.rhs_evaluations} evaluations; SoRoSim (ode45, ~1 s for "
              f"7 s) / softloco: {duration / 7.0 / elapsed:.0f}x (target: < 0.2 s for 7 s)")


def damped_rod(segments):
    """A clamped 3-D rod (0.4 m, 4 x 2 mm elliptic section) on inextensible Kirchhoff strain
    joints (3 rotational strains each), damped, under gravity."""
    from softloco.bodies import Beam, EllipticSection, GeometricallyExact

    b = softloco.ModelBuilder(gravity=(0.0, 0.0, -9.81))
    b.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_beam("rod", Beam(0.4, EllipticSection(4e-3, 2e-3), 1200.0, young_modulus=5e7,
                           shear_modulus=2e6, damping=(0, 0, 0, 2e-7, 2e-6, 5e-7),
                           strains="inextensible-kirchhoff"),
               parent="clamp", discretization=GeometricallyExact(segments=segments))
    return b.build()


def damped_rod_benchmark(quick):
    duration = 0.02 if quick else 0.1
    print(f"damped 3-D rod, clamped, {duration:g} s simulated, Radau IIA rtol 1e-6:")
    for segments in (16,) if quick else (16, 32, 64):
        model = damped_rod(segments)
        rng = np.random.default_rng(segments)
        state = softloco.State(np.eye(4), np.zeros(6), rng.normal(0, 0.5, model.nq),
                               rng.normal(0, 0.5, model.nv))
        softloco.simulate(model, state, 1e-4, method="radau", fixed_base=True, progress=False)
        start = time.perf_counter()
        trajectory = softloco.simulate(model, state, duration, method="radau", rtol=1e-6,
                                       fixed_base=True, progress=False)
        elapsed = time.perf_counter() - start
        print(f"  {segments:3d} segments ({model.nv} DoF): {trajectory.statistics.steps} steps, "
              f"{trajectory.statistics.rhs_evaluations} evaluations, {elapsed:.3f} s wall")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run of a few seconds")
    args = parser.parse_args()
    cantilever_benchmark(args.quick)
    flying_rod_benchmark(args.quick)
    damped_rod_benchmark(args.quick)


if __name__ == "__main__":
    main()
