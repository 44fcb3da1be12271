"""Actuation of every joint: laws on beam strain joints by name, whole-beam strain laws,
time-series files and compiled PD controllers on joints and on the base, each against a closed
form computed here."""

import functools
import json
import math

import numba
import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

import softloco
from softloco.bodies import Beam, CircularSection, GeometricallyExact
from softloco.dynamics.kinematics import forward_kinematics
from softloco.errors import ModelError
from softloco.integrate import (
    PD,
    BasePD,
    CurvatureWave,
    Harmonic,
    PolynomialEnvelope,
    Tabulated,
    TabulatedEnvelope,
    TabulatedStrainField,
    UserTorque,
)
from softloco.integrate.laws import compile_laws
from softloco.spatial.lie import exp_so3
from tests.integrate.test_divergence_and_laws import J, pendulum, released

LENGTH = 0.5


def clamped_beam(strains="planar-bending", segments=20):
    """A 0.5 m beam clamped to a rigid base, no gravity, ``segments`` segments."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    b.add_beam("eel", Beam(LENGTH, CircularSection(0.01), density=1000.0, young_modulus=1e6,
                           shear_modulus=4e5, strains=strains),
               parent="clamp", discretization=GeometricallyExact(segments=segments))
    return b.build()


def at_rest(model):
    return softloco.State(np.eye(4), np.zeros(6), np.zeros(model.nq), np.zeros(model.nv))


def quintic_ramp(t, duration):
    """s(t) = 10 u^3 - 15 u^4 + 6 u^5, u = t / duration clipped to [0, 1]."""
    u = np.clip(t / duration, 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def node_bending(model, trajectory, i):
    """Curvature K3 (1/m) at every strain joint's node of the beam "eel" at sample i, read from
    the section poses: the rotation angle about a between consecutive segments over L_k."""
    poses = forward_kinematics(model, trajectory.state(i)).body_pose
    layout = model.beams["eel"]
    previous = poses[model.body_index("clamp")]
    curvature = []
    for k, length in enumerate(layout.joint_lengths):
        pose = poses[model.body_index(f"eel[{k}]")]
        relative = np.linalg.inv(previous) @ pose
        curvature.append(math.atan2(relative[1, 0], relative[0, 0]) / length)
        previous = pose
    return np.array(curvature)


def test_a_law_on_a_strain_joint_by_its_name_moves_exactly_that_coordinate():
    """motions={"eel.strain[3]": law}: coordinate 3 follows the law, no other is imposed."""
    model = clamped_beam()
    law = Harmonic(0.8, 3.0, phase=0.4)
    trajectory = softloco.simulate(model, at_rest(model), 0.05, fixed_base=True, samples=6,
                                   motions={"eel.strain[3]": law})
    compiled = compile_laws(model, {"eel.strain[3]": law})
    assert np.flatnonzero(compiled.imposed).tolist() == [model.joint_slice("eel.strain[3]").start]
    t = trajectory.time
    assert np.allclose(trajectory.q[:, 3], 0.8 * np.cos(2 * np.pi * 3.0 * t + 0.4), atol=1e-13)
    assert np.allclose(trajectory.ddq[:, 3], -(2 * np.pi * 3.0) ** 2 * trajectory.q[:, 3],
                       atol=1e-9)


def test_component_keys_of_multi_dof_strain_joints():
    """'joint[k]' after the joint's own name: 'eel.strain[2][1]' is coordinate 1 of joint
    'eel.strain[2]' (the coordinate names of trajectories use the same syntax)."""
    model = clamped_beam("inextensible-kirchhoff", segments=4)   # twist, K2, K3 per joint
    compiled = compile_laws(model, torques={"eel.strain[2][1]": 0.25, "eel.strain[3]": 0.5})
    start2, start3 = model.joint_slice("eel.strain[2]").start, model.joint_slice(
        "eel.strain[3]").start
    assert sorted(compiled.table.torque_dof.tolist()) == [start2 + 1, start3, start3 + 1,
                                                         start3 + 2]
    assert softloco.integrate.coordinate_names(model)[start2 + 1] == "eel.strain[2][1]"
    with pytest.raises(ModelError, match=r"joint 'eel.strain\[2\]' has coordinates 0 to 2"):
        compile_laws(model, torques={"eel.strain[2][3]": 1.0})


def test_travelling_wave_reproduces_eq5_at_the_nodes():
    """CurvatureWave on a 20-segment beam: the curvature read back from the section poses is
    A(X) s(t) sin(2 pi (X / lambda - f t)) + offset at every joint's node, to 1e-10."""
    model = clamped_beam()
    c0, c1, frequency, wavelength, offset, ramp = 0.5, 4.0, 2.0, 0.4, 0.1, 0.2
    wave = CurvatureWave(PolynomialEnvelope((c0, c1)), frequency, wavelength, offset=offset,
                         ramp=ramp)
    trajectory = softloco.simulate(model, at_rest(model), 0.3, fixed_base=True, samples=7,
                                   motions={"eel": wave})
    X = np.arange(20) * LENGTH / 20          # the nodes X_k = k h, root node at the clamp
    for i, t in enumerate(trajectory.time):
        exact = (c0 + c1 * X) * quintic_ramp(t, ramp) * np.sin(
            2 * np.pi * (X / wavelength - frequency * t)) + offset
        assert np.abs(node_bending(model, trajectory, i) - exact).max() < 1e-10


def test_tabulated_envelope_is_interpolated_linearly():
    model = clamped_beam(segments=4)
    wave = CurvatureWave(TabulatedEnvelope((0.0, 0.25, 0.5), (1.0, 3.0, 2.0)), 1.0, 0.5)
    compiled = compile_laws(model, {"eel": wave})
    amplitudes = compiled.table.law_param[compiled.table.motion_law, 0]
    assert np.allclose(amplitudes, [1.0, 2.0, 3.0, 2.5], atol=1e-15)   # X = 0, h, 2h, 3h


@pytest.mark.parametrize("interpolation", ["linear", "cubic"])
def test_tabulated_strain_field_is_exact_on_its_interpolants(interpolation):
    """A field linear (or quadratic, for 'cubic') in X and cubic in t is reproduced exactly by
    the interpolation: q, dq, ddq at the nodes match the closed form."""
    model = clamped_beam(segments=10)
    power = 1 if interpolation == "linear" else 2
    def field(X, t):
        return (0.3 + 2.0 * X**power) * (t**3 - 0.5 * t)
    grid_X, grid_t = np.linspace(0.0, LENGTH, 6), np.linspace(0.0, 0.2, 9)
    law = TabulatedStrainField(grid_X, grid_t, field(grid_X[:, None], grid_t[None, :]),
                               interpolation=interpolation)
    trajectory = softloco.simulate(model, at_rest(model), 0.2, fixed_base=True, samples=5,
                                   motions={"eel": law})
    X = np.arange(10) * LENGTH / 10
    t = trajectory.time[:, None]
    shape = 0.3 + 2.0 * X**power
    assert np.abs(trajectory.q - field(X, t)).max() < 1e-12
    assert np.abs(trajectory.dq - shape * (3 * t**2 - 0.5)).max() < 1e-11
    assert np.abs(trajectory.ddq - shape * 6 * t).max() < 1e-10


def test_time_series_file_round_trip(tmp_path):
    """A joint law read from a CSV column passes through its samples."""
    times = np.linspace(0.0, 0.5, 11)
    a, b = np.sin(3 * times), 0.2 * times**2 - times
    path = tmp_path / "stroke.csv"
    path.write_text("time,a,b\n" + "".join(f"{t!r},{x!r},{y!r}\n" for t, x, y in zip(
        times.tolist(), a.tolist(), b.tolist(), strict=True)))
    law = Tabulated.from_csv(path, "b")
    trajectory = softloco.simulate(pendulum(), released(0.0), 0.5, fixed_base=True,
                                   sample_times=times, motions={"link": law})
    assert np.abs(trajectory.q[:, 0] - b).max() < 1e-14
    assert np.allclose(Tabulated.from_csv(path, "a", time_column="time").values, a)


def _fitted_oscillation(t, x):
    """Natural frequency (rad/s) and damping ratio of a sampled damped oscillation x(t), from
    the spacing of its zero crossings and the decay of successive extrema (log decrement)."""
    crossings = np.flatnonzero(np.sign(x[:-1]) != np.sign(x[1:]))
    zeros = t[crossings] - x[crossings] * (t[crossings + 1] - t[crossings]) / (
        x[crossings + 1] - x[crossings])
    omega_d = np.pi / np.mean(np.diff(zeros))
    extrema = []
    for k in np.flatnonzero((np.abs(x[1:-1]) > np.abs(x[:-2])) & (np.abs(x[1:-1]) >= np.abs(x[2:]))) + 1:
        ym, y0, yp = np.abs(x[k - 1:k + 2])   # parabola through the three samples
        extrema.append(y0 + (ym - yp) ** 2 / (8 * (2 * y0 - ym - yp)))
    decrement = np.mean(np.log(np.array(extrema[:-1]) / np.array(extrema[1:]))) * 2
    zeta = decrement / np.sqrt(4 * np.pi**2 + decrement**2)
    return omega_d / np.sqrt(1 - zeta**2), zeta


@numba.njit(cache=True)
def _compiled_pd(t, q, dq, base_pose, base_twist, gain):
    """A user's own controller compiled with Numba (docs/integration.md): a PD."""
    return -gain * q[0] - 0.02 * dq[0]


def test_pd_holds_a_pendulum_with_the_closed_loop_frequency_and_damping():
    """J th'' + kd th' + kp th = 0: omega_0 = sqrt(kp / J), zeta = kd / (2 sqrt(kp J)),
    fitted from the simulated signal to 1e-6 (the fit resolves about 2e-8 at 2000 samples per
    second; the task asks for 1 %), for PD and for a user's controller compiled with Numba."""
    kp, kd = 4.0, 0.02
    omega0, zeta = np.sqrt(kp / J), kd / (2 * np.sqrt(kp * J))
    for law in (PD(kp, kd, target=0.0), UserTorque(functools.partial(_compiled_pd, gain=kp))):
        trajectory = softloco.simulate(pendulum(), released(0.1), 1.3, fixed_base=True,
                                       rtol=1e-10, atol=1e-12, samples=2601,
                                       torques={"link": law})
        fitted_omega, fitted_zeta = _fitted_oscillation(trajectory.time, trajectory.q[:, 0])
        assert abs(fitted_omega / omega0 - 1) < 1e-6 and abs(fitted_zeta / zeta - 1) < 1e-6


def test_saturated_pd_accelerates_at_the_limit():
    """kp |q| above the limit: J q'' = -limit, so q = q0 - limit t^2 / (2 J) while saturated."""
    limit, q0 = 0.05, 0.1
    trajectory = softloco.simulate(pendulum(), released(q0), 0.05, fixed_base=True,
                                   rtol=1e-10, atol=1e-12, samples=11,
                                   torques={"link": PD(100.0, 0.0, limit=limit)})
    t = trajectory.time
    assert np.all(100.0 * trajectory.q[:, 0] > limit)     # saturated throughout
    assert np.abs(trajectory.q[:, 0] - (q0 - limit * t**2 / (2 * J))).max() < 1e-10
    assert np.allclose(trajectory.joint_torque[:, 0], -limit, atol=1e-12)


def linear_response(A, c, x0, times):
    """Solution x(t) (nt, n) of x' = A x + c, x(0) = x0 (exponential of the augmented matrix)."""
    n = len(x0)
    augmented = np.zeros((n + 1, n + 1))
    augmented[:n, :n], augmented[:n, n] = A, c
    return np.array([(expm(augmented * t) @ np.append(x0, 1.0))[:n] for t in times])


def pid_matrix(inertia, kp, kd, ki):
    """x = (e, e', z = int e): inertia e'' = -kp e - kd e' - ki z (+ a constant load)."""
    return np.array([[0.0, 1.0, 0.0], [-kp / inertia, -kd / inertia, -ki / inertia],
                     [1.0, 0.0, 0.0]])


def test_pid_integral_rejects_a_constant_torque_as_the_linear_closed_form():
    """J th'' = -kp th - kd th' - ki int th + tau_d: the integral, a state of the run, brings
    th back to 0 against the disturbance, along the exact solution of the linear system."""
    kp, kd, ki, disturbance = 4.0, 0.2, 20.0, 0.05
    trajectory = softloco.simulate(pendulum(), released(0.1), 1.5, fixed_base=True,
                                   rtol=1e-11, atol=1e-13, samples=31,
                                   torques={"link": [PD(kp, kd, ki=ki), disturbance]})
    exact = linear_response(pid_matrix(J, kp, kd, ki), [0.0, disturbance / J, 0.0],
                            [0.1, 0.0, 0.0], trajectory.time)
    assert np.abs(trajectory.q[:, 0] - exact[:, 0]).max() < 1e-10
    assert np.abs(trajectory.dq[:, 0] - exact[:, 1]).max() < 1e-9
    assert trajectory.controller_names == ("link.integral",)
    assert np.abs(trajectory.controller_state[:, 0] - exact[:, 2]).max() < 1e-11


def test_saturated_pid_does_not_wind_up():
    """Saturated at first (J th'' = -limit, the integral frozen), then linear from the exit
    time t1 (kp th + kd th' = limit) with the integral still 0; a wound-up integral would add
    1.2 times the limit at t1 and keep the torque saturated."""
    kp, kd, ki, limit, q0 = 100.0, 4.0, 200.0, 0.5, 0.1
    def saturated(t):
        return q0 - limit * t**2 / (2 * J), -limit * t / J
    t1 = brentq(lambda t: kp * saturated(t)[0] + kd * saturated(t)[1] - limit, 0.0, 1.0)
    trajectory = softloco.simulate(pendulum(), released(q0), t1 + 0.2, fixed_base=True,
                                   rtol=1e-11, atol=1e-13, samples=41,
                                   torques={"link": PD(kp, kd, limit=limit, ki=ki)})
    t = trajectory.time
    before, after = t <= t1, t > t1
    assert before.sum() >= 5 and after.sum() >= 30
    assert np.abs(trajectory.q[before, 0] - saturated(t[before])[0]).max() < 1e-10
    exact = linear_response(pid_matrix(J, kp, kd, ki), np.zeros(3), [*saturated(t1), 0.0],
                            t[after] - t1)
    assert np.all(np.abs(kp * exact[:, 0] + kd * exact[:, 1] + ki * exact[:, 2]) < limit)
    assert np.abs(trajectory.q[after, 0] - exact[:, 0]).max() < 1e-10


def test_rate_limited_pd_slews_at_its_rate():
    """A saturated command (-limit) through the rate-limited lag: the torque, an actuator state
    from 0, falls at the rate R while (limit - |tau|) / T > R, so J th'' = -R t and
    th = th0 - R t^3 / (6 J)."""
    rate, q0 = 5.0, 0.1
    trajectory = softloco.simulate(
        pendulum(), released(q0), 0.09, fixed_base=True, rtol=1e-11, atol=1e-13, samples=10,
        torques={"link": PD(1000.0, 0.0, limit=0.5, rate_limit=rate, time_constant=1e-4)})
    t = trajectory.time
    assert np.abs(trajectory.joint_torque[:, 0] + rate * t).max() < 1e-10
    assert np.abs(trajectory.q[:, 0] - (q0 - rate * t**3 / (6 * J))).max() < 1e-10
    assert trajectory.controller_names == ("link.actuator",)
    assert np.abs(trajectory.controller_state[:, 0] + rate * t).max() < 1e-10


MASS, INERTIA = 2.0, (0.03, 0.05, 0.02)


def free_body(gravity=0.0):
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, -gravity))
    b.add_base("hull", softloco.RigidInertia(MASS, rotational_inertia=np.diag(INERTIA)))
    return b.build()


def test_base_pid_holds_the_altitude_against_gravity():
    """m z'' = -kp z - kd z' - ki int z - m g (the attitude stays level: gravity acts at the
    centre of mass): the base's integral states cancel gravity, along the closed form."""
    kp, kd, ki, g = 200.0, 20.0, 400.0, 9.81
    pose = np.eye(4)
    pose[2, 3] = 0.05
    trajectory = softloco.simulate(
        free_body(gravity=g), softloco.State(pose, np.zeros(6), np.zeros(0), np.zeros(0)), 1.0,
        rtol=1e-11, atol=1e-13, samples=21,
        torques={"hull": BasePD([0, 0, kp, 0, 0, 0], [0, 0, kd, 0, 0, 0],
                                ki=[0, 0, ki, 0, 0, 0])})
    exact = linear_response(pid_matrix(MASS, kp, kd, ki), [0.0, -g, 0.0], [0.05, 0.0, 0.0],
                            trajectory.time)
    assert np.abs(trajectory.base_pose[:, 2, 3] - exact[:, 0]).max() < 1e-10
    assert np.abs(trajectory.base_pose[:, :3, :3] - np.eye(3)).max() < 1e-12


def test_base_pd_on_attitude_and_position_matches_the_linear_closed_form():
    """A free rigid body turned by th0 about its principal axis z and displaced by z0 along it:
    the attitude error log(R) = th e_z and the body-frame position error z e_z stay on those
    axes, so I_z th'' + kd th' + kp th = 0 and m z'' + kd z' + kp z = 0 exactly; fitted
    frequency and damping ratio to 1e-6."""
    kp = np.array([0.0, 0.0, 200.0, 0.0, 0.0, 2.0])    # omega_0 = 10 rad/s on both axes
    kd = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.02])     # zeta = 0.05
    pose = np.eye(4)
    pose[:3, :3] = exp_so3(np.array([0.0, 0.0, 0.3]))
    pose[2, 3] = 0.05
    state = softloco.State(pose, np.zeros(6), np.zeros(0), np.zeros(0))
    trajectory = softloco.simulate(free_body(), state, 2.0, rtol=1e-10, atol=1e-12,
                                   samples=2001, torques={"hull": BasePD(kp, kd)})
    R = trajectory.base_pose[:, :3, :3]
    angle = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    for signal, inertia, k, c in ((angle, INERTIA[2], kp[5], kd[5]),
                                  (trajectory.base_pose[:, 2, 3], MASS, kp[2], kd[2])):
        omega, zeta = _fitted_oscillation(trajectory.time, signal)
        assert abs(omega / np.sqrt(k / inertia) - 1) < 1e-6
        assert abs(zeta / (c / (2 * np.sqrt(k * inertia))) - 1) < 1e-6
    assert np.abs(trajectory.base_pose[:, :2, 3]).max() < 1e-12   # no force off the z axis


def reaction_wheel():
    """The free body with a wheel spinning about its z axis through its origin."""
    b = softloco.ModelBuilder(gravity=(0.0, 0.0, 0.0))
    b.add_base("hull", softloco.RigidInertia(MASS, rotational_inertia=np.diag(INERTIA)))
    b.add_body("wheel", "hull", softloco.RevoluteJoint((0, 0, 1)),
               softloco.RigidInertia(0.1, rotational_inertia=np.diag([1e-4, 1e-4, 2e-4])))
    return b.build()


def test_base_attitude_pd_through_a_reaction_wheel():
    """BasePD with joints={"wheel": -e_mz}: the wheel torque -m reacts on the hull as the
    commanded moment m, and the angular momentum about z is conserved, so the hull's own
    I_z th'' = -kp th - kd th' (the wheel's spin inertia drops out); fitted to 1e-6."""
    kp, kd = 2.0, 0.02
    pose = np.eye(4)
    pose[:3, :3] = exp_so3(np.array([0.0, 0.0, 0.3]))
    controller = BasePD([0, 0, 0, 0, 0, kp], [0, 0, 0, 0, 0, kd],
                        joints={"wheel": [0, 0, 0, 0, 0, -1.0]})
    trajectory = softloco.simulate(
        reaction_wheel(), softloco.State(pose, np.zeros(6), np.zeros(1), np.zeros(1)), 2.0,
        rtol=1e-10, atol=1e-12, samples=2001, torques={"hull": controller})
    R = trajectory.base_pose[:, :3, :3]
    angle = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    omega, zeta = _fitted_oscillation(trajectory.time, angle)
    assert abs(omega / np.sqrt(kp / INERTIA[2]) - 1) < 1e-6
    assert abs(zeta / (kd / (2 * np.sqrt(kp * INERTIA[2]))) - 1) < 1e-6
    assert np.allclose(trajectory.joint_torque[:, 0],
                       kp * angle + kd * trajectory.base_twist[:, 5], atol=1e-12)


def test_base_pd_saturation_and_target():
    """A saturated position gain pushes with the limit: v_dot = limit / m toward the target."""
    target = np.eye(4)
    target[0, 3] = 1.0
    trajectory = softloco.simulate(
        free_body(), softloco.State(np.eye(4), np.zeros(6), np.zeros(0), np.zeros(0)), 0.1,
        rtol=1e-10, atol=1e-12, samples=5,
        torques={"hull": BasePD([50.0, 0, 0, 0, 0, 0], 0.0, target_pose=target, limit=0.4)})
    assert np.allclose(trajectory.base_acceleration[:, 0], 0.4 / MASS, atol=1e-12)
    assert np.allclose(trajectory.base_pose[:, 0, 3], 0.2 / MASS * trajectory.time**2,
                       atol=1e-12)


def test_rate_limited_base_pd_slews_at_its_rate():
    """The base force toward a target 1 m away ramps at R (N/s) through the lag: m x'' = R t."""
    target = np.eye(4)
    target[0, 3] = 1.0
    rate = 2.0
    trajectory = softloco.simulate(
        free_body(), softloco.State(np.eye(4), np.zeros(6), np.zeros(0), np.zeros(0)), 0.15,
        rtol=1e-11, atol=1e-13, samples=7,
        torques={"hull": BasePD([100.0, 0, 0, 0, 0, 0], 0.0, target_pose=target, limit=0.4,
                                rate_limit=rate, time_constant=1e-4)})
    t = trajectory.time
    assert np.abs(trajectory.base_pose[:, 0, 3] - rate * t**3 / (6 * MASS)).max() < 1e-11
    assert np.abs(trajectory.base_acceleration[:, 0] - rate * t / MASS).max() < 1e-9


def test_descriptions_of_the_new_laws_go_into_result_files():
    """The laws' descriptions (the result files' metadata) are JSON and name the parameters."""
    model = clamped_beam(segments=4)
    field = TabulatedStrainField((0.0, 0.5), (0.0, 1.0), np.ones((2, 2)), component="bending_a")
    wave = compile_laws(model, {"eel": [CurvatureWave(PolynomialEnvelope((1.0, 2.0)), 1.0, 0.5)]})
    controller = compile_laws(model, torques={"clamp": BasePD(
        1.0, 0.1, ki=0.5, joints={"eel.strain[1]": np.ones(6)})})
    text = json.dumps([wave.description, controller.description, field.describe()])
    assert '"coefficients": [1.0, 2.0]' in text and '"eel.strain[1]": [1.0' in text
    assert controller.controller_names == tuple(f"clamp.integral[{k}]" for k in range(6))


def _csv(tmp_path, text):
    path = tmp_path / "series.csv"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, column, time_column, fragments", [
    (None, "a", None, ["missing.csv", "cannot be read"]),
    ("time,a\n0,1\n1,2\n", "b", None, ["column = 'b'", "series.csv", "['time', 'a']"]),
    ("time,a\n0,1\n1,2\n", "a", "t", ["time_column = 't'", "series.csv"]),
    ("time,a\n0,1\n2,2\n1,3\n", "a", None, ["time_column = 'time'", "series.csv", "line 4",
                                            "strictly increasing"]),
    ("time,a\n0,1\n1,x\n", "a", None, ["column 'a'", "series.csv", "line 3", "'x'"]),
    ("time\n0\n", "time", None, ["series.csv", "header row"]),
])
def test_time_series_file_errors_name_the_file_and_column(tmp_path, text, column, time_column,
                                                          fragments):
    path = tmp_path / "missing.csv" if text is None else _csv(tmp_path, text)
    with pytest.raises(ModelError) as info:
        Tabulated.from_csv(path, column, time_column=time_column)
    for fragment in fragments:
        assert fragment in str(info.value)


@pytest.mark.parametrize("motions, torques, fragments", [
    ({"eel.strain[99]": Harmonic(1, 1)}, None, ["motions = 'eel.strain[99]'", "'eel.strain[3]'",
                                                "'joint[k]'", "['eel']"]),
    ({"eel.strain[3][1]": Harmonic(1, 1)}, None, ["has coordinates 0 to 0"]),
    ({"eel": Harmonic(1, 1)}, None, ["motions = 'eel'", "must name a joint"]),
    ({"eel.strain[3]": CurvatureWave(1, 1, 1)}, None, ["whole-beam law must be keyed",
                                                       "['eel']"]),
    ({"eel": [CurvatureWave(1, 1, 1), CurvatureWave(2, 1, 1)]}, None, ["same strain"]),
    ({"eel": CurvatureWave(1, 1, 1, component="twist")}, None,
     ["'twist'", "not a free strain", "['bending_a']"]),
    ({"eel": CurvatureWave(TabulatedEnvelope((0.1, 0.5), (1, 1)), 1, 1)}, None,
     ["envelope abscissae", "[0, 0.5]"]),
    ({"eel": TabulatedStrainField((0, 0.3), (0, 1), np.zeros((2, 2)))}, None,
     ["abscissae", "[0, 0.5]"]),
    ({"eel": [Harmonic(1, 1)]}, None, ["whole-beam law (CurvatureWave"]),
    (None, {"clamp": PD(1, 1)}, ["torques['clamp']", "BasePD controllers only"]),
    (None, {"eel.strain[2]": BasePD(1, 1)}, ["torques['eel.strain[2]']", "acts on the base"]),
    (None, {"nope": 1.0}, ["torques = 'nope'", "the reference body 'clamp' (BasePD)"]),
    (None, {"clamp": BasePD(1, 1, joints={"eel.strain[9]": np.ones(6)})},
     ["torques['clamp'] joints = 'eel.strain[9]'", "'eel.strain[3]'"]),
    ({"eel.strain[2]": Harmonic(1, 1)}, {"clamp": BasePD(1, 1, joints={"eel.strain[2]": np.ones(6)})},
     ["torques['clamp'] joints = 'eel.strain[2]'", "one torque-driven coordinate"]),
])
def test_actuation_errors_name_the_field_and_the_value(motions, torques, fragments):
    with pytest.raises(ModelError) as info:
        compile_laws(clamped_beam(segments=4), motions, torques)
    for fragment in fragments:
        assert fragment in str(info.value)


@pytest.mark.parametrize("make, fragment", [
    (lambda: PD(1.0, 0.1, limit=-1.0), "limit = -1.0"),
    (lambda: PD(1.0, 0.1, ki=math.nan), "ki = nan"),
    (lambda: BasePD(1.0, 0.0, ki=[1.0]), "ki = [1.0]"),
    (lambda: PD(1.0, 0.1, rate_limit=0.0), "rate_limit = 0.0"),
    (lambda: PD(1.0, 0.1, rate_limit=1.0, time_constant=0.0), "time_constant = 0.0"),
    (lambda: BasePD(1.0, 0.0, rate_limit=-1.0), "rate_limit = -1.0"),
    (lambda: BasePD(1.0, 0.0, joints={}), "joints = {}"),
    (lambda: BasePD(1.0, 0.0, joints={"wheel": [1.0]}), "joints['wheel'] = [1.0]"),
    (lambda: BasePD([1.0, 2.0], 0.0), "kp = [1.0, 2.0]"),
    (lambda: BasePD(1.0, 0.0, limit=0.0), "limit = 0.0"),
    (lambda: BasePD(1.0, 0.0, target_pose=np.zeros((4, 4))), "target_pose"),
    (lambda: BasePD(1.0, 0.0, target_twist=np.ones(3)), "target_twist"),
    (lambda: CurvatureWave(1.0, 1.0, 0.0), "wavelength = 0.0"),
    (lambda: CurvatureWave(1.0, 1.0, 1.0, component="bend"), "component = 'bend'"),
    (lambda: CurvatureWave(1.0, 1.0, 1.0, ramp=-1.0), "ramp = -1.0"),
    (lambda: PolynomialEnvelope(()), "coefficients = ()"),
    (lambda: TabulatedEnvelope((0.0, 1.0), (1.0,)), "values = (1.0,)"),
    (lambda: TabulatedStrainField((0, 1), (0, 1), np.zeros((3, 2))), "shape (2, 2)"),
    (lambda: TabulatedStrainField((0, 1), (1, 0), np.zeros((2, 2))), "times = (1, 0)"),
    (lambda: TabulatedStrainField((0, 1), (0, 1), np.zeros((2, 2)), interpolation="spline"),
     "interpolation = 'spline'"),
])
def test_new_laws_refuse_bad_parameters(make, fragment):
    with pytest.raises(ModelError) as info:
        make()
    assert fragment in str(info.value)
