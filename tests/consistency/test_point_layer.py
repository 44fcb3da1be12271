"""The material-point layer (:mod:`softloco.model.points`, :mod:`softloco.dynamics.points`)
checked against references that do not use its own formulas.

1. Point frames and kinematics. The point poses are rebuilt here from their definitions (Gauss
   rules from numpy, the modal sections ``[[exp((Phi_r r)^), X e1 + Phi_d r], [0, 1]]`` from
   the modal basis); the point twists are the central differences of the SE(3) logarithm of
   the point poses along the state's velocity; the velocity part of the point accelerations
   (the bias ``c``) is the difference between the point acceleration along a path with zero
   base acceleration (body frame) and zero ``q_ddot`` and ``Ad(h)^-1`` times the carrying
   body's acceleration along the same path (both by finite differences).
2. Projection by virtual power: ``sum_b W_b . eta_b + Q . dq = sum_i w_i (F_i - M_i c_i) . eta_i``
   for any virtual velocities at the configuration.
3. Added-inertia blocks by kinetic energy: ``sum_i w_i eta_i^T M_i eta_i`` against the
   quadratic form of the projected body and modal blocks.
4. Dynamics: adding, through the layer, a density equal to a beam's own section inertia must
   give the accelerations of the same model with the beam's density doubled (both a
   floating-frame body, through the kernel's ``added_modal_inertia`` path, and geometrically
   exact beams).
"""

import dataclasses
from functools import cache

import numpy as np
import pytest
import scipy.linalg
from scipy.spatial.transform import Rotation

import softloco
from softloco.bodies import Beam, CircularSection, EllipticSection, GeometricallyExact
from softloco.bodies.ffa import FloatingFrame, section_inertia_density
from softloco.bodies.modes import CantileverModes
from softloco.dynamics.points import new_point_motion, point_kinematics, project_point_loads
from softloco.model.points import ElongatedBody, LiftingSurface, PointCloud
from softloco.scenarios import dead_fish_kvs, mav_hovering
from softloco.spatial.lie import log_se3

# --------------------------------------------------------------------------------------------
# Independent spatial algebra (twists [v; w], wrenches [f; m])
# --------------------------------------------------------------------------------------------


def hat3(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def hat6(xi):
    out = np.zeros((4, 4))
    out[:3, :3], out[:3, 3] = hat3(xi[3:]), xi[:3]
    return out


def expm6(xi):
    return scipy.linalg.expm(hat6(xi))


def ad(xi):
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = hat3(xi[3:])
    out[:3, 3:] = hat3(xi[:3])
    return out


def Ad_inv(g):
    """Ad(g)^-1 (6, 6): a twist of the frame g's parent, expressed in the frame g."""
    R, p = g[:3, :3], g[:3, 3]
    out = np.zeros((6, 6))
    out[:3, :3] = out[3:, 3:] = R.T
    out[:3, 3:] = -R.T @ hat3(p)
    return out


def pose(R=None, p=(0.0, 0.0, 0.0)):
    g = np.eye(4)
    if R is not None:
        g[:3, :3] = R
    g[:3, 3] = p
    return g


def rotation(axis, angle):
    return Rotation.from_rotvec(angle * np.asarray(axis, dtype=float)).as_matrix()


def random_spd(rng, n, scale=1.0):
    """(n, 6, 6) random symmetric positive definite matrices."""
    B = rng.normal(size=(n, 6, 6))
    return scale * (np.einsum("nab,ncb->nac", B, B) + 0.5 * np.eye(6))


# --------------------------------------------------------------------------------------------
# Models
# --------------------------------------------------------------------------------------------

ARM_LENGTH, FIN_LENGTH, TAIL_LENGTH = 0.3, 0.15, 0.2
ARM = Beam(ARM_LENGTH, CircularSection(6e-3), 1100.0, young_modulus=2e6, shear_modulus=8e5,
           strains="reissner")
FIN = Beam(FIN_LENGTH, EllipticSection(5e-3, 2e-3), 900.0, young_modulus=1e6,
           shear_modulus=4e5, strains="kirchhoff")
TAIL = Beam(TAIL_LENGTH, EllipticSection(lambda X: 8e-3 - 20e-3 * X, 4e-3), 1050.0,
            young_modulus=1e6, shear_modulus=4e5, strains="reissner")

CLOUD_ROTATIONS = Rotation.random(4, random_state=np.random.default_rng(7)).as_matrix()
CLOUD = PointCloud(positions=[[0.01, 0.0, 0.0], [0.0, 0.02, -0.01], [-0.03, 0.01, 0.02],
                              [0.02, -0.02, 0.01]],
                   weights=[0.5, 1.0, 2.0, 0.25], frames=CLOUD_ROTATIONS)
PADDLE_FRAME = pose(rotation((0.0, 1.0, 1.0) / np.sqrt(2.0), 0.8), (0.01, -0.02, 0.005))
PADDLE = LiftingSurface(0.08, 0.02, frame=PADDLE_FRAME, points=3, intervals=2)
HULL_FRAME = pose(rotation((0.0, 0.0, 1.0), 0.4), (-0.01, 0.0, 0.01))
HULL = ElongatedBody(0.05, frame=HULL_FRAME, points=2, intervals=3)
BASE_FRAME = pose(rotation((1.0, 0.0, 0.0), 0.5), (0.0, 0.01, 0.0))
BASE_LINE = ElongatedBody(0.04, frame=BASE_FRAME, points=2)


@cache
def zoo_model():
    """Every kind of point set: a rigid base (elongated body); a hub on a revolute joint with a point cloud;
    the modal 'arm' (torsion, two bendings along n, one along a: 4 modes) on the hub; a rigid
    'paddle' (lifting surface) on a revolute joint at the arm's tip, carrying a rigid 'hull'
    (elongated body); the modal 'fin' (1 mode: NE-padded) and the geometrically exact 'tail'
    (4 Reissner segments, tapered) clamped to the base. No gravity."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", softloco.RigidInertia(0.5, (0.01, 0.0, 0.0), np.diag([2e-3, 3e-3, 4e-3])),
               points=BASE_LINE)
    b.add_body("hub", "base", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
               softloco.RigidInertia(0.05, (0.0, 0.01, 0.0), np.eye(3) * 1e-5),
               placement=softloco.translation((0.05, 0.0, 0.0)), points=CLOUD)
    arm_basis = CantileverModes(ARM_LENGTH, torsion=1, bending_n=2, bending_a=1)
    b.add_beam("arm", ARM, parent="hub",
               placement=pose(rotation((1.0, 0.0, 0.0), 0.3), (0.02, 0.0, 0.0)),
               discretization=FloatingFrame(arm_basis, load_points=5, inertia_points=10))
    b.add_body("paddle", "arm", softloco.RevoluteJoint((0.0, 1.0, 0.0)),
               softloco.RigidInertia(0.02, (0.03, 0.0, 0.01), np.diag([1e-5, 2e-5, 3e-5])),
               placement=softloco.translation((0.01, 0.02, 0.0)), points=PADDLE)
    b.add_body("hull", "paddle", softloco.RevoluteJoint((1.0, 0.0, 0.0)),
               softloco.RigidInertia(0.01, (0.0, 0.0, 0.01), np.diag([1e-6, 2e-6, 2e-6])),
               placement=softloco.translation((0.0, 0.0, 0.02)), points=HULL)
    b.add_beam("fin", FIN, parent="base", placement=pose(rotation((0.0, 0.0, 1.0), np.pi / 2)),
               discretization=FloatingFrame(CantileverModes(FIN_LENGTH, bending_a=1),
                                            load_points=3, inertia_points=8))
    b.add_beam("tail", TAIL, parent="base",
               placement=pose(rotation((0.0, 0.0, 1.0), np.pi), (-0.05, 0.0, 0.0)),
               discretization=GeometricallyExact(segments=4, gauss_points=3, inertia_points=4))
    return b.build()


@cache
def fish_model():
    """The dead fish: a free geometrically exact beam (the nose segment is the base)."""
    return dead_fish_kvs.build_model(dead_fish_kvs.FishParameters(), segments=12)


@cache
def mav_model():
    """The MAV with its two one-mode floating-frame wings."""
    return mav_hovering.build_model(mav_hovering.parameter_set("calibrated"), wing_model="ffa")


MODELS = {"zoo": zoo_model, "fish": fish_model, "mav": mav_model}


def modal_coordinates(model):
    return ~np.asarray(model.joint_coordinates)


def random_state(rng, model, modal_scale=0.1, speed=1.0):
    """Joint coordinates ~ N(0, 0.4) (rad, strains), modal coordinates ~ N(0, modal_scale)
    (rad of tip twist, m of tip deflection), velocities ~ N(0, speed)."""
    q = rng.normal(0.0, 0.4, model.nq)
    modal = modal_coordinates(model)
    q[modal] = rng.normal(0.0, modal_scale, int(modal.sum()))
    return softloco.State(expm6(rng.normal(0.0, 0.5, 6)), rng.normal(0.0, speed, 6), q,
                          rng.normal(0.0, speed, model.nv))


def motion_at(model, state):
    """Forward kinematics and the points' PointMotion at ``state``."""
    kin = softloco.forward_kinematics(model, state)
    motion = new_point_motion(model.point_table)
    point_kinematics(model.point_table, model.modal_index, kin.body_pose, kin.body_twist,
                     state.q, state.dq, motion)
    return kin, motion


def random_motion(name, seed):
    """The model ``MODELS[name]``, a generator seeded with ``seed``, a random state of it and
    the points' PointMotion there."""
    model = MODELS[name]()
    rng = np.random.default_rng(seed)
    state = random_state(rng, model)
    return model, rng, state, motion_at(model, state)[1]


def moved(state, t):
    """The state after a time t along its velocity with zero accelerations: constant body-frame
    base twist (g0 exp(t eta0^)), q + t dq, constant dq."""
    return softloco.State(state.base_pose @ expm6(t * state.base_twist), state.base_twist,
                          state.q + t * state.dq, state.dq)


def with_velocity(state, base_twist, dq):
    return softloco.State(state.base_pose, base_twist, state.q, dq)


def modal_bodies(model):
    """{body index: (ne, first modal coordinate)} of the modal bodies."""
    return {j: (int(model.modal_index[j, 0]), int(model.modal_index[j, 1]))
            for j in range(model.nb) if model.modal_index[j, 0] > 0}


def project(model, motion, density, added, moving_only=False):
    """``(wrench, added_body, force, added_modal)`` of project_point_loads."""
    table = model.point_table
    NE = table.shapes.shape[3]
    out = (np.zeros((model.nb, 6)), np.zeros((model.nb, 6, 6)), np.zeros(model.nv),
           np.zeros((model.nb, NE, 6 + NE)))
    project_point_loads(table, model.modal_index, motion, np.ascontiguousarray(density),
                        np.ascontiguousarray(added), moving_only, *out)
    return out


# --------------------------------------------------------------------------------------------
# 1. Point frames and kinematics
# --------------------------------------------------------------------------------------------


def expected_local(model, state):
    """Point frame in its body frame (np, 4, 4), body index (np,), weight (np,), rebuilt from
    the definitions of the point sets (not from the PointTable)."""
    rows = []

    def gauss(a, b, n):
        x, w = np.polynomial.legendre.leggauss(n)
        return 0.5 * (b - a) * x + 0.5 * (a + b), 0.5 * (b - a) * w

    def composite(length, intervals, points):
        parts = [gauss(k * length / intervals, (k + 1) * length / intervals, points)
                 for k in range(intervals)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    for name, compiled in model.point_sets.items():
        kind = compiled.points.kind
        if kind == "rigid" and name == "hub":
            for k in range(4):
                rows.append((model.body_index("hub"),
                             pose(CLOUD_ROTATIONS[k], CLOUD.positions[k]), CLOUD.weights[k]))
        elif kind == "rigid":
            surface = {"paddle": (PADDLE_FRAME, PADDLE.span, PADDLE.intervals, PADDLE.points),
                       "hull": (HULL_FRAME, HULL.length, HULL.intervals, HULL.points),
                       "base": (BASE_FRAME, BASE_LINE.length, BASE_LINE.intervals,
                                BASE_LINE.points)}[name]
            frame, length, intervals, points = surface
            X, w = composite(length, intervals, points)
            j = model.body_index(name)
            for x, weight in zip((*X, length), (*w, 1.0), strict=True):    # end point: X = l
                rows.append((j, frame @ softloco.translation((x, 0.0, 0.0)), weight))
        elif kind == "beam":
            layout = model.beam_layout(name)
            n = layout.discretization.gauss_points
            for k, segment in enumerate(layout.segment_bodies):
                X, w = gauss(k * layout.h, (k + 1) * layout.h, n)
                for x, weight in zip(X, w, strict=True):
                    rows.append((model.body_index(segment),
                                 softloco.translation((x - k * layout.h, 0.0, 0.0)), weight))
            rows.append((model.body_index(layout.segment_bodies[-1]),
                         softloco.translation((layout.h, 0.0, 0.0)), 1.0))
        else:
            assert kind == "modal"
            j = model.body_index(name)
            body = model.modal_bodies[j]
            ne, start = int(model.modal_index[j, 0]), int(model.modal_index[j, 1])
            r = state.q[start:start + ne]
            X, w = gauss(0.0, body.length, body.load_scalars.shape[0])
            X, w = np.append(X, body.length), np.append(w, 1.0)
            Phi_d, Phi_r, _, _ = body.basis.evaluate(X)
            for k in range(X.size):
                h = pose(scipy.linalg.expm(hat3(Phi_r[k] @ r)),
                         np.array([X[k], 0.0, 0.0]) + Phi_d[k] @ r)
                rows.append((j, h, w[k]))
    return (np.array([r[1] for r in rows]), np.array([r[0] for r in rows]),
            np.array([r[2] for r in rows]))


@pytest.mark.parametrize("name", list(MODELS))
def test_point_frames_match_their_definitions(name):
    """Bodies, weights and frames of every point (quadrature points, then the end point of a
    line with weight 1) from the point sets' definitions; pose = body pose @ local frame."""
    model = MODELS[name]()
    rng = np.random.default_rng(11)
    state = random_state(rng, model)
    kin, motion = motion_at(model, state)
    local, body, weight = expected_local(model, state)
    table = model.point_table
    assert table.body.tolist() == body.tolist()
    # Gauss weights and abscissae: numpy's rule mapped the same way, roundoff only
    np.testing.assert_allclose(table.weight, weight, rtol=1e-13, atol=0.0)
    # exp of a rotation vector ~< 1 rad, positions ~0.3 m: roundoff ~1e-15
    np.testing.assert_allclose(motion.local, local, rtol=0.0, atol=1e-13)
    world = np.einsum("nab,nbc->nac", kin.body_pose[body], local)
    np.testing.assert_allclose(motion.pose, world, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("name", list(MODELS))
def test_shared_rotations_equal_their_own_computation(name):
    """A point that shares the rotation of the point before it (``PointMotion.shares``) gets,
    to the bit, the pose and twist it computes on its own (shares cleared); it shares exactly
    when it sits on the same body with the same rotation in its frame (the zoo's point cloud,
    four rotations on one body, shares nothing; a segment's Gauss points after the first do)."""
    model = MODELS[name]()
    state = random_state(np.random.default_rng(5), model)
    kin, motion = motion_at(model, state)
    table = model.point_table
    alone = new_point_motion(table)
    alone.shares[:] = 0
    point_kinematics(table, model.modal_index, kin.body_pose, kin.body_twist, state.q, state.dq,
                     alone)
    np.testing.assert_array_equal(motion.pose, alone.pose)
    np.testing.assert_array_equal(motion.twist, alone.twist)
    local, body, _ = expected_local(model, state)
    rigid = model.modal_index[body, 0] == 0
    same = [k > 0 and body[k] == body[k - 1] and rigid[k]
            and np.abs(local[k, :3, :3] - local[k - 1, :3, :3]).max() < 1e-14
            for k in range(body.size)]
    assert (motion.shares[rigid] != 0).tolist() == np.array(same)[rigid].tolist()
    if name != "mav":                  # the MAV's points are all on its modal wings
        assert motion.shares[rigid].sum() > body.size // 3


#: five-point stencils along the path. First derivatives (h = 1e-4): truncation ~ h^4 |d^5/dt^5|
#: (modal rates up to ~50 rad/s here: ~1e-12 relative), roundoff ~ 1e-16 / h ~ 1e-12; second
#: derivative of the pose log (h = 3e-4): truncation ~ h^4 |d^6/dt^6|, roundoff ~ 1e-16 / h^2
#: ~ 1e-9 times the poses' size over the accelerations' (up to ~50 on the slow fish).
#: Measured: twists <= 1.2e-12, bias from twists <= 3e-11, bias from poses <= 2e-7 (fish).
FD_STEP, FD_STEP2 = 1e-4, 3e-4


def first_derivative(f, h):
    """d f/dt at 0 from f(k) = f(k h), k in (-2, -1, 1, 2) (fourth order)."""
    return (f(-2) - f(2) + 8.0 * (f(1) - f(-1))) / (12.0 * h)


def second_derivative(f, h):
    """d2 f/dt2 at 0 from f(k) = f(k h), f(0) = 0 (fourth order)."""
    return (16.0 * (f(1) + f(-1)) - f(2) - f(-2)) / (12.0 * h * h)


@pytest.mark.parametrize("name", list(MODELS))
def test_point_twist_and_bias_by_finite_differences(name):
    """eta_i = d/dt log(g_i(0)^-1 g_i(t)) and, along the path with zero base acceleration (body
    frame) and zero q_ddot, d eta_i/dt = Ad(h_i)^-1 d eta_b/dt + c_i (c_i the bias)."""
    model = MODELS[name]()
    rng = np.random.default_rng(2024)
    body = model.point_table.body
    npts = body.size
    for _ in range(3):
        state = random_state(rng, model)
        kin, motion = motion_at(model, state)

        def point_log(t, motion=motion, state=state):
            """xi_i(t) = log(g_i(0)^-1 g_i(t)) (np, 6) (= t eta_i + t^2/2 eta_dot_i + O(t^3))."""
            _, other = motion_at(model, moved(state, t))
            return np.array([log_se3(np.linalg.solve(motion.pose[i], other.pose[i]))
                             for i in range(npts)])

        logs = {k: point_log(k * FD_STEP) for k in (-2, -1, 1, 2)}
        twist_fd = first_derivative(logs.get, FD_STEP)
        error = np.abs(twist_fd - motion.twist).max() / np.abs(motion.twist).max()
        assert error < 1e-9, f"point twist vs finite differences of the poses: {error:.3g}"

        path = [motion_at(model, moved(state, k * FD_STEP)) for k in (-2, -1, 1, 2)]
        body_acc = first_derivative(
            dict(zip((-2, -1, 1, 2), (kin_k.body_twist for kin_k, _ in path), strict=True)).get,
            FD_STEP)
        point_acc = first_derivative(
            dict(zip((-2, -1, 1, 2), (motion_k.twist for _, motion_k in path), strict=True)).get,
            FD_STEP)
        # h_i from the poses (checked against the definitions above)
        frame_part = np.array([Ad_inv(np.linalg.solve(kin.body_pose[body[i]], motion.pose[i]))
                               @ body_acc[body[i]] for i in range(npts)])
        scale = max(np.abs(point_acc).max(), np.abs(frame_part).max())
        error = np.abs(point_acc - frame_part - motion.bias).max() / scale
        assert error < 1e-8, f"bias vs finite differences of the point twists: {error:.3g}"
        # independent of the layer's twists: the second derivative of the pose log
        logs = {k: point_log(k * FD_STEP2) for k in (-2, -1, 1, 2)}
        point_acc = second_derivative(logs.get, FD_STEP2)
        error = np.abs(point_acc - frame_part - motion.bias).max() / scale
        assert error < 1e-6, f"bias vs second differences of the point poses: {error:.3g}"
        # points fixed on rigid bodies and beam segments: no velocity part, no Jacobian
        rigid = model.modal_index[body, 0] == 0
        assert np.all(motion.bias[rigid] == 0.0)
        assert np.all(motion.jacobian[rigid] == 0.0)


# --------------------------------------------------------------------------------------------
# 2. Projection by the principle of virtual power
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(MODELS))
def test_projection_by_virtual_power(name):
    """sum_b W_b . eta_b + Q . dq = sum_i w_i (F_i - M_i c_i) . eta_i for virtual velocities
    (eta_0, dq) at the configuration, c_i the bias of the actual state: first without added
    inertia (M = 0), then with a random one (the velocity part enters the wrenches)."""
    model, rng, state, motion = random_motion(name, 5)
    table = model.point_table
    npts = table.body.size
    density = rng.normal(size=(npts, 6))
    added = random_spd(rng, npts)
    cases = []
    for M in (np.zeros((npts, 6, 6)), added):
        wrench, _, force, _ = project(model, motion, density, M)
        cases.append((wrench, force, density - np.einsum("nab,nb->na", M, motion.bias)))
        # generalized forces only on the modal coordinates
        assert np.all(force[~modal_coordinates(model)] == 0.0)
    for _ in range(5):
        virtual = with_velocity(state, rng.normal(size=6), rng.normal(size=model.nv))
        kin_v, motion_v = motion_at(model, virtual)
        for wrench, force, load in cases:
            body_power = np.sum(wrench * kin_v.body_twist) + force @ virtual.dq
            terms = table.weight[:, None] * load * motion_v.twist
            # sums of ~400 products of O(1) numbers: roundoff ~1e-15 of sum |terms|
            assert abs(body_power - terms.sum()) <= 1e-12 * np.abs(terms).sum(), (
                body_power, terms.sum())


# --------------------------------------------------------------------------------------------
# 3. Added inertia blocks by kinetic energy
# --------------------------------------------------------------------------------------------


def block_energy(model, body_twist, dq, added_body, added_modal):
    """sum_b [eta_b; dr_b]^T [[A_b, Mc_b^T], [Mc_b, m_b]] [eta_b; dr_b]."""
    modal = modal_bodies(model)
    total = 0.0
    for j in range(model.nb):
        eta = body_twist[j]
        total += eta @ added_body[j] @ eta
        if j in modal:
            ne, start = modal[j]
            dr = dq[start:start + ne]
            Mc, m = added_modal[j, :ne, :6], added_modal[j, :ne, 6:6 + ne]
            total += 2.0 * dr @ Mc @ eta + dr @ m @ dr
    return total


@pytest.mark.parametrize("name", list(MODELS))
def test_added_inertia_blocks_by_kinetic_energy(name):
    """sum_i w_i eta_i^T M_i eta_i is the quadratic form of the projected blocks, for random
    velocities at one configuration (random symmetric positive M_i, zero densities)."""
    model, rng, state, motion = random_motion(name, 8)
    table = model.point_table
    npts = table.body.size
    added = random_spd(rng, npts)
    _, added_body, _, added_modal = project(model, motion, np.zeros((npts, 6)), added)
    modal = modal_bodies(model)
    # the blocks of a symmetric density are symmetric (roundoff of ~100-term sums)
    np.testing.assert_allclose(added_body, added_body.transpose(0, 2, 1), rtol=0.0,
                               atol=1e-13 * np.abs(added_body).max())
    for j in range(model.nb):
        ne = modal[j][0] if j in modal else 0
        m = added_modal[j, :ne, 6:6 + ne]
        np.testing.assert_allclose(m, m.T, rtol=0.0, atol=1e-13 * np.abs(m).max(initial=0.0))
        # nothing outside the body's own ne modes (rigid bodies: nothing at all)
        assert np.all(added_modal[j, ne:] == 0.0) and np.all(added_modal[j, :, 6 + ne:] == 0.0)
    # moving_only: the same, without the (constant) blocks of rigid bodies and beam segments
    density = rng.normal(size=(npts, 6))
    full = project(model, motion, density, added)
    moving = project(model, motion, density, added, moving_only=True)
    rigid = np.array([j not in modal for j in range(model.nb)])
    assert np.all(moving[1][rigid] == 0.0)
    for got, want in ((moving[0], full[0]), (moving[1][~rigid], full[1][~rigid]),
                      (moving[2], full[2]), (moving[3], full[3])):
        np.testing.assert_array_equal(got, want)
    for _ in range(5):
        velocity = with_velocity(state, rng.normal(size=6), rng.normal(size=model.nv))
        kin_v, motion_v = motion_at(model, velocity)
        points = np.einsum("n,na,nab,nb->", table.weight, motion_v.twist, added, motion_v.twist)
        blocks = block_energy(model, kin_v.body_twist, velocity.dq, added_body, added_modal)
        # a positive sum of ~50 positive terms: roundoff ~1e-15 relative
        assert points > 0.0
        assert abs(blocks - points) <= 1e-12 * points, (blocks, points)


# --------------------------------------------------------------------------------------------
# 4. Dynamics: an added density equal to the beam's own section inertia doubles its density
# --------------------------------------------------------------------------------------------


def scaled(beam, factor):
    return dataclasses.replace(beam, density=factor * beam.density)


def ffa_model(factor=1.0):
    """A rigid base, a hub on a revolute joint carrying the modal 'arm' (4 modes) with a rigid
    'paddle' on a revolute joint at its tip, and the modal 'fin' (1 mode) on the base; load
    points = inertia points, so both quadratures coincide. Beams' density times ``factor``."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", softloco.RigidInertia(0.5, (0.01, 0.0, 0.0), np.diag([2e-3, 3e-3, 4e-3])))
    b.add_body("hub", "base", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
               softloco.RigidInertia(0.05, (0.0, 0.01, 0.0), np.eye(3) * 1e-5),
               placement=softloco.translation((0.05, 0.0, 0.0)))
    b.add_beam("arm", scaled(ARM, factor), parent="hub",
               placement=pose(rotation((1.0, 0.0, 0.0), 0.3), (0.02, 0.0, 0.0)),
               discretization=FloatingFrame(
                   CantileverModes(ARM_LENGTH, torsion=1, bending_n=2, bending_a=1),
                   load_points=8, inertia_points=8))
    b.add_body("paddle", "arm", softloco.RevoluteJoint((0.0, 1.0, 0.0)),
               softloco.RigidInertia(0.02, (0.03, 0.0, 0.01), np.diag([1e-5, 2e-5, 3e-5])),
               placement=softloco.translation((0.01, 0.02, 0.0)))
    b.add_beam("fin", scaled(FIN, factor), parent="base",
               placement=pose(rotation((0.0, 0.0, 1.0), np.pi / 2)),
               discretization=FloatingFrame(CantileverModes(FIN_LENGTH, bending_a=1),
                                            load_points=6, inertia_points=6))
    return b.build(), {"arm": scaled(ARM, factor), "fin": scaled(FIN, factor)}


def gea_fish_model(factor=1.0):
    """The dead fish as a free beam, gauss_points = inertia_points."""
    beam = scaled(dead_fish_kvs.fish_beam(dead_fish_kvs.FishParameters()), factor)
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_beam("fish", beam,
               discretization=GeometricallyExact(segments=12, gauss_points=6, inertia_points=6))
    return b.build(), {"fish": beam}


def gea_tail_model(factor=1.0):
    """A rigid base, a hub on a revolute joint, the tapered Reissner 'tail' clamped to the hub
    and a rigid 'weight' on a revolute joint at its tip; gauss_points = inertia_points."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("base", softloco.RigidInertia(0.5, (0.01, 0.0, 0.0), np.diag([2e-3, 3e-3, 4e-3])))
    b.add_body("hub", "base", softloco.RevoluteJoint((0.0, 1.0, 0.0)),
               softloco.RigidInertia(0.05, (0.0, 0.01, 0.0), np.eye(3) * 1e-5),
               placement=softloco.translation((0.05, 0.0, 0.0)))
    b.add_beam("tail", scaled(TAIL, factor), parent="hub",
               discretization=GeometricallyExact(segments=4, gauss_points=4, inertia_points=4))
    b.add_body("weight", "tail", softloco.RevoluteJoint((0.0, 0.0, 1.0)),
               softloco.RigidInertia(0.01, (0.01, 0.0, 0.0), np.diag([1e-6, 2e-6, 2e-6])))
    return b.build(), {"tail": scaled(TAIL, factor)}


def self_inertia_loads(model, beams, state):
    """Project, for the points of ``beams``, the added density M_i = the section's inertia
    density and the wrench density coad(eta_i) M_i eta_i (its gyroscopic part; the layer
    subtracts M_i c_i itself): ``(wrench, added_body, force, added_modal)``."""
    _, motion = motion_at(model, state)
    table = model.point_table
    npts = table.body.size
    density, added = np.zeros((npts, 6)), np.zeros((npts, 6, 6))
    for name, beam in beams.items():
        points = model.point_sets[name]
        quadrature = slice(points.first, points.first + points.count)     # not the end point
        added[quadrature] = section_inertia_density(beam, table.abscissa[quadrature])
    density[:] = np.einsum("nba,nbc,nc->na", np.array([ad(t) for t in motion.twist]), added,
                           motion.twist)
    return project(model, motion, density, added)


def check_doubled_density(build, seed, modal):
    model, beams = build(1.0)
    reference, _ = build(2.0)
    if modal:
        # precondition: each modal body's load points are its inertia points
        for name in beams:
            j, points = model.body_index(name), model.point_sets[name]
            first, count = model.modal_index[j, 2], model.modal_index[j, 3]
            table = model.point_table
            assert points.count == count
            np.testing.assert_array_equal(
                np.column_stack((table.abscissa, table.weight))[points.first:points.first + count],
                model.modal_point_scalars[first:first + count])
    rng = np.random.default_rng(seed)
    errors = []
    for _ in range(3):
        state = random_state(rng, model, modal_scale=0.05)
        torque = np.where(modal_coordinates(model), 0.0, rng.normal(0.0, 1e-3, model.nv))
        wrench, added_body, force, added_modal = self_inertia_loads(model, beams, state)
        result = softloco.forward_dynamics(model, state, joint_torque=torque + force,
                                           external_wrench=wrench, added_inertia=added_body,
                                           added_modal_inertia=added_modal if modal else None)
        expected = softloco.forward_dynamics(reference, state, joint_torque=torque)
        for got, want in ((result.base_acceleration, expected.base_acceleration),
                          (result.joint_acceleration, expected.joint_acceleration)):
            error = np.abs(got - want).max() / np.abs(want).max()
            errors.append(error)
            # same quadrature both ways: roundoff of the articulated solve only
            assert error < 1e-9, f"added self inertia vs doubled density: {error:.3g}"
        if modal:
            # the modal blocks matter: without them the accelerations are clearly different
            partial = softloco.forward_dynamics(model, state, joint_torque=torque + force,
                                                external_wrench=wrench, added_inertia=added_body)
            assert (np.abs(partial.joint_acceleration - expected.joint_acceleration).max()
                    > 1e-3 * np.abs(expected.joint_acceleration).max())
    return max(errors)


def test_added_self_inertia_doubles_density_floating_frame():
    check_doubled_density(ffa_model, 31, modal=True)


@pytest.mark.parametrize("build", [gea_fish_model, gea_tail_model], ids=["fish", "tail"])
def test_added_self_inertia_doubles_density_geometrically_exact(build):
    check_doubled_density(build, 37, modal=False)
