"""Active anguilliform swimming: an eel-like robot driven by the paper's shape control (eq. 5).

A neutrally buoyant, geometrically exact planar beam (Kirchhoff, bending K3 only) whose strain
joints all follow an imposed travelling curvature wave with a growing amplitude envelope, under
the large-amplitude elongated-body hydrodynamics of eqs. 43-48 in still water and, optionally,
resistive drag (:class:`~softloco.loads.drag.ResistiveDrag`); it starts from rest, straight, and
swims away. Nothing is imposed on the reference body (the nose segment): its motion, the
locomotion, comes out of the mixed algorithm.

Sources. Body: the anguilliform body of Kern and Koumoutsakos (2006, J Exp Biol 209:4841),
elliptic sections of half-width :class:`~softloco.bodies.AnguilliformWidth` (rounded head of
0.04 L, tapering to 0.01 L at 0.95 L, pointed tail) and half-height
:class:`~softloco.bodies.AnguilliformHeight` (an ellipse of 0.08 L at 0.51 L: the continuous
dorsal and ventral fins). Kinematics: Carling, Williams and Bowtell (1998, J Exp Biol
201:3143), midline ``h(x, t) = H (x/L + 0.03125) / 1.03125 sin(2 pi (x / lambda - f t))`` with
``H = 0.125 L`` and ``lambda = L``; imposed as its leading-order curvature ``h_xx``: the wave
``kappa(X, t) = A(X) sin(2 pi (X / lambda - f t))`` with the linear envelope
``A(X) = k^2 H (X/L + 0.03125) / 1.03125``, ``k = 2 pi / lambda`` (the term ``2 k H'`` in
quadrature, which bends the head, is left out), ramped in over ``ramp_cycles`` cycles.

Frames. World: the swimming plane is (x, y); at t = 0 the body lies along +x, its nose at the
origin: swimming head first is towards -x. The wave travels from the nose to the tail.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from softloco.bodies import (
    AnguilliformHeight,
    AnguilliformWidth,
    Beam,
    EllipticSection,
    GeometricallyExact,
    beam_shape_series,
)
from softloco.dynamics.kinematics import forward_kinematics, invariants
from softloco.errors import ModelError, field_error
from softloco.integrate import simulate
from softloco.integrate.beam_laws import CurvatureWave, PolynomialEnvelope
from softloco.loads.drag import ResistiveDrag
from softloco.loads.hydrodynamics import ElongatedBodyHydrodynamics
from softloco.loads.points import resultant
from softloco.model import ModelBuilder
from softloco.spatial import exp_se3
from softloco.state import State
from softloco.validation import as_number

BEAM = "eel"
#: the offset of Carling et al.'s amplitude envelope (x/L + 0.03125) / 1.03125
CARLING_OFFSET = 0.03125
#: g (m/s^2) of the dimensionless cost of transport
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class EelParameters:
    """The eel, its gait and the water, SI units.

    Body: ``length`` L (m), ``density`` (kg/m^3), bending stiffness ``bending_stiffness`` (N m^2)
    and Kelvin-Voigt damping ``bending_damping`` (N m^2 s) of K3; profile fractions of L (see
    :class:`~softloco.bodies.AnguilliformWidth` and ``AnguilliformHeight``): ``head_width``,
    ``tail_start``, ``tail_width``, ``fin_height``, ``fin_centre``. Gait: ``amplitude`` H / L
    (the nominal tail amplitude of Carling's midline, >= 0), ``wavelength`` lambda (m, > 0),
    ``frequency`` f (Hz, > 0), ``ramp_cycles`` (>= 0). Water: ``fluid_density`` (kg/m^3).
    """

    length: float = 0.3
    density: float = 1000.0
    bending_stiffness: float = 2e-3
    bending_damping: float = 2e-6
    head_width: float = 0.04
    tail_start: float = 0.95
    tail_width: float = 0.01
    fin_height: float = 0.08
    fin_centre: float = 0.51
    amplitude: float = 0.125
    wavelength: float = 0.3
    frequency: float = 2.0
    ramp_cycles: float = 1.0
    fluid_density: float = 1000.0

    def __post_init__(self):
        positive = ("length", "density", "wavelength", "frequency", "fluid_density")
        for name, value in asdict(self).items():
            as_number(value, name, ModelError, minimum=0.0, inclusive=name not in positive)
        _ = self.width_profile, self.height_profile      # the profile fractions, checked

    @property
    def width_profile(self):
        """The half-width a(X) (m, along n, lateral)."""
        return AnguilliformWidth(self.length, self.head_width, self.tail_start, self.tail_width)

    @property
    def height_profile(self):
        """The half-height b(X) (m, along a, vertical): it sets the lateral added mass."""
        return AnguilliformHeight(self.length, self.fin_height, self.fin_centre)

    @property
    def period(self):
        """T = 1 / f, s."""
        return 1.0 / self.frequency

    @property
    def wave_speed(self):
        """V = f lambda, m/s."""
        return self.frequency * self.wavelength

    def envelope(self):
        """The curvature envelope A(X) = k^2 H (X/L + 0.03125) / 1.03125 (1/m)."""
        k = 2.0 * math.pi / self.wavelength
        scale = k * k * self.amplitude * self.length / (1.0 + CARLING_OFFSET)
        return PolynomialEnvelope((scale * CARLING_OFFSET, scale / self.length))

    def wave(self):
        """The imposed :class:`~softloco.integrate.beam_laws.CurvatureWave` (K3)."""
        return CurvatureWave(self.envelope(), self.frequency, self.wavelength,
                             ramp=self.ramp_cycles * self.period)


def eel_beam(p):
    """The eel as a planar Kirchhoff beam (bending K3 only, eq. 39) of elliptic sections."""
    return Beam(length=p.length, section=EllipticSection(p.width_profile, p.height_profile),
                density=p.density, stiffness=(1.0, 1.0, 1.0, 1.0, 1.0, p.bending_stiffness),
                damping=(0.0, 0.0, 0.0, 0.0, 0.0, p.bending_damping), strains="planar-bending")


def build_model(p, segments=30, gauss_points=4):
    """The eel as a :class:`~softloco.model.Model`: ``segments`` rigid segments, the nose
    segment as the free-floating reference body, no gravity (neutrally buoyant)."""
    builder = ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam(BEAM, eel_beam(p),
                     discretization=GeometricallyExact(segments=segments, gauss_points=gauss_points))
    return builder.build()


def loads(p, drag=False, friction_coefficient=0.01, form_coefficient=1.0, flow_couple="derived"):
    """Elongated-body hydrodynamics in still water (with its wake wrench) and, with ``drag``,
    resistive drag."""
    out = [ElongatedBodyHydrodynamics(BEAM, fluid_density=p.fluid_density, wake=True,
                                      flow_couple=flow_couple)]
    if drag:
        out.append(ResistiveDrag(BEAM, fluid_density=p.fluid_density,
                                 friction_coefficient=friction_coefficient,
                                 form_coefficient=form_coefficient))
    return out


@dataclass
class EelRun:
    """A swimming run: parameters, model, loads, trajectory, midlines (ns, 41, 3) world frame
    from the nose to the tail tip (:func:`midlines`), centre of mass (ns, 3), the power,
    energy, momentum and force series (:func:`balances`) and the metrics (:func:`metrics`)."""

    parameters: EelParameters
    model: object
    loads: list
    trajectory: object
    midline: np.ndarray
    centre_of_mass: np.ndarray
    power: dict
    metrics: dict


def midlines(model, trajectory, points=41):
    """Midline positions (ns, points, 3), world frame, evenly spaced from the nose to the tail
    tip (:func:`~softloco.bodies.beam_shape_series`)."""
    X = np.linspace(0.0, model.beam_layout(BEAM).beam.length, points)
    return beam_shape_series(model, trajectory, BEAM, X)[1][:, :, :3, 3]


def tail_kinematics(model, trajectory):
    """The tail tip's world velocity (ns, 3) and the tail segment's axis s (ns, 3), world."""
    layout = model.beam_layout(BEAM)
    last = model.body_index(layout.segment_bodies[-1])
    arm = np.array([layout.h, 0.0, 0.0])
    velocity, axis = np.empty((len(trajectory), 3)), np.empty((len(trajectory), 3))
    for i in range(len(trajectory)):
        k = forward_kinematics(model, trajectory.state(i))
        R, eta = k.body_pose[last, :3, :3], k.body_twist[last]
        velocity[i] = R @ (eta[:3] + np.cross(eta[3:], arm))
        axis[i] = R[:, 0]
    return velocity, axis


class _Sections:
    """The material points of the hydrodynamic load ``hydrodynamics`` on ``model``: what the
    energy and momentum balances need of them at one state."""

    def __init__(self, model, hydrodynamics):
        self.model, self.load = model, hydrodynamics
        points = model.point_set(hydrodynamics.body)
        self.first, self.count = points.first, points.count
        self.added = hydrodynamics.rows(model)[0].added[:points.count]
        self.weight = model.point_table.weight[points.first:points.first + points.count]

    def at(self, state):
        """``(stored, momentum, propulsion)`` at ``state``: the energies (3,) J (body kinetic,
        elastic, fluid ``sum_k w_k eta_k^T A_k eta_k / 2``, eta_k the section twists, A_k the
        section added inertia, w_k the quadrature weights); the momentum (3,) of the body and
        the fluid impulse ``sum_k w_k R_k (A_k eta_k)_f`` (world, kg m/s); and the propulsive
        force (3,) world N: the reactive force less ``-d/dt`` of that impulse, i.e. the tail
        wrench (eq. 44) and the distributed force excluding the added-mass reaction, plus
        ``sum_k w_k R_k (Omega_k x (A_k eta_k)_f)`` (zero without the couple of eq. 48)."""
        model = self.model
        inv = invariants(model, state)
        k = forward_kinematics(model, state)
        motion, scratch = self.load.evaluate(0.0, model, k.body_pose, k.body_twist, state.q,
                                             state.dq)[:2]
        rows = slice(self.first, self.first + self.count)
        eta, R, w = motion.twist[rows], motion.pose[rows, :3, :3], self.weight
        impulse = np.einsum("kij,kj->ki", self.added, eta)
        fluid = 0.5 * np.einsum("k,ki,ki->", w, eta, impulse)
        turning = np.einsum("k,kab,kb->a", w, R, np.cross(eta[:, 3:], impulse[:, :3]))
        force = resultant(motion, scratch.density, model.point_table.weight, self.first,
                          self.count + 1, np.zeros(3))[0]
        momentum = inv.spatial_momentum[:3] + np.einsum("k,kab,kb->a", w, R, impulse[:, :3])
        return (np.array([inv.kinetic_energy, inv.elastic_energy, fluid]), momentum,
                force + turning)

    def rates(self, trajectory, index):
        """d/dt of the energies (3,) W and of the momentum (3,) N of :meth:`at` at sample
        ``index``: central differences over a time step of 1e-6 of the strain's time scale
        along the trajectory's tangent (its recorded accelerations, to second order), so of
        the model's own equations at that state, free of the integrator's error."""
        state = trajectory.state(index)
        acceleration, ddq = trajectory.base_acceleration[index], trajectory.ddq[index]
        scale = max(np.abs(state.q).max(), 1e-12) / max(np.abs(state.dq).max(), 1e-12)
        h = 1e-6 * min(scale, 1.0)
        shifted = [State(state.base_pose @ exp_se3(d * state.base_twist + 0.5 * d * d
                                                   * acceleration),
                         state.base_twist + d * acceleration,
                         state.q + d * state.dq + 0.5 * d * d * ddq, state.dq + d * ddq)
                   for d in (h, -h)]
        (e_plus, p_plus, _), (e_minus, p_minus, _) = (self.at(x) for x in shifted)
        return (e_plus - e_minus) / (2.0 * h), (p_plus - p_minus) / (2.0 * h)


def _point_power(load, model, trajectory, index):
    """Power (W) of a point load on the body at sample ``index`` (its motion's twists)."""
    state = trajectory.state(index)
    k = forward_kinematics(model, state)
    motion, scratch = load.evaluate(float(trajectory.time[index]), model, k.body_pose,
                                    k.body_twist, state.q, state.dq)[:2]
    points = model.point_set(load.body)
    count = points.count + (points.end >= 0)
    return resultant(motion, scratch.density, model.point_table.weight, points.first, count,
                     np.zeros(3))


def balances(model, run_loads, trajectory, rates=False):
    """Instantaneous power, energy, momentum and force series of a run (ns samples):

    ``actuation`` sum tau_j dq_j over the imposed strain joints (the actuators' power, W);
    ``internal`` dq^T C dq, the joints' Kelvin-Voigt dissipation; ``wake`` the energy shed per
    unit time into the wake, ``-F(l) . eta_r(l)`` (eq. 44); ``drag`` the power dissipated by
    resistive drag (``-`` its power on the body; zero without); the stored energies
    ``kinetic`` (body), ``elastic``, ``fluid`` (added-mass kinetic energy, J); ``momentum``
    (ns, 3) body momentum plus fluid impulse, ``propulsion`` (ns, 3) the propulsive force and
    ``drag_force`` (ns, 3), world (:meth:`_Sections.at`); with ``rates``, ``kinetic_rate``,
    ``elastic_rate``, ``fluid_rate`` and ``momentum_rate`` (:meth:`_Sections.rates`).

    Eqs. 43-48 in still water give two balances: energy, ``actuation = kinetic_rate +
    elastic_rate + fluid_rate + internal + wake + drag`` (the distributed load is ``-A eta_dot
    + ad*_eta (M_f eta)``: the second term does no work and the first is ``-d/dt`` of the
    point's added-mass energy); momentum, ``momentum_rate = propulsion + drag_force``.
    """
    hydrodynamics = run_loads[0]
    ns = len(trajectory)
    dq = trajectory.dq
    damping = np.array([model.joint_damping[j, 0] for j in range(model.nv)])
    out = {"actuation": np.einsum("ij,ij->i", trajectory.joint_torque, dq),
           "internal": np.einsum("j,ij,ij->i", damping, dq, dq),
           "wake": -trajectory.load_reports["wake_power"][:, 0],
           "drag": np.zeros(ns), "drag_force": np.zeros((ns, 3))}
    for load in run_loads[1:]:
        out["drag"] -= [_point_power(load, model, trajectory, i)[2] for i in range(ns)]
        out["drag_force"] += trajectory.load_reports[f"{load.body}.drag_force"]
    sections = _Sections(model, hydrodynamics)
    stored, momentum, propulsion = zip(*(sections.at(trajectory.state(i)) for i in range(ns)),
                                       strict=True)
    out["kinetic"], out["elastic"], out["fluid"] = np.array(stored).T
    out["momentum"], out["propulsion"] = np.array(momentum), np.array(propulsion)
    if rates:
        energy, force = zip(*(sections.rates(trajectory, i) for i in range(ns)), strict=True)
        out["kinetic_rate"], out["elastic_rate"], out["fluid_rate"] = np.array(energy).T
        out["momentum_rate"] = np.array(force)
    return out


def _window(time, period, cycles):
    """Indices of the samples of the last ``cycles`` whole cycles (at least one sample pair)."""
    start = time[-1] - cycles * period
    return np.flatnonzero(time >= start - 1e-9 * period)


def _cycle_mean(time, values):
    """Time mean of ``values`` over the samples ``time`` (trapezoid)."""
    return float(np.trapezoid(values, time) / (time[-1] - time[0]))


def lighthill_tail(time, velocity, axis, heading, speed):
    """Lighthill's (1960) small-amplitude predictions from the tail's motion over ``time``.

    ``velocity`` (n, 3) world velocity of the tail tip, ``axis`` (n, 3) the tail section's
    axis s (nose to tail), ``heading`` (3,) the swimming direction, ``speed`` U (m/s). In the
    frame swimming with the body, x from the nose to the tail (-heading) and h lateral: h_t the
    tail's lateral velocity, h_x = (s . n) / (s . x) its slope, w = h_t + U h_x, means < > over
    ``time`` (their cycle means removed). Returns ``(U_0, eta)``: the zero-thrust speed
    ``sqrt(<h_t^2> / <h_x^2>)`` (mean thrust ``m (<h_t^2> - U^2 <h_x^2>) / 2`` at the tail) and
    the Froude efficiency ``1 - <w^2> / (2 <w h_t>)``, which is ``(1 + U/V)/2`` when the tail
    moves as a pure wave of speed V (h_t = -V h_x).
    """
    lateral = np.cross([0.0, 0.0, 1.0], heading)
    h_t = velocity @ lateral
    h_x = (axis @ lateral) / (-(axis @ heading))
    h_t, h_x = h_t - _cycle_mean(time, h_t), h_x - _cycle_mean(time, h_x)
    w = h_t + speed * h_x
    zero_thrust = math.sqrt(_cycle_mean(time, h_t**2) / _cycle_mean(time, h_x**2))
    efficiency = 1.0 - _cycle_mean(time, w**2) / (2.0 * _cycle_mean(time, w * h_t))
    return zero_thrust, efficiency


def metrics(p, model, trajectory, midline, com, power, measure_cycles=1.0):
    """Swimming figures over the last ``measure_cycles`` cycles (see docs/eel-swimming.md).

    Speed U of the centre of mass (m/s; body lengths per cycle U / (f L)), slip U / V, tail
    amplitude (half the peak-to-peak lateral excursion of the tail tip about the path of the
    centre of mass), Strouhal number 2 f H_tail / U, mean powers (W): actuation, wake,
    internal and drag dissipation, rate of stored energy; cost of transport P / (M U) (J/(kg
    m)) and P / (M g U); Froude efficiency U T / (U T + E) with T the mean reactive thrust and E
    the wake power. T is the mean propulsive force along the swimming direction
    (:meth:`_Sections.at`): the reactive force less ``-d/dt`` of the fluid impulse, whose mean
    vanishes over a periodic cycle; without the couple of eq. 48 it is the tail wrench of eq.
    44 alone (a negative efficiency: a body faster than its zero-thrust speed, slowing down).
    Lighthill's zero-thrust speed and efficiency from the tail's motion
    (:func:`lighthill_tail`) and the travelling-wave efficiency (1 + U/V) / 2.
    """
    time = trajectory.time
    window = _window(time, p.period, measure_cycles)
    t = time[window]
    span = t[-1] - t[0]
    travel = com[window[-1]] - com[window[0]]
    speed = float(np.linalg.norm(travel[:2]) / span) if span > 0 else math.nan
    heading = travel / max(np.linalg.norm(travel), 1e-300)
    lateral = np.cross([0.0, 0.0, 1.0], heading)
    tail = (midline[window, -1] - com[window]) @ lateral
    tail_amplitude = 0.5 * float(np.ptp(tail))
    mass = model.total_mass
    means = {name: _cycle_mean(t, power[name][window])
             for name in ("actuation", "wake", "internal", "drag")}
    stored = sum(power[name][window] for name in ("kinetic", "elastic", "fluid"))
    stored_rate = float((stored[-1] - stored[0]) / span)
    thrust = _cycle_mean(t, power["propulsion"][window] @ heading)
    useful = speed * thrust
    zero_thrust, efficiency = lighthill_tail(t, *(part[window] for part in tail_kinematics(
        model, trajectory)), heading, speed)
    return {
        "duration_s": float(time[-1]),
        "cycles": float(time[-1] / p.period),
        "measured_cycles": float(span / p.period),
        "mass_kg": float(mass),
        "speed_m_s": speed,
        "speed_body_lengths_per_cycle": speed / (p.frequency * p.length),
        "wave_speed_m_s": p.wave_speed,
        "slip_U_over_V": speed / p.wave_speed,
        "tail_amplitude_m": tail_amplitude,
        "tail_amplitude_over_length": tail_amplitude / p.length,
        "strouhal": 2.0 * p.frequency * tail_amplitude / speed if speed > 0 else math.nan,
        "mean_actuation_power_W": means["actuation"],
        "mean_wake_power_W": means["wake"],
        "mean_internal_dissipation_W": means["internal"],
        "mean_drag_dissipation_W": means["drag"],
        "stored_energy_rate_W": stored_rate,
        "energy_balance_residual_W": means["actuation"] - means["wake"] - means["internal"]
        - means["drag"] - stored_rate,
        "mean_thrust_N": thrust,
        "cost_of_transport_J_per_kg_m": means["actuation"] / (mass * speed) if speed > 0
        else math.nan,
        "cost_of_transport": means["actuation"] / (mass * STANDARD_GRAVITY * speed)
        if speed > 0 else math.nan,
        "froude_efficiency": useful / (useful + means["wake"]) if useful + means["wake"] > 0
        else math.nan,
        "lighthill_zero_thrust_speed_m_s": zero_thrust,
        "lighthill_froude_efficiency": efficiency,
        "travelling_wave_efficiency": 0.5 * (1.0 + speed / p.wave_speed),
        "status": trajectory.status,
        "steps": int(trajectory.statistics.steps),
        "wall_time_s": float(trajectory.statistics.wall_time),
    }


def run(parameters=None, duration=None, cycles=12.0, segments=30, gauss_points=4, drag=True,
        friction_coefficient=0.01, form_coefficient=1.0, flow_couple="derived",
        initial_speed=0.0, measure_cycles=1.0, method="radau", rtol=1e-6, atol=1e-9,
        samples_per_cycle=40, output=None, progress=None, overwrite=False):
    """Simulate the eel swimming from rest; returns an :class:`EelRun`.

    ``parameters``: :class:`EelParameters` (default: a 0.3 m eel, Carling's gait at 2 Hz);
    ``duration`` (s) defaults to ``cycles`` tail-beat cycles; ``drag`` (default) adds resistive
    drag (``friction_coefficient``, ``form_coefficient``); without it the straight swimmer of
    an ideal fluid turns away after some ten cycles (the Munk moment, docs/eel-swimming.md);
    ``flow_couple`` as :class:`~softloco.loads.hydrodynamics.ElongatedBodyHydrodynamics`;
    ``initial_speed`` (m/s, head first) starts the body straight at that forward speed
    instead of at rest; metrics over the last ``measure_cycles`` cycles; integrator,
    ``output`` and ``overwrite`` as :func:`softloco.simulate`.
    """
    p = EelParameters() if parameters is None else parameters
    if not isinstance(p, EelParameters):
        raise field_error(ModelError, "parameters", parameters, "must be EelParameters")
    cycles = as_number(cycles, "cycles", ModelError, minimum=0.0)
    measure_cycles = as_number(measure_cycles, "measure_cycles", ModelError, minimum=0.0)
    duration = cycles * p.period if duration is None else as_number(duration, "duration",
                                                                     ModelError, minimum=0.0)
    measure_cycles = min(measure_cycles, duration / p.period)
    model = build_model(p, segments, gauss_points)
    run_loads = loads(p, drag, friction_coefficient, form_coefficient, flow_couple)
    state = State.at_rest(model)
    state = State(state.base_pose, np.array([-as_number(initial_speed, "initial_speed",
                                                        ModelError), 0, 0, 0, 0, 0]),
                  state.q, state.dq)
    samples = max(2, int(round(duration / p.period * samples_per_cycle)) + 1)
    trajectory = simulate(model, state, duration, method=method, rtol=rtol, atol=atol,
                          samples=samples, motions={BEAM: p.wave()}, loads=run_loads,
                          progress=progress, output=output, overwrite=overwrite)
    trajectory.metadata["scenario"] = {
        "name": "eel-swimming", "segments": segments, "gauss_points": gauss_points,
        "drag": drag, "friction_coefficient": friction_coefficient,
        "form_coefficient": form_coefficient, "flow_couple": flow_couple,
        "initial_speed": initial_speed, "parameters": asdict(p)}
    if output is not None:           # again, with the scenario's metadata
        trajectory.save(output, overwrite=True)
    midline = midlines(model, trajectory)
    com = np.array([invariants(model, trajectory.state(i)).center_of_mass
                    for i in range(len(trajectory))])
    power = balances(model, run_loads, trajectory)
    return EelRun(p, model, run_loads, trajectory, midline, com, power,
                  metrics(p, model, trajectory, midline, com, power, measure_cycles))
