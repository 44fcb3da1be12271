"""Quasi-steady blade-element aerodynamics of flapping wings (the paper's Appendix 1.1, eqs. 40-42).

A wing is a beam (its leading edge, as in the paper's Sect. 7), geometrically exact (a chain of
segments) or floating-frame (one modal body); the lifting surface hangs from it. Each
cross-section at abscissa X carries a flat-plate *blade element* of chord ``c(X)`` spanning, in
the section frame ``(s, n, a)``, the segment from the leading edge (the section origin) to the
trailing edge ``c d``, with ``d`` the unit ``chord_direction`` (perpendicular to the span axis
``s = e1``; default ``-a``). Loads are per unit span, integrated with Gauss weights.

Blade element (all vectors in the section frame; ``(V, W)`` the section's twist, ``w`` the wind):

* Aerodynamic centre ``p = (c/4) d`` (the paper's footnote 9: fixed at a quarter chord aft of
  the leading edge); its velocity relative to the air ``V_a = V + W x p - w``.
* Blade-element practice: only the component in the section plane counts,
  ``U = V_a - (V_a . e1) e1`` (the spanwise flow carries no circulatory force).
* Angle of attack (docs/physics.md#angle-of-attack): the angle between ``U`` and the chord *line*, folded
  into [0, 90 deg]: with ``u_d = U.d`` and ``u_n = U.n``, ``n = e1 x d`` the plate normal,
  ``beta = atan2(|u_n|, |u_d|)``. A flat plate has no preferred edge or face, so the folded angle
  is all the coefficients see.
* Forces per unit span (eq. 41): ``L = rho c C_L(beta) |U|^2 / 2``, ``D = rho c C_D(beta) |U|^2 / 2``.
  Drag along ``-U``. Lift perpendicular to ``U`` in the section plane, on the suction side.
  Derivation of its sign: the air hits the face of the plate whose normal points along the
  motion, ``n_p = sgn(u_n) n`` (pressure face); the pressure force on a plate is normal to it,
  along ``-n_p``, and lift and drag are the components of that normal-ish force across and
  along ``U``. The unit vector across ``U`` in the plane is ``+-(e1 x U)/|U|``, and
  ``(e1 x U).n = U.d``, so the lift direction with a positive component along ``-n_p`` is
  ``l = -sgn(u_n u_d) (e1 x U)/|U|``. Example: a wing moving along +x with its leading edge
  higher than its trailing edge (nose up) gets its lift upwards, drag along -x; moving backwards
  (trailing edge first, the same plate) it gets its lift downwards. For ``u_n u_d = 0``
  (``beta`` = 0 or 90 deg) the sign is taken +; the paper's ``C_L`` vanishes there, the Dickinson
  fit does not (0.027 and 0.10), so with it the lift jumps by that much when ``U`` crosses the
  chord line or its normal.
* The force acts at the aerodynamic centre: the moment about the section origin is
  ``p x f = (c/4) (f . n) e1`` (since ``d x n = e1``), a pure span-axis moment that turns the
  trailing edge towards the normal force: the nose-down pitching moment about the leading edge.

Coefficients (``coefficients=``): ``"paper"``, eq. 42, ``C_L = 1.8 sin 2 beta``,
``C_D = 1.92 - 1.55 cos 2 beta``; ``"dickinson"``, the full fit of Dickinson, Lehmann and Sane
(1999, Science 284:1954) to their robotic *Drosophila* wing, beta in degrees inside,
``C_L = 0.225 + 1.58 sin(2.13 beta - 7.20)``, ``C_D = 1.92 - 1.55 cos(2.04 beta - 9.82)``
(as restated by Sane & Dickinson 2001-2002 and later quasi-steady models; C_L peaks at 1.805 at
45.6 deg). Eq. 42 is a simplified form of it (no offsets, frequency 2, lift amplitude 1.8):
they differ by at most 0.10 in C_L and 0.22 in C_D.

Optional terms:

* ``rotational=True``: the rotational circulation of Sane & Dickinson (2002, J Exp Biol
  205:1087), ``F_rot = C_rot rho omega c^2 |U|`` per unit span, normal to the chord, with
  ``omega = W . e1`` the pitch rate of the section about its span axis and
  ``C_rot = pi (3/4 - x0)``, ``x0 = pitch_axis`` the chordwise position of the rotation axis in
  chords (0: rotation about the leading edge, the case of a wing twisting about its leading-edge
  beam). Thin-airfoil theory gives it as the change of the quasi-steady circulation with the
  normal velocity of the three-quarter-chord point; its sign is such that a rotation that
  increases the (folded) angle of attack adds to the translational normal force (the lift
  enhancement of advanced rotation): ``F_rot = C_rot rho omega c^2 |U| sgn(u_d) n``, which for
  a leading edge leading (``u_d < 0``) is the thin-airfoil result. Note the overlap: the
  translational term already uses the velocity of the quarter-chord point, which contains
  ``omega c / 4`` of pitch-induced normal velocity (the paper's footnote 8 counts on it, after
  Walker 2002); ``pitch_axis=0.25`` adds only the remainder up to the three-quarter-chord rule.
* ``added_mass=True``: the non-circulatory part of eq. 40,
  ``-M_f d(eta)/dt + ad_eta^T (M_f eta)``, with the potential-flow added inertia of a flat
  plate per unit span about its mid-chord, ``m = rho pi c^2 / 4`` along the plate normal and
  ``rho pi c^4 / 128`` about the span axis, moved to the section origin. The first term is
  returned as added inertia density of the sections (it enters the articulated inertias
  exactly, and the modal inertia of a floating-frame wing); the second as a wrench. With a wind,
  the relative twist ``eta - (R^T w, 0)`` is used and ``-M_f (W x R^T w, 0)`` is added (the
  added-mass force in the frame moving with the air).

Mapping to the model: the blade elements sit at the wing's material points
(:mod:`softloco.model.points`: a geometrically exact wing's Gauss points, a floating-frame
wing's ``load_points`` sections, a rigid ``LiftingSurface``); their kinematics and the
projection onto the bodies and modes (the paper's eq. 50, ``Q = sum w J^T F``) are the shared
stages of :mod:`softloco.dynamics.points`, the per-point density
:func:`softloco.loads.kernels.aerodynamic_density`.

Reports (``report()``, recorded in ``Trajectory.load_reports``), per wing ``<wing>``:

* ``<wing>.force`` (3,): total aerodynamic force on the wing, world axes (N);
* ``<wing>.wrench`` (6,): ``[force; moment]``, world axes, moment about the wing root (the
  root section's origin);
* ``<wing>.lift``: the vertical component ``force . vertical`` (world +z by default), the
  "lift" of hovering studies (its cycle mean must carry the weight);
* ``<wing>.drag``: the horizontal component along the flight direction, positive rearwards,
  ``-force . forward`` (``forward`` world +x by default): the signed drag of the paper's
  Fig. 6a, alternating with the strokes and of near-zero mean in hover; the full vector is in
  ``force``;
* ``<wing>.blade_lift``, ``<wing>.blade_drag``: sums over the blade elements of the lift and drag
  magnitudes ``int L dX``, ``int D dX`` (N), each along its element's own directions;
* ``<wing>.power``: power of the aerodynamic loads on the wing (W; negative when the wing works
  on the air).
With several wings, ``<name>.force``, ``<name>.lift``, ``<name>.drag`` and ``<name>.power`` sum
them. Reports contain the circulatory forces (quasi-steady and rotational) and, if any, the
velocity part of the added-mass force, not ``-M_f d(eta)/dt`` (the loads see no accelerations).
"""

import math

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.loads.flows import UniformFlow
from softloco.loads.kernels import coefficients as _coefficients
from softloco.loads.points import (
    COEF_COLUMNS,
    LOAD_AERODYNAMICS,
    SCALAR_COLUMNS,
    LoadRows,
    PointLoad,
    point_set_of,
    resultant,
)
from softloco.spatial.action import shift_inertia_add_into
from softloco.validation import as_flag, as_float_array, as_number, as_unit_vector

COEFFICIENTS = ("paper", "dickinson")


def force_coefficients(beta, coefficients="paper"):
    """Lift and drag coefficients ``(C_L, C_D)`` at the angle of attack ``beta`` (rad, array).

    ``beta`` is folded into [0, pi/2] first (the angle between a velocity and the chord line).
    """
    kind = _coefficient_kind(coefficients)
    beta = np.asarray(beta, dtype=float)
    folded = np.abs(np.arctan2(np.abs(np.sin(beta)), np.abs(np.cos(beta))))
    CL = np.empty(folded.shape)
    CD = np.empty(folded.shape)
    for index in np.ndindex(folded.shape):
        CL[index], CD[index] = _coefficients(float(folded[index]), kind)
    return (CL[()], CD[()]) if folded.ndim == 0 else (CL, CD)


def _coefficient_kind(coefficients):
    if not isinstance(coefficients, str) or coefficients not in COEFFICIENTS:
        raise field_error(ModelError, "coefficients", coefficients,
                          f"must be one of {list(COEFFICIENTS)}")
    return COEFFICIENTS.index(coefficients)


def _flat_plate_inertia(c, rho):
    """Added inertia (6, 6) per unit span of a flat plate of chord c about its mid-chord,
    section axes: rho pi c^2 / 4 along the normal, rho pi c^4 / 128 about the span axis (the
    normal's direction is set by the caller)."""
    return rho * math.pi * c * c / 4.0, rho * math.pi * c**4 / 128.0


class QuasiSteadyAerodynamics(PointLoad):
    """Blade-element quasi-steady aerodynamics on one or several wings (see the module text).

    Parameters
    ----------
    wing : str or sequence of str
        Name of the beam (geometrically exact or floating-frame) carrying the lifting surface,
        or of a rigid body declared with ``points=LiftingSurface(span, chord)``.
    chord : float or callable, optional
        Chord length (m), constant or ``chord(X) -> c`` at abscissae X (n,) (m); None takes
        each wing's ``LiftingSurface`` chord.
    chord_direction : (3,)
        From the leading edge to the trailing edge, section axes, perpendicular to the span axis
        ``e1`` (normalized here). Default ``(0, 0, -1)``.
    air_density : float
        kg/m^3 (default 1.2).
    coefficients : ``"paper"`` (eq. 42) or ``"dickinson"`` (Dickinson et al. 1999).
    rotational : bool
        Add the rotational circulation force of Sane & Dickinson (2002).
    pitch_axis : float
        Pitch axis position in chords from the leading edge, for ``C_rot = pi (3/4 - pitch_axis)``.
    added_mass : bool
        Flat-plate added mass (on the modes too for a floating-frame wing).
    wind : (3,), optional
        Uniform steady air velocity, world frame (m/s); the air is at rest by default.
    vertical, forward : (3,)
        World directions of the reported lift (default +z) and of flight (default +x; the drag
        is reported positive rearwards).
    name : str
        Prefix of the summed reports when there are several wings.
    """

    def __init__(self, wing, chord=None, chord_direction=(0.0, 0.0, -1.0), air_density=1.2,
                 coefficients="paper", rotational=False, pitch_axis=0.0, added_mass=False,
                 wind=None, vertical=(0.0, 0.0, 1.0), forward=(1.0, 0.0, 0.0),
                 name="aerodynamics"):
        wings = (wing,) if isinstance(wing, str) else tuple(wing) if isinstance(
            wing, list | tuple) else None
        if not wings or not all(isinstance(w, str) and w for w in wings) or len(set(wings)) < len(
                wings):
            raise field_error(ModelError, "wing", wing,
                              "must be a beam name or a sequence of distinct beam names")
        self.wings = wings
        if chord is None or callable(chord):
            self.chord = chord
        else:
            self.chord = as_number(chord, "chord", ModelError, minimum=0.0)
        direction = as_unit_vector(chord_direction, "chord_direction", ModelError)
        if abs(direction[0]) > 1e-9:
            raise field_error(ModelError, "chord_direction", chord_direction,
                              "must be perpendicular to the span axis e1 = (1, 0, 0)")
        direction[0] = 0.0
        self.chord_direction = direction / np.linalg.norm(direction)
        # plate normal n = e1 x d
        self._normal = np.array([0.0, -self.chord_direction[2], self.chord_direction[1]])
        self.air_density = as_number(air_density, "air_density", ModelError, minimum=0.0)
        self.coefficients = coefficients
        self._kind = _coefficient_kind(coefficients)
        self.rotational = as_flag(rotational, "rotational", ModelError)
        self.added_mass = as_flag(added_mass, "added_mass", ModelError)
        self.pitch_axis = as_number(pitch_axis, "pitch_axis", ModelError)
        self.rotational_coefficient = (math.pi * (0.75 - self.pitch_axis) if self.rotational
                                       else 0.0)
        self.wind = np.zeros(3) if wind is None else as_float_array(wind, (3,), "wind", ModelError)
        self._air = UniformFlow(self.wind)
        self.vertical = as_unit_vector(vertical, "vertical", ModelError)
        self.forward = as_unit_vector(forward, "forward", ModelError)
        if abs(self.forward @ self.vertical) > 1e-9:
            raise field_error(ModelError, "forward", forward,
                              "must be perpendicular to vertical (a horizontal direction)")
        if not isinstance(name, str) or not name:
            raise field_error(ModelError, "name", name, "must be a non-empty string")
        self.name = name

    # ----------------------------------------------------------------------------------------
    # Binding to a model (once per model)
    # ----------------------------------------------------------------------------------------

    def _chords(self, X, wing, chord):
        if not callable(chord):
            return np.full(X.shape, chord)
        try:
            c = np.broadcast_to(np.asarray(chord(X.copy()), dtype=float), X.shape).copy()
        except (TypeError, ValueError) as error:
            raise field_error(ModelError, "chord", chord,
                              f"must map abscissae (n,) to chords (n,): {error}") from None
        if not np.all(np.isfinite(c)) or np.any(c < 0.0):
            raise field_error(ModelError, "chord", c.tolist(),
                              f"must be finite and >= 0 at the load points of wing {wing!r}")
        return c

    def rows(self, model):
        """One :class:`~softloco.loads.points.LoadRows` per wing (checked)."""
        return [self._wing_rows(model, name) for name in self.wings]

    def _wing_rows(self, model, name):
        points = point_set_of(model, name, "wing")
        chord = self.chord if self.chord is not None else points.points.chord
        if chord is None:
            raise field_error(ModelError, "chord", None,
                              f"wing {name!r} declares no chord: give the load one, or declare "
                              "the body with points=LiftingSurface(span, chord)")
        if not callable(chord):
            chord = as_number(chord, "chord", ModelError, minimum=0.0)
        c = self._chords(points.points.abscissa, name, chord)
        rows = points.count + (points.end >= 0)
        coef = np.zeros((rows, COEF_COLUMNS))
        coef[:points.count, 0] = c
        added = np.zeros((rows, 6, 6))
        if self.added_mass:
            for k in range(points.count):
                added[k] = self._flat_plate(c[k])
        d, n = self.chord_direction, self._normal
        scalars = np.zeros(SCALAR_COLUMNS)
        scalars[:8] = (self.air_density, self._kind, self.rotational_coefficient,
                       float(self.added_mass), d[1], d[2], n[1], n[2])
        return LoadRows(LOAD_AERODYNAMICS, points, self._air, scalars, coef, added)

    def _flat_plate(self, c):
        """Added inertia (6, 6) per unit span of the flat plate of chord c about the section
        origin: ``T(p)^T M_mid T(p)`` with ``M_mid`` of :func:`_flat_plate_inertia` at the
        mid-chord ``p = c d / 2``, ``T(p) = [[I, -p^], [0, I]]``."""
        mass, pitch = _flat_plate_inertia(c, self.air_density)
        n = self._normal
        M = np.zeros((6, 6))
        M[:3, :3] = mass * np.outer(n, n)
        M[3, 3] = pitch
        out = np.zeros((6, 6))
        shift_inertia_add_into(M, 0.5 * c * self.chord_direction, out)
        return out

    def describe(self):
        return repr(self)

    def blade_elements(self, t, model, poses, body_twists, q, dq):
        """Spanwise distributions per wing: ``{wing: {name: array}}`` with ``X`` (p,) (m),
        ``weight`` (p,) (m), ``chord`` (p,), ``angle_of_attack`` (p,) (rad), ``lift`` and
        ``drag`` (p,) per unit span (N/m), ``wrench`` (p, 6) per unit span in the section frame
        about the section origin (leading edge), ``twist`` (p, 6) of the section, section frame,
        ``pose`` (p, 4, 4) of the section in the world (the circulatory loads and the velocity
        part of the added-mass force)."""
        motion, scratch, _, _, _, _ = self.evaluate(t, model, poses, body_twists, q, dq)
        table, _ = self._compiled(model)
        result = {}
        for load, name in enumerate(self.wings):
            points = model.point_set(name)
            s = slice(points.first, points.first + points.count)
            chord = table.coef[table.row[load]:table.row[load] + points.count, 0]
            result[name] = dict(
                X=points.points.abscissa.copy(), weight=model.point_table.weight[s].copy(),
                chord=chord.copy(), angle_of_attack=scratch.info[s, 0].copy(),
                lift=scratch.info[s, 1].copy(), drag=scratch.info[s, 2].copy(),
                wrench=scratch.density[s].copy(), twist=motion.twist[s].copy(),
                pose=motion.pose[s].copy())
        return result

    def report(self, t, model, poses, body_twists, q, dq):
        """Per wing: force, root wrench, lift, drag, blade-lift and blade-drag sums, power (see
        the module text); summed under ``name`` with several wings."""
        motion, scratch, _, _, _, _ = self.evaluate(t, model, poses, body_twists, q, dq)
        table = model.point_table
        weight, info = table.weight, scratch.info
        values = {}
        total = np.zeros(3)
        total_power = 0.0
        for name in self.wings:
            points = model.point_set(name)
            first, count = points.first, points.count
            # the root section (X = 0) of the line: back along the first point's axis
            local = table.placement[first]
            root = local[:3, 3] - points.points.abscissa[0] * local[:3, 0]
            body = poses[table.body[first]]
            force, moment, power = resultant(motion, scratch.density, weight, first, count,
                                             body[:3, :3] @ root + body[:3, 3])
            values[f"{name}.force"] = force.copy()
            values[f"{name}.wrench"] = np.concatenate((force, moment))
            values[f"{name}.lift"] = np.array(force @ self.vertical)
            values[f"{name}.drag"] = np.array(-force @ self.forward)
            span = slice(first, first + count)
            values[f"{name}.blade_lift"] = np.array(weight[span] @ info[span, 1])
            values[f"{name}.blade_drag"] = np.array(weight[span] @ info[span, 2])
            values[f"{name}.power"] = np.array(power)
            total += force
            total_power += power
        if len(self.wings) > 1:
            values[f"{self.name}.force"] = total
            values[f"{self.name}.lift"] = np.array(total @ self.vertical)
            values[f"{self.name}.drag"] = np.array(-total @ self.forward)
            values[f"{self.name}.power"] = np.array(total_power)
        return values

    def __repr__(self):
        return (f"QuasiSteadyAerodynamics(wing={self.wings}, coefficients={self.coefficients!r}, "
                f"rotational={self.rotational}, added_mass={self.added_mass})")
