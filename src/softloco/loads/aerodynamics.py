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
* ``added_mass=True`` (geometrically exact wings only): the non-circulatory part of eq. 40,
  ``-M_f d(eta)/dt + ad_eta^T (M_f eta)``, with the potential-flow added inertia of a flat
  plate per unit span about its mid-chord, ``m = rho pi c^2 / 4`` along the plate normal and
  ``rho pi c^4 / 128`` about the span axis, moved to the section origin. The first term is
  returned as added inertia of the segments (it enters the articulated inertias exactly); the
  second as a wrench. With a wind, the relative twist ``eta - (R^T w, 0)`` is used and
  ``-M_f (W x R^T w, 0)`` is added (the added-mass force in the frame moving with the air).
  A floating-frame wing cannot take it: added inertia on modal coordinates is not supported by
  the dynamics kernel, and a :class:`ModelError` naming ``added_mass`` is raised.

Mapping to the model. Geometrically exact wing: a point at X on segment k is the segment frame
translated by ``(X - k h) e1``; its twist is the segment's transported there and its wrench goes
back about the segment origin. Floating-frame wing: the section pose ``h`` and Jacobian ``J`` of
:func:`softloco.dynamics.modal.section_motion` (recomputed here without its ``dJ/dt dr``) at the
body's load points give the section twist
``Ad(h)^-1 eta_j + J dr``; the body wrench is ``sum w Ad(h)^-T F`` and the generalized force on
the modes ``Q = sum w J^T F`` (the paper's eq. 50), returned at the body's modal coordinates.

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

import numba
import numpy as np

from softloco.errors import ModelError, field_error
from softloco.spatial.lie import exp_so3, tangent_so3
from softloco.validation import as_flag, as_float_array, as_number, as_unit_vector

COEFFICIENTS = ("paper", "dickinson")
_PAPER, _DICKINSON = 0, 1
_DEGREE = math.pi / 180.0


@numba.njit(cache=True)
def _coefficients(beta, kind):
    """C_L, C_D at the folded angle of attack beta (rad, in [0, pi/2])."""
    if kind == _PAPER:
        return 1.8 * math.sin(2.0 * beta), 1.92 - 1.55 * math.cos(2.0 * beta)
    b = beta / _DEGREE
    return (0.225 + 1.58 * math.sin((2.13 * b - 7.20) * _DEGREE),
            1.92 - 1.55 * math.cos((2.04 * b - 9.82) * _DEGREE))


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


@numba.njit(cache=True)
def _blade(c, d, n, V, W, wind, rho, kind, c_rot, out):
    """Wrench per unit span ``out`` (6,) on one blade element, section frame about the section
    origin (in-plane force and span-axis moment: out[0] = out[4] = out[5] = 0, which the
    callers use); returns (beta, lift, drag) per unit span. d, n: chord direction and plate normal
    (no e1 component); V, W: section twist; wind: air velocity in the section axes."""
    ay, az = 0.25 * c * d[1], 0.25 * c * d[2]
    # in-plane components of V + W x p - wind, p = (0, ay, az)
    uy = V[1] - W[0] * az - wind[1]
    uz = V[2] + W[0] * ay - wind[2]
    for k in range(6):
        out[k] = 0.0
    speed2 = uy * uy + uz * uz
    if speed2 == 0.0:
        return 0.0, 0.0, 0.0
    speed = math.sqrt(speed2)
    ud = uy * d[1] + uz * d[2]
    un = uy * n[1] + uz * n[2]
    beta = math.atan2(abs(un), abs(ud))
    CL, CD = _coefficients(beta, kind)
    dynamic = 0.5 * rho * c * speed2
    lift, drag = dynamic * CL, dynamic * CD
    side = -1.0 if un * ud > 0.0 else 1.0
    # lift along side * (e1 x U) / |U| = side * (0, -uz, uy) / |U|; drag along -U / |U|
    fy = (-side * lift * uz - drag * uy) / speed
    fz = (side * lift * uy - drag * uz) / speed
    if c_rot != 0.0:
        rotational = c_rot * rho * W[0] * c * c * speed * (1.0 if ud > 0.0 else -1.0)
        fy += rotational * n[1]
        fz += rotational * n[2]
    out[1] = fy
    out[2] = fz
    out[3] = ay * fz - az * fy
    return beta, lift, drag


@numba.njit(cache=True)
def _gea_wing(bodies, segment, offset, weight, chord, d, n, poses, twists, wind, rho, kind,
              c_rot, added, out, point_wrench, point_twist, info):
    """Blade loads of a geometrically exact wing added to ``out`` (nb, 6), segment frames about
    the segment origins; per point: wrench density, section twist, (beta, lift, drag)."""
    wind_s = np.empty(3)
    twist = np.empty(6)
    wrench = np.empty(6)
    for p in range(segment.shape[0]):
        b = bodies[segment[p]]
        x = offset[p]
        for a in range(3):
            wind_s[a] = (poses[b, 0, a] * wind[0] + poses[b, 1, a] * wind[1]
                         + poses[b, 2, a] * wind[2])
        W0, W1, W2 = twists[b, 3], twists[b, 4], twists[b, 5]
        # twist of the section frame: translated by x e1, V + W x (x e1)
        twist[0] = twists[b, 0]
        twist[1] = twists[b, 1] + W2 * x
        twist[2] = twists[b, 2] - W1 * x
        twist[3], twist[4], twist[5] = W0, W1, W2
        beta, lift, drag = _blade(chord[p], d, n, twist[:3], twist[3:], wind_s, rho, kind, c_rot,
                                  wrench)
        w = weight[p]
        out[b, 0] += w * wrench[0]
        out[b, 1] += w * wrench[1]
        out[b, 2] += w * wrench[2]
        out[b, 3] += w * wrench[3]
        out[b, 4] += w * (wrench[4] - x * wrench[2])
        out[b, 5] += w * (wrench[5] + x * wrench[1])
        for k in range(6):
            point_wrench[p, k] = wrench[k]
            point_twist[p, k] = twist[k]
        info[p, 0], info[p, 1], info[p, 2] = beta, lift, drag
    if added.shape[0] > 0:
        relative = np.empty(6)
        spin = np.empty(3)
        momentum = np.empty(6)
        for k in range(bodies.shape[0]):
            b = bodies[k]
            A = added[b]
            for a in range(3):
                wind_s[a] = (poses[b, 0, a] * wind[0] + poses[b, 1, a] * wind[1]
                             + poses[b, 2, a] * wind[2])
                relative[a] = twists[b, a] - wind_s[a]
                relative[3 + a] = twists[b, 3 + a]
            # ad^T(eta_r) [P; L] = [-W x P; -V_r x P - W x L], [P; L] = M_f eta_r, and the
            # frame-rate term -M_f (W x R^T w, 0) of the relative acceleration
            W0, W1, W2 = relative[3], relative[4], relative[5]
            spin[0] = W1 * wind_s[2] - W2 * wind_s[1]
            spin[1] = W2 * wind_s[0] - W0 * wind_s[2]
            spin[2] = W0 * wind_s[1] - W1 * wind_s[0]
            for a in range(6):
                total = 0.0
                for c in range(6):
                    total += A[a, c] * relative[c]
                momentum[a] = total
            P0, P1, P2 = momentum[0], momentum[1], momentum[2]
            L0, L1, L2 = momentum[3], momentum[4], momentum[5]
            V0, V1, V2 = relative[0], relative[1], relative[2]
            load = (-(W1 * P2 - W2 * P1), -(W2 * P0 - W0 * P2), -(W0 * P1 - W1 * P0),
                    -(V1 * P2 - V2 * P1) - (W1 * L2 - W2 * L1),
                    -(V2 * P0 - V0 * P2) - (W2 * L0 - W0 * L2),
                    -(V0 * P1 - V1 * P0) - (W0 * L1 - W1 * L0))
            for a in range(6):
                correction = A[a, 0] * spin[0] + A[a, 1] * spin[1] + A[a, 2] * spin[2]
                out[b, a] += load[a] - correction


@numba.njit(cache=True)
def _section_frame(X, Phi_d, Phi_r, ne, r, h, J):
    """Pose h (4, 4) of the section at X in the floating frame and its Jacobian J (6, ne), as
    :func:`softloco.dynamics.modal.section_motion` (``h = [[exp((Phi_r r)^), X e1 + Phi_d r],
    [0, 1]]``, ``J = [R^T Phi_d; T(Phi_r r) Phi_r]``), written in place and without the
    ``dJ/dt dr`` the loads do not need: calling section_motion here made the load 2.5 times
    slower (13 us -> 34 us per call for the MAV's two wings)."""
    theta = np.zeros(3)
    offset = np.zeros(3)
    for a in range(3):
        for k in range(ne):
            theta[a] += Phi_r[a, k] * r[k]
            offset[a] += Phi_d[a, k] * r[k]
    R = exp_so3(theta)
    T = tangent_so3(theta)
    for a in range(3):
        for b in range(3):
            h[a, b] = R[a, b]
        h[a, 3] = offset[a]
    h[0, 3] += X
    for a in range(3):
        for k in range(ne):
            Jd, Jr = 0.0, 0.0
            for b in range(3):
                Jd += R[b, a] * Phi_d[b, k]
                Jr += T[a, b] * Phi_r[b, k]
            J[a, k] = Jd
            J[3 + a, k] = Jr


@numba.njit(cache=True)
def _ffa_wing(j, start, scalars, shapes, ne, chord, d, n, q, dq, twists, poses, wind, rho,
              kind, c_rot, out, force, point_wrench, point_twist, point_pose, info):
    """Blade loads of the floating-frame wing body j (modal coordinates from ``start``): adds
    the body wrench ``sum w Ad(h)^-T F_p`` (floating frame, about its origin) to ``out[j]`` and
    the generalized force ``sum w J^T F_p`` to ``force[start:start + ne]``; per point as in
    _gea_wing, plus the section pose h in the floating frame. Section twist
    ``Ad(h)^-1 eta_j + J dr``."""
    F = out[j]
    Q = force[start:start + ne]
    r, dr = q[start:start + ne], dq[start:start + ne]
    eta, pose = twists[j], poses[j]
    wrench = np.empty(6)
    twist = np.empty(6)
    wind_s = np.empty(3)
    J = np.empty((6, ne))
    V, W = eta[:3], eta[3:]
    wind_body = np.empty(3)
    for a in range(3):
        wind_body[a] = pose[0, a] * wind[0] + pose[1, a] * wind[1] + pose[2, a] * wind[2]
    for p in range(scalars.shape[0]):
        h = point_pose[p]
        _section_frame(scalars[p, 0], shapes[p, 0], shapes[p, 1], ne, r, h, J)
        R, x = h[:3, :3], h[:3, 3]
        # section twist Ad(h)^-1 eta + J dr: R^T (V + W x x), R^T W; wind in section axes
        v0 = V[0] + W[1] * x[2] - W[2] * x[1]
        v1 = V[1] + W[2] * x[0] - W[0] * x[2]
        v2 = V[2] + W[0] * x[1] - W[1] * x[0]
        for a in range(3):
            twist[a] = R[0, a] * v0 + R[1, a] * v1 + R[2, a] * v2
            twist[3 + a] = R[0, a] * W[0] + R[1, a] * W[1] + R[2, a] * W[2]
            wind_s[a] = R[0, a] * wind_body[0] + R[1, a] * wind_body[1] + R[2, a] * wind_body[2]
        for a in range(6):
            for k in range(ne):
                twist[a] += J[a, k] * dr[k]
        beta, lift, drag = _blade(chord[p], d, n, twist[:3], twist[3:], wind_s, rho, kind, c_rot,
                                  wrench)
        w = scalars[p, 1]
        # Ad(h)^-T wrench = [R f; x x R f + R m]
        f0 = R[0, 1] * wrench[1] + R[0, 2] * wrench[2]      # wrench[0] = 0 (no spanwise force)
        f1 = R[1, 1] * wrench[1] + R[1, 2] * wrench[2]
        f2 = R[2, 1] * wrench[1] + R[2, 2] * wrench[2]
        F[0] += w * f0
        F[1] += w * f1
        F[2] += w * f2
        F[3] += w * (R[0, 0] * wrench[3] + x[1] * f2 - x[2] * f1)   # wrench[4:] = 0
        F[4] += w * (R[1, 0] * wrench[3] + x[2] * f0 - x[0] * f2)
        F[5] += w * (R[2, 0] * wrench[3] + x[0] * f1 - x[1] * f0)
        for k in range(ne):
            for a in range(6):
                Q[k] += w * J[a, k] * wrench[a]
        for a in range(6):
            point_wrench[p, a] = wrench[a]
            point_twist[p, a] = twist[a]
        info[p, 0], info[p, 1], info[p, 2] = beta, lift, drag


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


class _Wing:
    """What a bound wing needs at run time (one per wing, per model)."""

    def __init__(self, name, ffa, points, weight, chord, **arrays):
        self.name, self.ffa = name, ffa
        self.X, self.weight, self.chord = points, weight, chord
        self.__dict__.update(arrays)
        count = points.shape[0]
        self.point_wrench = np.zeros((count, 6))
        self.point_twist = np.zeros((count, 6))
        self.point_pose = np.tile(np.eye(4), (count, 1, 1))
        self.info = np.zeros((count, 3))


class QuasiSteadyAerodynamics:
    """Blade-element quasi-steady aerodynamics on one or several wings (see the module text).

    Parameters
    ----------
    wing : str or sequence of str
        Name of the beam (geometrically exact or floating-frame) carrying the lifting surface.
    chord : float or callable
        Chord length (m), constant or ``chord(X) -> c`` at abscissae X (n,) (m).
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
        Flat-plate added mass (geometrically exact wings only).
    points : int, optional
        Gauss points per segment of a geometrically exact wing (default: its discretization's
        ``gauss_points``). A floating-frame wing uses its ``FloatingFrame.load_points``; another
        value is refused.
    wind : (3,), optional
        Uniform steady air velocity, world frame (m/s); the air is at rest by default.
    vertical, forward : (3,)
        World directions of the reported lift (default +z) and of flight (default +x; the drag
        is reported positive rearwards).
    name : str
        Prefix of the summed reports when there are several wings.
    """

    def __init__(self, wing, chord, chord_direction=(0.0, 0.0, -1.0), air_density=1.2,
                 coefficients="paper", rotational=False, pitch_axis=0.0, added_mass=False,
                 points=None, wind=None, vertical=(0.0, 0.0, 1.0), forward=(1.0, 0.0, 0.0),
                 name="aerodynamics"):
        wings = (wing,) if isinstance(wing, str) else tuple(wing) if isinstance(
            wing, list | tuple) else None
        if not wings or not all(isinstance(w, str) and w for w in wings) or len(set(wings)) < len(
                wings):
            raise field_error(ModelError, "wing", wing,
                              "must be a beam name or a sequence of distinct beam names")
        self.wings = wings
        if callable(chord):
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
        if points is not None and (isinstance(points, bool) or not isinstance(
                points, int | np.integer) or points < 1):
            raise field_error(ModelError, "points", points, "must be None or an integer >= 1")
        self.points = points
        self.wind = np.zeros(3) if wind is None else as_float_array(wind, (3,), "wind", ModelError)
        self.vertical = as_unit_vector(vertical, "vertical", ModelError)
        self.forward = as_unit_vector(forward, "forward", ModelError)
        if abs(self.forward @ self.vertical) > 1e-9:
            raise field_error(ModelError, "forward", forward,
                              "must be perpendicular to vertical (a horizontal direction)")
        if not isinstance(name, str) or not name:
            raise field_error(ModelError, "name", name, "must be a non-empty string")
        self.name = name
        self._model = None
        self._bound = None
        self._modal = False

    # ----------------------------------------------------------------------------------------
    # Binding to a model (once per model)
    # ----------------------------------------------------------------------------------------

    def _chords(self, X, wing):
        if not callable(self.chord):
            return np.full(X.shape, self.chord)
        try:
            c = np.broadcast_to(np.asarray(self.chord(X.copy()), dtype=float), X.shape).copy()
        except (TypeError, ValueError) as error:
            raise field_error(ModelError, "chord", self.chord,
                              f"must map abscissae (n,) to chords (n,): {error}") from None
        if not np.all(np.isfinite(c)) or np.any(c < 0.0):
            raise field_error(ModelError, "chord", c.tolist(),
                              f"must be finite and >= 0 at the load points of wing {wing!r}")
        return c

    def _bind(self, model):
        wings, added = [], None
        for name in self.wings:
            if name in model.beams:
                wing = self._bind_gea(model, name)
                if self.added_mass:
                    if added is None:
                        added = np.zeros((model.nb, 6, 6))
                    self._add_flat_plate(wing, added)
            else:
                wing = self._bind_ffa(model, name)
            wings.append(wing)
        self._model, self._bound = model, (tuple(wings), added)
        self._modal = any(wing.ffa for wing in wings)
        return self._bound

    def _bind_gea(self, model, name):
        layout = model.beam_layout(name)
        segment, X, weight = layout.material_points(self.points)
        bodies = np.array([model.body_index(s) for s in layout.segment_bodies], dtype=np.int64)
        return _Wing(name, False, X, weight, self._chords(X, name), bodies=bodies,
                     segment=segment.astype(np.int64), offset=X - segment * layout.h,
                     root=int(bodies[0]))

    def _bind_ffa(self, model, name):
        j = model.body_index(name) if name in model.body_names else None
        if j is None or j not in model.modal_bodies:
            raise field_error(ModelError, "wing", name,
                              "must name a beam of the model (geometrically exact: "
                              f"{list(model.beams)}; floating-frame: "
                              f"{[model.body_names[k] for k in sorted(model.modal_bodies)]})")
        if self.added_mass:
            raise field_error(ModelError, "added_mass", True,
                              f"floating-frame wing {name!r}: added inertia on modal "
                              "coordinates is not supported by the dynamics kernel; use a "
                              "geometrically exact wing or added_mass=False")
        body = model.modal_bodies[j]
        X, weight = body.load_scalars[:, 0].copy(), body.load_scalars[:, 1].copy()
        if self.points is not None and self.points != X.shape[0]:
            raise field_error(ModelError, "points", self.points,
                              f"floating-frame wing {name!r} has {X.shape[0]} load points; set "
                              "FloatingFrame(load_points=...) instead")
        ne, start = int(model.modal_index[j, 0]), int(model.modal_index[j, 1])
        return _Wing(name, True, X, weight, self._chords(X, name), body=j, ne=ne, start=start,
                     scalars=np.ascontiguousarray(body.load_scalars),
                     shapes=np.ascontiguousarray(body.load_shapes), root=j)

    def _add_flat_plate(self, wing, added):
        """Constant added inertias of the segments: sum w T(q)^T M_mid T(q), q = x e1 + c d / 2
        the mid-chord point in the segment frame, T(q) = [[I, -q^], [0, I]]."""
        d, n = self.chord_direction, self._normal
        for k, x, w, c in zip(wing.segment, wing.offset, wing.weight, wing.chord, strict=True):
            mass, pitch = _flat_plate_inertia(c, self.air_density)
            M = np.zeros((6, 6))
            M[:3, :3] = mass * np.outer(n, n)
            M[3, 3] = pitch
            q = x * np.array([1.0, 0.0, 0.0]) + 0.5 * c * d
            T = np.eye(6)
            T[:3, 3:] = -np.array([[0.0, -q[2], q[1]], [q[2], 0.0, -q[0]], [-q[1], q[0], 0.0]])
            added[wing.bodies[k]] += w * (T.T @ M @ T)

    # ----------------------------------------------------------------------------------------
    # The loads interface
    # ----------------------------------------------------------------------------------------

    def _evaluate(self, model, poses, body_twists, q, dq, out, force):
        wings, added = self._bound if self._model is model else self._bind(model)
        empty = _NO_INERTIA if added is None else added
        for wing in wings:
            if wing.ffa:
                _ffa_wing(wing.body, wing.start, wing.scalars, wing.shapes, wing.ne, wing.chord,
                          self.chord_direction, self._normal, q, dq, body_twists, poses,
                          self.wind, self.air_density, self._kind, self.rotational_coefficient,
                          out, force, wing.point_wrench, wing.point_twist, wing.point_pose,
                          wing.info)
            else:
                _gea_wing(wing.bodies, wing.segment, wing.offset, wing.weight, wing.chord,
                          self.chord_direction, self._normal, poses, body_twists, self.wind,
                          self.air_density, self._kind, self.rotational_coefficient, empty, out,
                          wing.point_wrench, wing.point_twist, wing.info)
        return wings, added

    def wrenches(self, t, model, poses, body_twists, q, dq):
        """``(external_wrench (nb, 6), added_inertia (nb, 6, 6) or None, generalized_force (nv,)
        or None)``: body frames, about the body origins (the loads interface)."""
        out = np.zeros((model.nb, 6))
        force = np.zeros(model.nv)
        wings, added = self._evaluate(model, poses, body_twists, q, dq, out, force)
        return out, added, (force if self._modal else None)

    def blade_elements(self, t, model, poses, body_twists, q, dq):
        """Spanwise distributions per wing: ``{wing: {name: array}}`` with ``X`` (p,) (m),
        ``weight`` (p,) (m), ``chord`` (p,), ``angle_of_attack`` (p,) (rad), ``lift`` and
        ``drag`` (p,) per unit span (N/m), ``wrench`` (p, 6) per unit span in the section frame
        about the section origin (leading edge), ``twist`` (p, 6) of the section, section frame,
        ``pose`` (p, 4, 4) of the section in the world (the circulatory loads only)."""
        out = np.zeros((model.nb, 6))
        force = np.zeros(model.nv)
        wings, _ = self._evaluate(model, poses, body_twists, q, dq, out, force)
        result = {}
        for wing in wings:
            if wing.ffa:
                pose = poses[wing.body] @ wing.point_pose
            else:
                pose = poses[wing.bodies[wing.segment]].copy()
                pose[:, :3, 3] += pose[:, :3, 0] * wing.offset[:, None]
            result[wing.name] = dict(
                X=wing.X.copy(), weight=wing.weight.copy(), chord=wing.chord.copy(),
                angle_of_attack=wing.info[:, 0].copy(), lift=wing.info[:, 1].copy(),
                drag=wing.info[:, 2].copy(), wrench=wing.point_wrench.copy(),
                twist=wing.point_twist.copy(), pose=pose)
        return result

    def report(self, t, model, poses, body_twists, q, dq):
        """Per wing: force, root wrench, lift, drag, blade-lift and blade-drag sums, power (see
        the module text); summed under ``name`` with several wings."""
        out = np.zeros((model.nb, 6))
        force = np.zeros(model.nv)
        wings, _ = self._evaluate(model, poses, body_twists, q, dq, out, force)
        values = {}
        total = np.zeros(3)
        total_power = 0.0
        for wing in wings:
            bodies = [wing.body] if wing.ffa else wing.bodies
            root = poses[wing.root, :3, 3]
            wrench = np.zeros(6)
            power = 0.0
            for b in bodies:
                R, p = poses[b, :3, :3], poses[b, :3, 3]
                f = R @ out[b, :3]
                wrench[:3] += f
                wrench[3:] += R @ out[b, 3:] + np.cross(p - root, f)
                power += float(out[b] @ body_twists[b])
            if wing.ffa:
                s = slice(wing.start, wing.start + wing.ne)
                power += float(force[s] @ dq[s])
            name = wing.name
            values[f"{name}.force"] = wrench[:3].copy()
            values[f"{name}.wrench"] = wrench
            values[f"{name}.lift"] = np.array(wrench[:3] @ self.vertical)
            values[f"{name}.drag"] = np.array(-wrench[:3] @ self.forward)
            values[f"{name}.blade_lift"] = np.array(wing.weight @ wing.info[:, 1])
            values[f"{name}.blade_drag"] = np.array(wing.weight @ wing.info[:, 2])
            values[f"{name}.power"] = np.array(power)
            total += wrench[:3]
            total_power += power
        if len(wings) > 1:
            values[f"{self.name}.force"] = total
            values[f"{self.name}.lift"] = np.array(total @ self.vertical)
            values[f"{self.name}.drag"] = np.array(-total @ self.forward)
            values[f"{self.name}.power"] = np.array(total_power)
        return values

    def __repr__(self):
        return (f"QuasiSteadyAerodynamics(wing={self.wings}, coefficients={self.coefficients!r}, "
                f"rotational={self.rotational}, added_mass={self.added_mass})")


_NO_INERTIA = np.zeros((0, 6, 6))

