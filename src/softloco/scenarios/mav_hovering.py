"""The paper's hovering MAV (Section 7, Figs 4-6): a rigid ellipsoidal body carrying two wings
whose leading edges twist passively (Floating Frame Approach, one torsion mode per wing) while
their stroke is imposed, ``r1 = -r2 = A cos(omega t)``, under quasi-steady aerodynamics (eqs.
40-42) and gravity.

Frames. World: z up, gravity ``-9.81 e_z``. Body frame ``(s0, n0, a0)``: s0 along the wings'
hinge line (lateral), n0 forward-backward, a0 along the ellipsoid's long axis. At rest the wings
lie in the plane (O0, s0, a0) (the paper's wording): each hinges at ``0.5 b a0`` on a revolute
stroke joint about a0, its leading edge along ``+s0`` (right wing) or ``-s0`` (left wing) and
its chord hanging from the leading edge along ``-a0``. At t = 0 the body is pitched by ``pitch``
about s0 (so the paper's initial angular velocity about s0 is a pitch rate, which keeps the
flight mirror-symmetric) and the long axis leans towards ``-n0``'s world image: the MAV's
forward direction. In a wing's section frame ``s`` runs along the span, ``a`` is a0 and the
chord lies along ``-a``: the twist about ``s`` gives the angle of attack.

Two parameter sets (docs/physics.md#mav-parameters): :meth:`MavParameters.paper`, as printed, whose
wings barely twist (about 1.5 deg with G = 30 MPa) and whose weight (0.108 N) exceeds any lift
the model can give (0.043 N); and :meth:`MavParameters.calibrated`, softer and lighter, which
reproduces the paper's twist and lift (Figs 5a, 6) but not its climb (docs/reproduction.md).
A third, :meth:`MavParameters.controlled`, is the variant that hovers under the hover
controller of :mod:`softloco.scenarios.mav_control` (``run(..., control=HoverControl())``).
"""

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from softloco.bodies import (
    Beam,
    CantileverModes,
    CircularSection,
    EllipticProfile,
    FloatingFrame,
    GeometricallyExact,
)
from softloco.bodies.readout import beam_length, beam_shape, beam_shape_series
from softloco.errors import ModelError, field_error
from softloco.integrate import Harmonic, simulate
from softloco.loads.aerodynamics import QuasiSteadyAerodynamics
from softloco.model import ModelBuilder, RevoluteJoint, RigidInertia, translation
from softloco.scenarios.mav_control import hover_metrics
from softloco.spatial.lie import exp_so3
from softloco.state import State
from softloco.validation import as_float_array, as_number

WINGS = ("right_wing", "left_wing")
HUBS = ("right_hinge", "left_hinge")
STROKES = ("right_stroke", "left_stroke")


@dataclass(frozen=True)
class MavParameters:
    """Physical parameters of the MAV, SI units (defaults: the paper's printed values).

    body_mass (kg), half_width ``a`` along s0 and n0 and half_length ``b`` along a0 (m) of the
    ellipsoid; span ``l`` (m) and root chord ``c0`` (m) of the elliptic wing
    ``c(X) = c0 sqrt(1 - (X/l)^2)``; leading-edge ``edge_radius`` (m), ``edge_density``
    (kg/m^3), ``shear_modulus`` G (Pa) and ``torsion_damping`` (viscous constant of the twist
    strain, N m^2 s); stroke ``amplitude`` (rad), ``frequency`` (Hz) and ``ramp_cycles`` (the
    stroke is ramped in over that many cycles); ``pitch`` (rad) and
    ``initial_twist`` eta_0(0) (6,) body frame ``[m/s; rad/s]``; ``air_density`` (kg/m^3, not
    given in the paper); ``gravity`` (m/s^2); ``name`` of the set.
    """

    name: str = "paper"
    body_mass: float = 8.6e-3
    half_width: float = 8.5e-3
    half_length: float = 28e-3
    span: float = 0.07
    root_chord: float = 31.5e-3
    edge_radius: float = 2e-3
    edge_density: float = 1400.0
    shear_modulus: float = 30e6
    torsion_damping: float = 0.0
    amplitude: float = math.radians(50.0)
    frequency: float = 25.0
    ramp_cycles: float = 1.0
    pitch: float = 0.33
    initial_twist: tuple = (0.0, 0.0, 0.0245, 0.024, 0.0, 0.0)
    air_density: float = 1.2
    gravity: float = 9.81

    @classmethod
    def paper(cls):
        """The parameters as printed in the paper (Section 7)."""
        return cls()

    @classmethod
    def calibrated(cls):
        """A softer, lighter MAV: G = 0.8 MPa (first torsion mode near 85 Hz), which gives the
        paper's twist (measured over 10 cycles: 40.5 deg, lagging the stroke by 84.7 deg; the
        paper shows about 40 and 78 deg), and a body of 0.86 g
        (the printed 8.6e-3 kg read as 0.86e-3 kg, so that the weight is within reach of the
        lift). Calibration and what it does not reproduce: docs/reproduction.md."""
        return cls(name="calibrated", body_mass=0.86e-3, shear_modulus=0.8e6)

    @classmethod
    def controlled(cls):
        """The MAV of the closed-loop hover (:mod:`softloco.scenarios.mav_control`): the
        calibrated planform with a leading edge one eighth as dense (175 kg/m^3: the mass of a
        thin-walled spar instead of a solid rod, 0.15 g per wing), a 3.0 g body, so that the
        total mass stays the calibrated 3.32 g, and G = 1.0 MPa, so that the tip twist stays
        about 40 deg at the stroke amplitude the hover settles on (about 56 deg). Lighter
        wings on a heavier body rock it less (+-9 deg against +-30 deg), which keeps the lift
        near its tethered value (docs/reproduction.md)."""
        return cls(name="controlled", body_mass=3.0e-3, shear_modulus=1.0e6,
                   edge_density=175.0)

    @property
    def period(self):
        """Stroke period, s."""
        return 1.0 / self.frequency

    def chord(self, X):
        """Chord c(X) (m) of eq. 36 at span abscissae X (m)."""
        return EllipticProfile(self.root_chord, self.span)(X)

    def __post_init__(self):
        for name in ("body_mass", "half_width", "half_length", "span", "root_chord",
                     "edge_radius", "edge_density", "shear_modulus", "frequency", "air_density"):
            as_number(getattr(self, name), name, ModelError, minimum=0.0)
        for name in ("torsion_damping", "gravity", "ramp_cycles"):
            as_number(getattr(self, name), name, ModelError, minimum=0.0, inclusive=True)
        as_float_array(self.initial_twist, (6,), "initial_twist", ModelError)


# DOPRI5's default relative tolerances. Under the hover controller 1e-5 changes none of the
# printed figures: over 25 cycles, against an rtol 1e-10 run, the cycle-mean pitch and altitude
# deviations move by 2.8e-3 deg and 2e-7 m, the rocking, stroke and twist by < 1e-4 deg
# (docs/reproduction.md, speed), at 1131 steps instead of 1800 per 10 cycles.
RTOL_OPEN_LOOP = 1e-6
RTOL_CONTROLLED = 1e-5

PARAMETER_SETS = {"paper": MavParameters.paper, "calibrated": MavParameters.calibrated,
                  "controlled": MavParameters.controlled}


def parameter_set(name, **changes):
    """The parameter set ``name`` ('paper', 'calibrated' or 'controlled') with ``changes``
    applied."""
    if name not in PARAMETER_SETS:
        raise field_error(ModelError, "parameters", name, f"must be one of {sorted(PARAMETER_SETS)}")
    return replace(PARAMETER_SETS[name](), **changes)


def wing_beam(p):
    """The leading edge of a wing: a circular beam that only twists (G J_t its stiffness)."""
    return Beam(length=p.span, section=CircularSection(p.edge_radius), density=p.edge_density,
                young_modulus=3.0 * p.shear_modulus, shear_modulus=p.shear_modulus,
                damping=(0.0, 0.0, 0.0, p.torsion_damping, 0.0, 0.0), strains="torsion")


def _rotation_columns(s, n):
    s, n = np.asarray(s, dtype=float), np.asarray(n, dtype=float)
    g = np.eye(4)
    g[:3, :3] = np.column_stack((s, n, np.cross(s, n)))
    return g


def build_model(p, wing_model="ffa", segments=10, torsion_modes=1):
    """The MAV as a :class:`~softloco.model.Model`: base ``body``, hubs ``right_hinge`` and
    ``left_hinge`` on the stroke joints ``right_stroke`` / ``left_stroke`` (about a0), and the
    wings ``right_wing`` / ``left_wing`` clamped to the hubs, as floating-frame bodies with
    ``torsion_modes`` cantilever torsion modes (``wing_model='ffa'``; one is the paper's choice)
    or as geometrically exact chains of ``segments`` twisting segments (``'gea'``)."""
    if wing_model not in ("ffa", "gea"):
        raise field_error(ModelError, "wing_model", wing_model, "must be 'ffa' or 'gea'")
    a, b, m0 = p.half_width, p.half_length, p.body_mass
    builder = ModelBuilder(gravity=(0.0, 0.0, -p.gravity))
    I_s = m0 * (a * a + b * b) / 5.0
    builder.add_base("body", RigidInertia(m0, rotational_inertia=np.diag([I_s, I_s, 2 * m0 * a * a / 5])))
    # one smooth torsion mode: 6 Gauss points integrate its inertia terms to ~1e-10 (12 by
    # default), 4 its loads; more modes oscillate faster along the span and need more points
    modes = CantileverModes(p.span, torsion=torsion_modes)
    discretization = (FloatingFrame(modes, inertia_points=6 * torsion_modes,
                                    load_points=4 * torsion_modes)
                      if wing_model == "ffa"
                      else GeometricallyExact(segments=segments))
    # the hubs carry no physical mass: a gram's millionth keeps the inertia positive
    hub = RigidInertia(1e-9, rotational_inertia=1e-15 * np.eye(3))
    for wing, hinge, stroke, side in zip(WINGS, HUBS, STROKES, (1.0, -1.0), strict=True):
        builder.add_body(hinge, "body", RevoluteJoint((0.0, 0.0, 1.0)), hub,
                         placement=translation((0.0, 0.0, 0.5 * b)), joint_name=stroke)
        # span s along side * s0, n along side * n0, so that a = s x n = a0
        placement = _rotation_columns((side, 0.0, 0.0), (0.0, side, 0.0))
        builder.add_beam(wing, wing_beam(p), parent=hinge, placement=placement,
                         discretization=discretization)
    return builder.build()


def initial_state(model, p):
    """At the origin, pitched by ``p.pitch`` about s0, with the twist ``p.initial_twist``."""
    pose = np.eye(4)
    pose[:3, :3] = exp_so3(np.array([p.pitch, 0.0, 0.0]))
    return State(pose, np.array(p.initial_twist, dtype=float), np.zeros(model.nq), np.zeros(model.nv))


def stroke_laws(p):
    """``r1 = -r2 = A cos(omega t)`` ramped in over ``p.ramp_cycles`` cycles (on the position:
    docs/physics.md#stroke-ramp)."""
    ramp = p.ramp_cycles * p.period
    return {STROKES[0]: Harmonic(p.amplitude, p.frequency, ramp=ramp),
            STROKES[1]: Harmonic(-p.amplitude, p.frequency, ramp=ramp)}


def forward_direction(p):
    """World direction (3,) of the MAV's forward flight: where its long axis leans at t = 0."""
    return np.array([0.0, -math.copysign(1.0, p.pitch), 0.0])


def aerodynamic_loads(p, coefficients="paper", rotational=False, added_mass=False):
    """The quasi-steady load on both wings (eqs. 40-42); the paper's run: steady terms only.
    Reports ``<wing>.lift`` (world +z) and ``<wing>.drag`` (against the forward direction)."""
    return [QuasiSteadyAerodynamics(WINGS, chord=p.chord, chord_direction=(0.0, 0.0, -1.0),
                                    air_density=p.air_density, coefficients=coefficients,
                                    rotational=rotational, added_mass=added_mass,
                                    forward=tuple(forward_direction(p)))]


def tip_twist(model, trajectory, wing):
    """Twist angle (ns,) rad of the wing's tip section about the span, relative to its root
    clamp (either wing model, from :func:`~softloco.bodies.beam_shape_series`), unwrapped in
    time."""
    _, frames = beam_shape_series(model, trajectory, wing, [beam_length(model, wing)],
                                  relative=True)
    R = frames[:, 0, :3, :3]
    return np.unwrap(np.arctan2(R[:, 2, 1], R[:, 1, 1]))


def section_frames(model, state, wing, X):
    """World frames (n, 4, 4) of the wing's leading-edge sections at span abscissae X (n,) m."""
    return beam_shape(model, state, wing, X).frames


def wing_outline(model, state, wing, p, points=12):
    """Leading and trailing edges (points, 3) of the wing in world coordinates, m."""
    X = np.linspace(0.0, p.span, points)
    frames = section_frames(model, state, wing, X)
    leading = frames[:, :3, 3]
    trailing = leading - frames[:, :3, 2] * p.chord(X)[:, None]
    return leading, trailing


def _cycle_mean(time, value, start, stop):
    mask = (time >= start - 1e-12) & (time <= stop + 1e-12)
    return float(np.trapezoid(value[mask], time[mask]) / (time[mask][-1] - time[mask][0]))


def phase_lag(time, stroke, twist, frequency, start):
    """Phase (deg) by which ``twist`` lags ``stroke`` at the fundamental ``frequency`` (Hz), from
    their Fourier coefficients over the whole cycles after ``start`` (s)."""
    cycles = math.floor((time[-1] - start) * frequency + 1e-9)
    if cycles < 1:
        return math.nan
    mask = (time >= start - 1e-12) & (time <= start + cycles / frequency + 1e-12)
    t, w = time[mask], 2 * math.pi * frequency
    phasor = [np.trapezoid(x[mask] * np.exp(-1j * w * t), t) for x in (stroke, twist)]
    lag = math.degrees(np.angle(phasor[0]) - np.angle(phasor[1]))
    return (lag + 180.0) % 360.0 - 180.0


@dataclass
class MavRun:
    """A hovering run: the parameters, the model, the trajectory, the stroke and tip-twist
    angles (ns, 2) rad per wing, the metrics (:func:`metrics`) and the hover controller
    (None: open loop)."""

    parameters: MavParameters
    model: object
    trajectory: object
    stroke: np.ndarray
    twist: np.ndarray
    metrics: dict
    control: object = None


def metrics(p, model, trajectory, stroke, twist):
    """Twist amplitude (deg) and its lag behind the stroke (deg) at the stroke frequency, mean
    lift and drag (N, both wings) over the cycles after the ramp, climb and drift (m) of the body
    over the run, final and total ``(x, y, z)``, and the integrator's statistics."""
    time = trajectory.time
    start = p.ramp_cycles * p.period      # after the ramp
    steady = time >= start - 1e-12
    has_cycles = time[-1] > start + 1e-12
    position = trajectory.base_pose[:, :3, 3]
    reports = trajectory.load_reports
    lift = sum(reports[f"{wing}.lift"] for wing in WINGS)
    drag = sum(reports[f"{wing}.drag"] for wing in WINGS)
    nan = math.nan
    out = {
        "parameters": p.name,
        "duration_s": float(time[-1]),
        "twist_amplitude_deg": float(math.degrees(0.5 * np.ptp(twist[steady, 0]))) if has_cycles else nan,
        "twist_phase_lag_deg": phase_lag(time, stroke[:, 0], twist[:, 0], p.frequency, start),
        "mean_lift_N": _cycle_mean(time, lift, start, time[-1]) if has_cycles else nan,
        "mean_drag_N": _cycle_mean(time, drag, start, time[-1]) if has_cycles else nan,
        "weight_N": float(model.total_mass * p.gravity),
        "climb_m": float(position[-1, 2] - position[0, 2]),
        "forward_drift_m": float((position[-1] - position[0]) @ forward_direction(p)),
        "lateral_drift_m": float(position[-1, 0] - position[0, 0]),
        "max_abs_twist_deg": float(math.degrees(np.abs(twist).max())),
        "status": trajectory.status,
        "steps": int(trajectory.statistics.steps),
        "wall_time_s": float(trajectory.statistics.wall_time),
    }
    return out


def run(parameters="calibrated", duration=None, cycles=10, wing_model="ffa", segments=10,
        torsion_modes=1, coefficients="paper", rotational=False, added_mass=False, tethered=False,
        method="dopri5", rtol=None, atol=1e-9, samples_per_cycle=40, output=None, progress=None,
        overwrite=False, control=None):
    """Simulate the hovering MAV; returns a :class:`MavRun`.

    ``parameters``: 'paper', 'calibrated' or a :class:`MavParameters`; ``duration`` (s) defaults
    to ``cycles`` stroke periods (the paper shows 10, 0.4 s); ``wing_model`` 'ffa'
    (``torsion_modes`` per wing) or 'gea' (``segments`` per wing); aerodynamic options as
    :class:`QuasiSteadyAerodynamics`;
    ``tethered`` holds the body still at its initial pose (a force-balance experiment); integrator
    options as :func:`softloco.simulate` (``rtol`` defaults to :data:`RTOL_OPEN_LOOP`, or to
    :data:`RTOL_CONTROLLED` under ``control``); ``output`` an HDF5 result file (written even if the
    run diverges; ``overwrite`` as :func:`softloco.simulate`); ``control`` a
    :class:`~softloco.scenarios.mav_control.HoverControl` flies the MAV under feedback through
    its stroke (its figures join the metrics), None (the default) open loop, as the paper.
    """
    p = parameter_set(parameters) if isinstance(parameters, str) else parameters
    if not isinstance(p, MavParameters):
        raise field_error(ModelError, "parameters", parameters, "must be a name or MavParameters")
    duration = cycles * p.period if duration is None else float(duration)
    if rtol is None:
        rtol = RTOL_OPEN_LOOP if control is None else RTOL_CONTROLLED
    model = build_model(p, wing_model, segments, torsion_modes)
    samples = max(2, int(round(duration * p.frequency * samples_per_cycle)) + 1)
    state = initial_state(model, p)
    if tethered:
        state = State(state.base_pose, np.zeros(6), state.q, state.dq)
    motions = stroke_laws(p)
    if control is not None:
        motions[model.body_names[0]] = control.law(state.base_pose[:3, 3])
    trajectory = simulate(model, state, duration, method=method, rtol=rtol,
                          atol=atol, samples=samples, motions=motions,
                          loads=aerodynamic_loads(p, coefficients, rotational, added_mass),
                          fixed_base=tethered, progress=progress, output=output,
                          overwrite=overwrite)
    trajectory.metadata["scenario"] = {"name": "mav-hovering", "wing_model": wing_model,
                                       "segments": segments, "torsion_modes": torsion_modes,
                                       "coefficients": coefficients, "rotational": rotational,
                                       "tethered": tethered,
                                       "added_mass": added_mass, "parameters": asdict(p),
                                       "control": None if control is None
                                       else control.describe()}
    stroke = np.column_stack([trajectory.q[:, model.joint_slice(s)][:, 0] for s in STROKES])
    twist = np.column_stack([tip_twist(model, trajectory, wing) for wing in WINGS])
    if output is not None:           # again, with the scenario's metadata
        trajectory.save(output)
    figures = metrics(p, model, trajectory, stroke, twist)
    if control is not None:
        figures.update(hover_metrics(p, control, trajectory, stroke, twist))
        figures["judged_twist_phase_lag_deg"] = phase_lag(
            trajectory.time, stroke[:, 0], twist[:, 0], p.frequency, figures["judged_from_s"])
    return MavRun(p, model, trajectory, stroke, twist, figures, control)
