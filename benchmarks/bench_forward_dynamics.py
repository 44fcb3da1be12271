"""Benchmark softloco's forward dynamics against Pinocchio's ABA on free-floating trees.

For chains and branching trees of revolute joints, and of spherical joints (the multi-DoF path:
softloco's ``ExponentialJoint`` on the three rotations, as in 3-D beam strain joints, against
Pinocchio's ``JointModelSpherical``), on a free-flyer base with random placements and inertias,
each size times, in the same run and after warm-up (Numba compilation):

* ``pin``: ``pin.aba(model, data, q, v, tau)`` (Pinocchio's default LOCAL convention, its
  ``Data`` made once);
* ``softloco``: the public ``softloco.forward_dynamics(model, state, joint_torque=tau)``
  without a workspace: input checks, the compiled kernel, the outputs copied for the caller;
* ``workspace``: the same call with ``workspace=softloco.Workspace(model)`` made once (results
  as views into it, nothing allocated), the counterpart of Pinocchio's ``Data``;
* ``kernel``: ``mixed_dynamics_kernel(..., full_outputs=False)``: the passes the integrators'
  evaluation runs (``softloco.integrate.system.evaluate``, laws and loads aside), with the
  arrays prepared once;
* ``evaluation``: the right-hand side ``softloco.integrate.system.derivative`` that
  ``simulate``'s integrators call (chart, laws, the passes), called in a compiled loop;
* on revolute trees, ``inverse_dynamics(..., base_acceleration=..., workspace=ws)`` against
  ``pin.rnea`` (the same equations once the base acceleration is imposed).

Each time is the best over ``--repeat`` ``timeit`` rounds of a loop long enough to last about
``--min-time`` seconds, divided by the loop length; the three calls are interleaved round by
round so that a load change hits them alike. Before timing, every size checks once that
softloco and Pinocchio agree (a wrong answer is never timed). The table gives microseconds per
call, the ratios softloco/pin, and the log-log slope of time against body count (fit for
n >= 50). Targets: ratio <= 1.0 from 50 bodies on, slope <= 1.1.

``--cpu-time`` times with the thread's CPU clock instead of the wall clock, for a machine
loaded by other work.

``--passes`` prints instead where a call's time goes, per size: the passes run one after the
other in a compiled loop (kinematics, then + body terms, + articulated, + base acceleration,
+ accelerations, + the interbody wrenches), the compiled entry of the public call (input
checks included) in a compiled loop and called from Python, and the public call; for inverse
dynamics with the base acceleration imposed, its two passes (kinematics and ``inverse_pass``)
in a compiled loop and the public inverse call with a workspace. The compiled
loops compile at Numba's level, softloco's own entry at its lower one (``_compile_level``), so
the differences are indications.

Usage::

    python benchmarks/bench_forward_dynamics.py            # 10, 50, 100, 200, 500 bodies
    python benchmarks/bench_forward_dynamics.py --quick    # smoke run (CI)
    python benchmarks/bench_forward_dynamics.py --sizes 50 100 --repeat 9
    python benchmarks/bench_forward_dynamics.py --joint spherical
    python benchmarks/bench_forward_dynamics.py --passes --sizes 2 10 50 --cpu-time
"""

import argparse
import sys
import time
import timeit

import numba
import numpy as np

import softloco
from softloco.dynamics import kernels
from softloco.dynamics.kernels import mixed_dynamics_kernel
from softloco.dynamics.mixed import NO_INERTIA, NO_MODAL_INERTIA, NO_WRENCH, _checked_unloaded
from softloco.integrate.laws import compile_laws
from softloco.integrate.runner import run_system
from softloco.integrate.system import Q_START, derivative, state_size
from softloco.loads.points import compile_point_loads
from softloco.spatial.lie import exp_so3, tangent_so3, tangent_so3_rate

try:
    import pinocchio as pin
except ImportError:  # the comparison needs the test extra; softloco alone is still timed
    pin = None

TOPOLOGIES = ("chain", "branching")
JOINTS = ("revolute", "spherical")
ROTATIONS = np.vstack([np.zeros((3, 3)), np.eye(3)])   # motion basis of a spherical joint
#: Pinocchio's Data holds (nv, nv, nv) second-order derivative tensors: 1.7 GB at 100 spherical
#: bodies, 13 GB at 200, so spherical trees stop at this size
SPHERICAL_MAX_BODIES = 100
FULL_SIZES = (10, 50, 100, 200, 500)
QUICK_SIZES = (10, 50, 100)
AGREEMENT_TOLERANCE = 1e-8


def _rotation(rng):
    """Uniformly random rotation (3, 3) from a normalised Gaussian quaternion (w, x, y, z)."""
    quaternion = rng.normal(size=4)
    w, x, y, z = quaternion / np.linalg.norm(quaternion)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def _inertia(rng):
    mass = rng.uniform(0.1, 2.0)
    a, b, c = rng.uniform(0.05, 0.4, size=3)
    principal = mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = _rotation(rng)
    J = R @ np.diag(principal) @ R.T
    return mass, rng.normal(scale=0.1, size=3), 0.5 * (J + J.T)


def build_models(n, topology, seed=0, joint="revolute"):
    """The same random tree (base + ``n - 1`` bodies on ``joint`` joints) in softloco and in
    Pinocchio.

    Returns ``(softloco model, pin model or None, rng)``. Pinocchio's joint frame is softloco's
    body frame; its free flyer carries the base.
    """
    rng = np.random.default_rng(seed)
    gravity = np.array([0.0, 0.0, -9.81])
    builder = softloco.ModelBuilder(gravity=gravity)
    base = _inertia(rng)
    builder.add_base("b0", softloco.RigidInertia(*base))
    if pin is not None:
        pm = pin.Model()
        pm.gravity = pin.Motion(np.concatenate([gravity, np.zeros(3)]))
        jid = pm.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "j0")
        pm.appendBodyToJoint(jid, pin.Inertia(*base), pin.SE3.Identity())
    for k in range(1, n):
        parent = k - 1 if topology == "chain" else int(rng.integers(0, k))
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        placement = np.eye(4)
        placement[:3, :3] = _rotation(rng)
        placement[:3, 3] = rng.normal(scale=0.3, size=3)
        inertia = _inertia(rng)
        spherical = joint == "spherical"
        builder.add_body(f"b{k}", f"b{parent}",
                         softloco.ExponentialJoint(ROTATIONS) if spherical
                         else softloco.RevoluteJoint(axis),
                         softloco.RigidInertia(*inertia), placement=placement)
        if pin is not None:
            # softloco body k is Pinocchio joint k + 1 (joint 1 is the free flyer)
            jid = pm.addJoint(parent + 1, pin.JointModelSpherical() if spherical
                              else pin.JointModelRevoluteUnaligned(axis),
                              pin.SE3(placement[:3, :3].copy(), placement[:3, 3].copy()), f"j{k}")
            pm.appendBodyToJoint(jid, pin.Inertia(*inertia), pin.SE3.Identity())
    return builder.build(), (pm if pin is not None else None), rng


def random_inputs(model, rng):
    base = np.eye(4)
    base[:3, :3] = _rotation(rng)
    base[:3, 3] = rng.normal(size=3)
    state = softloco.State(base, rng.normal(size=6), rng.uniform(-1.5, 1.5, size=model.nv),
                           rng.normal(size=model.nv))
    return state, rng.normal(size=model.nv)


def _quaternion(R):
    return pin.Quaternion(R.copy()).coeffs()  # scalar-last storage (x, y, z, w)


def pin_configuration(state, joint="revolute"):
    """Pinocchio (q, v) of a softloco state: q = [p, quaternion (x, y, z, w), joints]. A
    spherical joint's exponential coordinates r become the quaternion of exp(r^) and its rates
    the body angular velocity T(r) dr/dt (T the right tangent of SO(3))."""
    if joint == "revolute":
        q_joints, v_joints = state.q, state.dq
    else:
        r, dr = state.q.reshape(-1, 3), state.dq.reshape(-1, 3)
        q_joints = np.concatenate([_quaternion(exp_so3(x)) for x in r])
        v_joints = np.concatenate([tangent_so3(x) @ y for x, y in zip(r, dr, strict=True)])
    q = np.concatenate([state.base_pose[:3, 3], _quaternion(state.base_pose[:3, :3]), q_joints])
    return q, np.concatenate([state.base_twist, v_joints])


def pin_joint_acceleration(state, ddq, joint="revolute"):
    """Pinocchio's joint accelerations of softloco's: for spherical joints the body angular
    acceleration T(r) d2r/dt2 + dT/dt dr/dt."""
    if joint == "revolute":
        return ddq
    r, dr, ddr = (x.reshape(-1, 3) for x in (state.q, state.dq, ddq))
    return np.concatenate([tangent_so3(x) @ z + tangent_so3_rate(x, y)
                           for x, y, z in zip(r, dr, ddr, strict=True)])


def kernel_arguments(model, workspace, state, tau):
    """The arguments of ``mixed_dynamics_kernel`` for forward dynamics with accelerations only,
    as the integrators' evaluation passes them."""
    return (model.data, workspace.data, state.base_pose, state.base_twist, state.q, state.dq,
            workspace.free, workspace.zero_coordinates, tau, False, workspace.zero_twist,
            NO_WRENCH, NO_INERTIA, NO_MODAL_INERTIA, False)


@numba.njit
def _evaluations(system, anchor, y, out, count):
    """``count`` evaluations of the integrators' right-hand side (the compiled loop of a run)."""
    for _ in range(count):
        derivative(system, 0.0, anchor, y, out)


def evaluation_function(model, state, tau):
    """The integrators' right-hand side at ``state`` with constant torques ``tau`` (the run's
    own path: :func:`~softloco.integrate.runner.run_system`), timed in batches inside compiled
    code: passing the run's structures from Python costs about 0.5 ms (nested NamedTuples are
    typed in Python), which a batch of 2000 evaluations makes negligible, as a run's compiled
    step loop does. Returns (function, accelerations it computes)."""
    torques = {}
    for name in model.joint_names:
        block = model.joint_slice(name)
        for k in range(block.stop - block.start):
            if tau[block.start + k] != 0.0:
                torques[name if block.stop - block.start == 1 else f"{name}[{k}]"] = float(
                    tau[block.start + k])
    compiled = compile_laws(model, torques=torques)
    point_loads, _, _ = compile_point_loads(model, ())
    system = run_system(model, compiled, point_loads, False, False)
    y = np.zeros(state_size(system))
    y[6:12] = state.base_twist
    y[Q_START:Q_START + model.nq] = state.q
    y[Q_START + model.nq:Q_START + model.nq + model.nv] = state.dq
    out = np.empty_like(y)
    anchor = np.ascontiguousarray(state.base_pose)
    _evaluations(system, anchor, y, out, 1)
    accelerations = np.concatenate([out[6:12], out[Q_START + model.nq:]]).copy()
    batch = 2000

    def evaluations():
        _evaluations(system, anchor, y, out, batch)

    evaluations.batch = batch
    return evaluations, accelerations


#: the clock of the timings: wall time, or with ``--cpu-time`` this thread's CPU time (on a
#: machine loaded by other work, the time the process waits for a core is left out)
CLOCK = {"timer": time.perf_counter}


def best_times(functions, repeat, min_time):
    """Best seconds per call of each function, over ``repeat`` rounds.

    Each function gets a loop count lasting about ``min_time`` s; the rounds interleave the
    functions (one loop of each per round), so a load change on the machine hits all of them
    alike and the ratios stay meaningful.
    """
    timers, numbers = {}, {}
    for name, function in functions.items():
        timer = timeit.Timer(function, timer=CLOCK["timer"])
        number = 1
        while True:
            elapsed = timer.timeit(number)
            if elapsed >= min_time:
                break
            number = max(number * 2, int(number * min_time / max(elapsed, 1e-9)) + 1)
        timers[name], numbers[name] = timer, number
    best = dict.fromkeys(functions, float("inf"))
    for _ in range(repeat):
        for name, timer in timers.items():
            best[name] = min(best[name], timer.timeit(numbers[name]) / numbers[name])
    return best


def dense_solution(pm, data, q, v, tau):
    """Accelerations (6 + nv,) solving Pinocchio's joint-space equations densely, and the mass
    matrix's condition number. The mass matrix is built from ``rnea`` by unit accelerations:
    ``crba`` assumes every subtree's velocities contiguous (joints added depth-first), which
    the random branching trees here are not."""
    zero = np.zeros(pm.nv)
    rest = pin.rnea(pm, data, q, zero, zero)
    M = np.column_stack([pin.rnea(pm, data, q, zero, unit) - rest for unit in np.eye(pm.nv)])
    M = 0.5 * (M + M.T)
    return np.linalg.solve(M, tau - pin.rnea(pm, data, q, v, zero)), np.linalg.cond(M)


def relative_error(value, reference):
    return np.linalg.norm(value - reference) / np.linalg.norm(reference)


def run_case(n, topology, repeat, min_time, joint="revolute"):
    model, pm, rng = build_models(n, topology, seed=n + (0 if topology == "chain" else 7919),
                                  joint=joint)
    state, tau = random_inputs(model, rng)
    if joint == "spherical":       # zero joint torques: the same in both codes' coordinates
        tau = np.zeros(model.nv)
    ws = softloco.Workspace(model)
    kernel_ws = softloco.Workspace(model)
    args = kernel_arguments(model, kernel_ws, state, tau)
    evaluations, evaluated = evaluation_function(model, state, tau)

    def public():
        return softloco.forward_dynamics(model, state, joint_torque=tau)

    def with_workspace():
        return softloco.forward_dynamics(model, state, joint_torque=tau, workspace=ws)

    def kernel():
        mixed_dynamics_kernel(*args)

    result = public()                          # warm-up (compilation on the very first call)
    with_workspace()
    kernel()
    row = {"n": n, "topology": topology, "joint": joint}
    # the three softloco paths compute exactly the same accelerations
    for other in (ws.result, kernel_ws.result):
        if not (np.array_equal(other.base_acceleration, result.base_acceleration)
                and np.array_equal(other.joint_acceleration, result.joint_acceleration)):
            raise SystemExit(f"softloco's paths disagree ({topology}, {n} bodies)")
    computed = np.concatenate([result.base_acceleration, result.joint_acceleration])
    if relative_error(evaluated, computed) > 1e-12:
        raise SystemExit(f"the integrators' evaluation disagrees ({topology}, {n} bodies): "
                         f"{relative_error(evaluated, computed):.1e}")
    if pm is not None:
        data = pm.createData()
        q, v = pin_configuration(state, joint)
        tau_pin = np.concatenate([np.zeros(6), tau])
        ddq_pin = pin.aba(pm, data, q, v, tau_pin)
        tolerance = AGREEMENT_TOLERANCE
        if joint == "spherical":
            # Pinocchio's aba loses its digits on long spherical chains (printed below): the
            # reference is its rnea equations, solved densely
            reference, cond = dense_solution(pm, data, q, v, tau_pin)
            row["err_pin_aba"] = relative_error(ddq_pin, reference)
            tolerance = max(tolerance, 1e3 * np.finfo(float).eps * cond)
            ddq_pin = reference
        row["err_base"] = relative_error(result.base_acceleration, ddq_pin[:6])
        row["err_joint"] = relative_error(
            pin_joint_acceleration(state, result.joint_acceleration, joint), ddq_pin[6:])
        if max(row["err_base"], row["err_joint"]) > tolerance:
            raise SystemExit(
                f"softloco and Pinocchio disagree on {joint} {topology} of {n} bodies: relative error "
                f"base {row['err_base']:.2e}, joints {row['err_joint']:.2e}"
            )
        functions = {"pin": lambda: pin.aba(pm, data, q, v, tau_pin)}
        if joint == "revolute":
            functions.update(inverse_timings(model, pm, state, rng, row))
    else:
        functions = {}
    functions.update(softloco=public, workspace=with_workspace, kernel=kernel,
                     evaluation=evaluations)
    row.update(best_times(functions, repeat, min_time))
    row["evaluation"] /= evaluations.batch
    return row


def inverse_timings(model, pm, state, rng, row):
    """Inverse dynamics with the base acceleration imposed, with a workspace, against
    ``pin.rnea`` (the same equations: the wrench driving the base and the joint torques),
    checked once; returns the two functions to time."""
    acceleration = rng.normal(size=6 + model.nv)
    ws = softloco.Workspace(model)
    data = pm.createData()
    q, v = pin_configuration(state)

    def inverse():
        return softloco.inverse_dynamics(model, state, joint_acceleration=acceleration[6:],
                                         base_acceleration=acceleration[:6], workspace=ws)

    result = inverse()
    reference = pin.rnea(pm, data, q, v, acceleration)
    ours = np.concatenate([result.body_wrench[0], result.joint_torque])
    row["err_inverse"] = relative_error(ours, reference)
    if row["err_inverse"] > AGREEMENT_TOLERANCE:
        raise SystemExit(f"softloco's inverse dynamics and pin.rnea disagree ({model.nb} bodies):"
                         f" relative error {row['err_inverse']:.2e}")
    return {"rnea": lambda: pin.rnea(pm, data, q, v, acceleration), "inverse": inverse}


#: the cumulative stages of ``--passes``
STAGES = ("kinematics", "+body terms", "+articulated", "+base", "+accelerations", "+wrenches")


@numba.njit
def _passes(count, stage, model, ws, base_pose, base_twist, q, dq, free, zeros, tau):
    """``count`` runs of the first ``stage + 1`` passes of forward dynamics (STAGES)."""
    for _ in range(count):
        kernels.kinematics_pass(model, ws, base_pose, base_twist, q, dq)
        if stage >= 1:
            kernels.body_terms_pass(model, ws, q, dq, tau, NO_WRENCH, NO_INERTIA,
                                    NO_MODAL_INERTIA)
        if stage >= 2:
            kernels.articulated_pass(model, ws, q, dq, free, zeros, tau)
        if stage >= 3:
            kernels.base_acceleration_pass(ws, False, ws.zero_twist)
        if stage >= 4:
            kernels.acceleration_pass(model, ws, q, dq, free, zeros, tau, stage >= 5)


@numba.njit
def _inverse_passes(count, model, ws, base_pose, base_twist, q, dq, ddq, base_ddq):
    """``count`` runs of the inverse dynamics' two passes (kinematics, then the recursive
    Newton-Euler pass), every output written, as the public inverse call runs them."""
    for _ in range(count):
        kernels.kinematics_pass(model, ws, base_pose, base_twist, q, dq)
        kernels.inverse_pass(model, ws, q, dq, ddq, base_ddq, NO_WRENCH, NO_INERTIA, True)


@numba.njit
def _entries(count, address, base_pose, base_twist, q, dq, tau, zero_twist):
    """``count`` calls of the public forward call's compiled entry (checks included)."""
    for _ in range(count):
        _checked_unloaded(address, base_pose, base_twist, q, dq, False, tau, False, zero_twist)


def pass_costs(n, joint, repeat, min_time):
    """Microseconds of each stage of a forward-dynamics call (``--passes``) on a chain."""
    model, _, rng = build_models(n, "chain", seed=n, joint=joint)
    state, tau = random_inputs(model, rng)
    ws = softloco.Workspace(model)
    arrays = (state.base_pose, state.base_twist, state.q, state.dq)
    loop = 200

    def stage_function(stage):
        return lambda: _passes(loop, stage, model.data, ws.data, *arrays, ws.free,
                               ws.zero_coordinates, tau)

    functions = {name: stage_function(k) for k, name in enumerate(STAGES)}
    functions["entry, compiled loop"] = lambda: _entries(loop, ws.address, *arrays, tau,
                                                         ws.zero_twist)
    acceleration = rng.normal(size=6 + model.nv)
    ddq, base_ddq = acceleration[6:], acceleration[:6]
    functions["inverse: kinematics + Newton-Euler pass"] = lambda: _inverse_passes(
        loop, model.data, ws.data, *arrays, ddq, base_ddq)
    times = best_times(functions, repeat, min_time)
    times = {name: value / loop for name, value in times.items()}
    times.update(best_times({
        "entry from Python": lambda: _checked_unloaded(ws.address, *arrays, False, tau, False,
                                                       ws.zero_twist),
        "public call": lambda: softloco.forward_dynamics(model, state, joint_torque=tau,
                                                         workspace=ws),
        "public inverse call": lambda: softloco.inverse_dynamics(
            model, state, joint_acceleration=ddq, base_acceleration=base_ddq, workspace=ws)},
        repeat, min_time))
    return times


def print_pass_costs(sizes, joints, repeat, min_time):
    for joint in joints:
        for n in sorted(sizes):
            times = pass_costs(n, joint, repeat, min_time)
            print(f"{joint} chain, {n} bodies (us): " + ", ".join(
                f"{name} {value * 1e6:.3f}" for name, value in times.items()))


def slope(rows, key, n_min=50):
    points = [(r["n"], r[key]) for r in rows if r["n"] >= n_min and key in r]
    if len(points) < 2:
        return float("nan")
    n, t = np.array(points, dtype=float).T
    return float(np.polyfit(np.log(n), np.log(t), 1)[0])


def cost_per_joint(rows, key="kernel"):
    """Seconds per added joint: the least-squares slope of ``key``'s time against body count
    (NaN with fewer than two sizes)."""
    if len(rows) < 2:
        return float("nan")
    n, t = np.array([(r["n"], r[key]) for r in rows], dtype=float).T
    return float(np.polyfit(n, t, 1)[0])


def print_table(rows):
    has_pin = all("pin" in r for r in rows)
    header = (f"{'bodies':>6} {'joint':>9} {'topology':>9} {'pin us':>9} {'softloco us':>12} "
              f"{'ratio':>6} {'workspace us':>13} {'ratio':>6} {'kernel us':>10} {'ratio':>6} "
              f"{'evaluation us':>14} {'ratio':>6} {'rel err':>8}")
    print(header)
    print("-" * len(header))
    for r in rows:
        pin_us = f"{r['pin'] * 1e6:9.2f}" if has_pin else f"{'n/a':>9}"
        ratio = f"{r['softloco'] / r['pin']:6.2f}" if has_pin else f"{'n/a':>6}"
        wratio = f"{r['workspace'] / r['pin']:6.2f}" if has_pin else f"{'n/a':>6}"
        kratio = f"{r['kernel'] / r['pin']:6.2f}" if has_pin else f"{'n/a':>6}"
        eratio = f"{r['evaluation'] / r['pin']:6.2f}" if has_pin else f"{'n/a':>6}"
        err = f"{max(r['err_base'], r['err_joint']):8.1e}" if has_pin else f"{'n/a':>8}"
        print(f"{r['n']:6d} {r['joint']:>9} {r['topology']:>9} {pin_us} {r['softloco'] * 1e6:12.2f} {ratio} "
              f"{r['workspace'] * 1e6:13.2f} {wratio} {r['kernel'] * 1e6:10.2f} {kratio} "
              f"{r['evaluation'] * 1e6:14.2f} {eratio} {err}")
    inverse = [r for r in rows if "inverse" in r]
    if inverse:
        print("\ninverse dynamics (base acceleration imposed) with a workspace against pin.rnea:")
        for r in inverse:
            print(f"  {r['n']:4d} {r['topology']:>9}: rnea {r['rnea'] * 1e6:8.2f} us, softloco "
                  f"{r['inverse'] * 1e6:8.2f} us, ratio {r['inverse'] / r['rnea']:5.2f}, "
                  f"rel err {r['err_inverse']:.1e}")
    wrong = [r for r in rows if "err_pin_aba" in r]
    if wrong:
        print("\nPinocchio's aba on spherical trees, relative error against its own dense solve "
              "(softloco's 'rel err' is against that solve):")
        for r in wrong:
            print(f"  {r['n']:4d} bodies, {r['topology']}: {r['err_pin_aba']:.1e}")
    per_joint = {(r["joint"], r["topology"]): cost_per_joint(
        [x for x in rows if (x["joint"], x["topology"]) == (r["joint"], r["topology"])])
        for r in rows}
    print("\nkernel time per joint (least-squares slope of time against bodies):")
    for (joint, topology), cost in sorted(per_joint.items()):
        revolute = per_joint.get(("revolute", topology), float("nan"))
        print(f"  {joint:>9} {topology:>9}: {cost * 1e6:6.3f} us per joint, "
              f"{cost / revolute:4.2f} x a revolute joint (target for 3-DoF joints: <= 2)")
    print()
    print("log-log slope of time against bodies (n >= 50):")
    groups = sorted({(r["joint"], r["topology"]) for r in rows})
    for joint, topology in groups:
        sub = [r for r in rows if r["topology"] == topology and r["joint"] == joint]
        parts = [f"{key} {slope(sub, key):.3f}"
                 for key in ("pin", "softloco", "workspace", "kernel", "evaluation")
                 if has_pin or key != "pin"]
        print(f"  {joint:>9} {topology:>9}: " + ", ".join(parts))
    if has_pin:
        big = [r for r in rows if r["n"] >= 50]
        small = [r for r in rows if r["n"] < 50]

        def worst(key, subset):
            return max((r[key] / r["pin"] for r in subset), default=float("nan"))

        worst_slope = max(slope([r for r in rows if (r["joint"], r["topology"]) == g], k)
                          for g in groups for k in ("softloco", "workspace", "kernel", "evaluation"))
        print()
        print(f"targets: public call with a workspace <= 1.0 from 50 bodies -> worst "
              f"{worst('workspace', big):.2f}, <= 1.5 below -> worst "
              f"{worst('workspace', small):.2f}; evaluation path <= 0.9 from 50 bodies -> worst "
              f"{worst('evaluation', big):.2f} (its dynamics passes alone {worst('kernel', big):.2f})"
              f"; without a workspace, worst {worst('softloco', big):.2f}"
              f"; slope <= 1.1 -> worst {worst_slope:.3f}")
        big_inverse = [r for r in big if "inverse" in r]
        if big_inverse:
            print(f"inverse dynamics with a workspace against rnea from 50 bodies -> worst "
                  f"{max(r['inverse'] / r['rnea'] for r in big_inverse):.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: sizes 10 50 100, 3 repeats, short loops")
    parser.add_argument("--sizes", type=int, nargs="+", help="body counts (base included)")
    parser.add_argument("--repeat", type=int, help="timeit repeats, best kept (default 7)")
    parser.add_argument("--cpu-time", action="store_true",
                        help="time with the thread's CPU clock (a loaded machine)")
    parser.add_argument("--min-time", type=float,
                        help="seconds per timing loop (default 0.05, quick 0.005)")
    parser.add_argument("--topology", choices=TOPOLOGIES, nargs="+", default=list(TOPOLOGIES))
    parser.add_argument("--joint", choices=JOINTS, nargs="+", default=list(JOINTS),
                        help="joint kinds (spherical: the multi-DoF path)")
    parser.add_argument("--passes", action="store_true",
                        help="where a forward call's time goes, pass by pass (chains)")
    args = parser.parse_args(argv)
    sizes = args.sizes or (QUICK_SIZES if args.quick else FULL_SIZES)
    repeat = args.repeat or (3 if args.quick else 7)
    min_time = args.min_time or (0.005 if args.quick else 0.05)
    if args.cpu_time:
        CLOCK["timer"] = time.thread_time
    if min(sizes) < 2:
        parser.error("--sizes must be >= 2 (a base and at least one jointed body)")

    print(f"softloco {softloco.__version__}, "
          + (f"pinocchio {pin.__version__}" if pin is not None else "pinocchio not installed")
          + f"; best of {repeat} repeats; numpy {np.__version__}; python {sys.version.split()[0]}")
    start = time.perf_counter()
    if args.passes:
        print_pass_costs(sizes, args.joint, repeat, min_time)
        return 0
    rows = [run_case(n, topology, repeat, min_time, joint)
            for joint in args.joint for topology in args.topology for n in sorted(sizes)
            if joint == "revolute" or n <= SPHERICAL_MAX_BODIES]
    print_table(rows)
    print(f"\n(total {time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
