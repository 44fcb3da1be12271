"""The paper's dead fish in a Karman vortex street (Section 8, Fig. 7): a passive, neutrally
buoyant planar Kirchhoff beam (Geometrically Exact Approach, 50 segments, 6 Gauss points) in the
flow of eq. 38, under the large-amplitude elongated-body hydrodynamics of eqs. 43-48.

Frames. World: the swimming plane is (x, y), the stream flows along +x, the street's
centreline is y = 0. The reference body is the nose segment (X = 0); at t = 0 the fish is at rest
relative to the ground, its nose at the origin on the centreline, its body along +x (head
upstream). Sections: ``s`` along the body, ``n`` lateral (world y at rest), ``a`` = world z.

The fish's profile is not in the paper (docs/physics.md#a6-fish-profile): :class:`FishParameters` carries a
documented surrogate (about 40 g of body and 84 g of lateral added mass). The elongated-body
theory is inviscid; an optional :class:`~softloco.loads.drag.ResistiveDrag` (off in the paper's
setting) adds skin friction and form drag.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np

from softloco.bodies import Beam, BluntProfile, EllipticSection, GeometricallyExact
from softloco.dynamics.kinematics import forward_kinematics
from softloco.errors import ModelError, field_error
from softloco.integrate import simulate
from softloco.loads.drag import ResistiveDrag
from softloco.loads.flows import KarmanVortexStreet, UniformFlow
from softloco.loads.hydrodynamics import ElongatedBodyHydrodynamics
from softloco.model import ModelBuilder
from softloco.state import State
from softloco.validation import as_number

BEAM = "fish"


@dataclass(frozen=True)
class FishParameters:
    """The fish and its flow, SI units (defaults: the paper's values and our surrogate profile).

    Body: ``length`` (m), ``density`` (kg/m^3), bending stiffness ``k_F`` (N m^2) and damping
    ``f_F`` (N m^2 s) of eq. 39. Surrogate profile (A6): the half-height rises elliptically from
    ``nose_ratio`` of its peak at the (blunt) nose to ``peak_half_height`` at ``peak_at`` l,
    tapers linearly to ``peduncle_ratio`` of it at ``peduncle_at`` l, then the caudal fin rises
    linearly to ``fin_ratio`` of the peak at the tail; the half-width rises alike to
    ``peak_half_width`` and tapers linearly to ``tail_width_ratio`` of it. Flow (eq. 38, A1-A4):
    ``free_stream`` (m/s), ``circulation`` (m^2/s), streamwise ``spacing`` L and row ``gap`` D
    (m), ``vortices`` count, regularized ``core_radius`` (m), street ``phase`` x0 (m).
    ``fluid_density`` (kg/m^3).
    """

    length: float = 0.178
    density: float = 1000.0
    k_F: float = 1.07e-3
    f_F: float = 3.6e-7
    peak_half_height: float = 18e-3
    peak_half_width: float = 9e-3
    peak_at: float = 0.25
    peduncle_at: float = 0.85
    peduncle_ratio: float = 0.25
    fin_ratio: float = 0.65
    tail_width_ratio: float = 0.1
    nose_ratio: float = 0.1
    free_stream: float = 0.57
    circulation: float = 0.05
    spacing: float = 0.208
    gap: float = 0.07
    vortices: int = 64
    core_radius: float = 0.015
    phase: float = 0.0
    fluid_density: float = 1000.0

    def __post_init__(self):
        for name, value in asdict(self).items():
            as_number(value, name, ModelError, minimum=None if name == "phase" else 0.0)
        if not 0 < self.peak_at < self.peduncle_at < 1:
            raise field_error(ModelError, "peak_at, peduncle_at", (self.peak_at, self.peduncle_at),
                              "must satisfy 0 < peak_at < peduncle_at < 1")

    @property
    def height_profile(self):
        """The half-height b(X) (m) along a (the vertical) of the surrogate profile."""
        return BluntProfile(self.length, self.peak_half_height, self.peak_at, self.nose_ratio,
                            ((self.peduncle_at, self.peduncle_ratio), (1.0, self.fin_ratio)))

    @property
    def width_profile(self):
        """The half-width a(X) (m) along n (lateral) of the surrogate profile."""
        return BluntProfile(self.length, self.peak_half_width, self.peak_at, self.nose_ratio,
                            ((1.0, self.tail_width_ratio),))

    def half_height(self, X):
        """Half-height b(X) (m) at abscissae X (m), :attr:`height_profile`."""
        return self.height_profile(X)

    def half_width(self, X):
        """Half-width a(X) (m) at abscissae X (m), :attr:`width_profile`."""
        return self.width_profile(X)

    def street(self, vortices=True):
        """The Karman vortex street of eq. 38, or (``vortices=False``) the uniform stream
        ``free_stream`` alone."""
        if not vortices:
            return UniformFlow((self.free_stream, 0.0, 0.0))
        return KarmanVortexStreet(free_stream=self.free_stream, circulation=self.circulation,
                                  spacing=self.spacing, gap=self.gap, count=self.vortices,
                                  core_radius=self.core_radius, phase=self.phase)

    @property
    def vortex_speed(self):
        """v_c = v_inf - (Gamma / 2L) tanh(pi D / L), m/s."""
        return self.free_stream - self.circulation / (2 * self.spacing) * math.tanh(
            math.pi * self.gap / self.spacing)

    @property
    def passage_frequency(self):
        """omega_s = 2 pi v_c / L, rad/s."""
        return 2 * math.pi * self.vortex_speed / self.spacing


def fish_beam(p):
    """The fish as a planar inextensible Kirchhoff beam (bending K3 only), eq. 39."""
    return Beam(length=p.length, section=EllipticSection(p.width_profile, p.height_profile),
                density=p.density, stiffness=(1.0, 1.0, 1.0, 1.0, 1.0, p.k_F),
                damping=(0.0, 0.0, 0.0, 0.0, 0.0, p.f_F), strains="planar-bending")


def build_model(p, segments=50, gauss_points=6):
    """The fish as a :class:`~softloco.model.Model`: ``segments`` rigid segments, the nose
    segment as the reference body, no gravity (neutrally buoyant, horizontal plane)."""
    builder = ModelBuilder(gravity=(0.0, 0.0, 0.0))
    builder.add_beam(BEAM, fish_beam(p),
                     discretization=GeometricallyExact(segments=segments, gauss_points=gauss_points))
    return builder.build()


def loads(p, flow, wake=True, flow_couple="derived", drag=False, friction_coefficient=0.01,
          form_coefficient=1.0):
    """The hydrodynamic loads: elongated-body theory in ``flow``, and optionally resistive drag."""
    out = [ElongatedBodyHydrodynamics(BEAM, flow=flow, fluid_density=p.fluid_density, wake=wake,
                                      flow_couple=flow_couple)]
    if drag:
        out.append(ResistiveDrag(BEAM, flow=flow, fluid_density=p.fluid_density,
                                 friction_coefficient=friction_coefficient,
                                 form_coefficient=form_coefficient))
    return out


def body_positions(model, trajectory):
    """Centre-line positions (ns, m, 3) world frame at the segment nodes and the tail."""
    layout = model.beam_layout(BEAM)
    bodies = [model.body_index(name) for name in layout.segment_bodies]
    out = np.empty((len(trajectory), len(bodies) + 1, 3))
    tip = np.array([layout.h, 0.0, 0.0, 1.0])
    for i in range(len(trajectory)):
        poses = forward_kinematics(model, trajectory.state(i)).body_pose
        out[i, :-1] = poses[bodies, :3, 3]
        out[i, -1] = (poses[bodies[-1]] @ tip)[:3]
    return out


def dominant_frequency(time, signal):
    """Angular frequency (rad/s) of the largest Fourier peak of ``signal`` (mean removed), from
    a uniformly resampled, Hann-windowed, zero-padded FFT."""
    t = np.linspace(time[0], time[-1], len(time))
    x = np.interp(t, time, signal)
    x = (x - x.mean()) * np.hanning(len(x))
    n = 16 * len(x)
    spectrum = np.abs(np.fft.rfft(x, n))
    spectrum[0] = 0.0
    return 2 * math.pi * np.fft.rfftfreq(n, t[1] - t[0])[np.argmax(spectrum)]


@dataclass
class FishRun:
    """A dead-fish run: parameters, model, trajectory, centre lines (ns, m, 3), the flow and
    the metrics (:func:`metrics`)."""

    parameters: FishParameters
    model: object
    trajectory: object
    centre_line: np.ndarray
    flow: object
    vortices: bool
    metrics: dict


#: how close (relative) the body's dominant lateral frequency must be to the passage or the
#: encounter frequency for the Karman gait's lock
GAIT_LOCK_TOLERANCE = 0.15


def karman_gait(p, time, nose, upstream):
    """Whether the fish shows the Karman gait (Liao et al. 2003, Beal et al. 2006): its lateral
    oscillation locked to the vortices and its nose held between the rows.

    ``time`` (ns,) s, ``nose`` (ns, 3) m the nose's world positions, ``upstream`` its mean
    upstream speed (m/s). The body's dominant lateral angular frequency (rad/s, of the nose's
    y) is compared with the passage frequency ``omega_s`` and with the encounter frequency
    ``2 pi (v_c + upstream) / L`` of a fish moving upstream through the street; locked when it
    is within :data:`GAIT_LOCK_TOLERANCE` of either. The share of the lateral spectral power
    within that band of ``omega_s`` (Hann window, 0 to 1) says how much of the motion is the
    locked part (the band widened to the window's main lobe, 2 bins, when that is wider: a
    pure tone at ``omega_s`` then scores about 1). Between the rows: the nose's largest
    lateral excursion (m) below the rows' ``D / 2``."""
    y = nose[:, 1]
    dominant = float(dominant_frequency(time, y))
    encounter = 2 * math.pi * (p.vortex_speed + upstream) / p.spacing
    t = np.linspace(time[0], time[-1], len(time))
    x = np.interp(t, time, y)
    x = (x - x.mean()) * np.hanning(len(x))
    power = np.abs(np.fft.rfft(x, 16 * len(x))) ** 2
    omega = 2 * math.pi * np.fft.rfftfreq(16 * len(x), t[1] - t[0])
    # the band: the lock tolerance, or the Hann window's main lobe (2 bins) on a short run
    half_width = max(GAIT_LOCK_TOLERANCE * p.passage_frequency, 4 * math.pi / (t[-1] - t[0]))
    band = np.abs(omega - p.passage_frequency) <= half_width
    locked = any(abs(dominant / f - 1.0) <= GAIT_LOCK_TOLERANCE
                 for f in (p.passage_frequency, encounter))
    wander = float(np.abs(y).max())
    return {
        "gait_lateral_frequency_rad_s": dominant,
        "gait_encounter_frequency_rad_s": float(encounter),
        "gait_frequency_ratio": dominant / p.passage_frequency,
        "gait_power_share_at_passage": float(power[band].sum() / power[1:].sum())
        if power[1:].sum() > 0 else math.nan,
        "gait_locked": bool(locked),
        "gait_nose_wander_m": wander,
        "gait_row_half_gap_m": 0.5 * p.gap,
        "gait_between_rows": bool(wander < 0.5 * p.gap),
        "karman_gait": bool(locked and wander < 0.5 * p.gap),
    }


def metrics(p, trajectory, centre_line, vortices, settle=0.0):
    """Upstream speed of the nose (m/s, positive upstream = -x) over the run after ``settle``
    seconds, relative to the ground and to the street (whose vortices move downstream at v_c);
    lateral oscillation of the tail (half peak-to-peak, m) and its dominant angular frequency
    against omega_s; in the street, the Karman-gait figures (:func:`karman_gait`)."""
    time = trajectory.time
    mask = time >= settle - 1e-12
    nose, tail = centre_line[:, 0], centre_line[:, -1]
    span = time[mask][-1] - time[mask][0]
    upstream = -(nose[mask][-1, 0] - nose[mask][0, 0]) / span if span > 0 else math.nan
    out = {
        "vortices": bool(vortices),
        "duration_s": float(time[-1]),
        "vortex_periods": float(time[-1] * p.passage_frequency / (2 * math.pi)),
        "upstream_displacement_m": float(-(nose[-1, 0] - nose[0, 0])),
        "mean_upstream_speed_ground_m_s": float(upstream),
        "mean_upstream_speed_street_m_s": float(upstream + p.vortex_speed) if vortices else None,
        "tail_lateral_amplitude_m": float(0.5 * np.ptp(tail[mask, 1])),
        "nose_lateral_amplitude_m": float(0.5 * np.ptp(nose[mask, 1])),
        "oscillation_frequency_rad_s": float(dominant_frequency(time[mask], tail[mask, 1]))
        if mask.sum() > 8 else math.nan,
        "passage_frequency_rad_s": float(p.passage_frequency),
        **(karman_gait(p, time[mask], nose[mask], upstream) if vortices and mask.sum() > 8
           else {}),
        "status": trajectory.status,
        "steps": int(trajectory.statistics.steps),
        "wall_time_s": float(trajectory.statistics.wall_time),
    }
    return out


def run(parameters=None, duration=None, periods=5, vortices=True, segments=50, gauss_points=6,
        wake=True, flow_couple="derived", drag=False, friction_coefficient=0.01,
        form_coefficient=1.0, method="radau", rtol=1e-5, atol=1e-8, samples_per_period=40,
        output=None, progress=None, overwrite=False, lateral_offset=0.0):
    """Simulate the dead fish; returns a :class:`FishRun`.

    ``parameters``: a :class:`FishParameters` (default: the paper's with our surrogate profile);
    ``duration`` (s) defaults to ``periods`` vortex-passage periods (2 pi / omega_s = 0.437 s);
    ``vortices=False`` is the control run in the uniform stream; hydrodynamic options as
    :class:`ElongatedBodyHydrodynamics` and :class:`ResistiveDrag`; integrator, ``output`` and
    ``overwrite`` options as :func:`softloco.simulate`; ``lateral_offset`` (m) starts the
    fish that far off the centreline (world y), parallel to it.
    """
    p = FishParameters() if parameters is None else parameters
    if not isinstance(p, FishParameters):
        raise field_error(ModelError, "parameters", parameters, "must be FishParameters")
    period = 2 * math.pi / p.passage_frequency
    duration = periods * period if duration is None else float(duration)
    model = build_model(p, segments, gauss_points)
    flow = p.street(vortices)
    samples = max(2, int(round(duration / period * samples_per_period)) + 1)
    pose = np.eye(4)
    pose[1, 3] = as_number(lateral_offset, "lateral_offset", ModelError)
    trajectory = simulate(model, State.at_rest(model, base_pose=pose), duration, method=method,
                          rtol=rtol,
                          atol=atol, samples=samples,
                          loads=loads(p, flow, wake, flow_couple, drag, friction_coefficient,
                                      form_coefficient), progress=progress, output=output,
                          overwrite=overwrite)
    trajectory.metadata["scenario"] = {
        "name": "dead-fish-kvs", "vortices": vortices, "segments": segments,
        "gauss_points": gauss_points, "wake": wake, "flow_couple": flow_couple, "drag": drag,
        "friction_coefficient": friction_coefficient, "form_coefficient": form_coefficient,
        "lateral_offset": lateral_offset, "parameters": asdict(p)}
    if output is not None:           # again, with the scenario's metadata
        trajectory.save(output)
    centre_line = body_positions(model, trajectory)
    return FishRun(p, model, trajectory, centre_line, flow, vortices,
                   metrics(p, trajectory, centre_line, vortices))

