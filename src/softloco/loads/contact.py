"""Ground contact: a plane pushing on the material points of a body, with anisotropic friction.

The ground is the half-space ``N . (x - origin) <= 0`` under a plane of any orientation (unit
normal N, world axes, pointing out of the ground). At each material point (a section of a beam
or of a rigid body's line, or a point of a point cloud) the load finds the section's lowest
point towards the plane (the support point of its elliptic section, half-axes a along n and b
along a, plus an optional sphere ``radius``: ``x = -(a^2 (N.n) n + b^2 (N.a) a) / h - r N``
from the centre, ``h = sqrt(a^2 (N.n)^2 + b^2 (N.a)^2) + r``) and its penetration
``delta = h - N . (p - origin)``. Where ``delta > 0``, per unit weight of the point (per unit
length on a line):

* normal force (penalty spring-damper): ``f_N = max(0, k delta - c v_n)`` along N, ``v_n`` the
  normal velocity of the contact point; ``k`` (``stiffness``) in N/m per unit weight (N/m^2 on
  a line), ``c`` (``damping``) in N s/m per unit weight. A resting line of weight density
  ``w`` (N/m) sinks by ``w / k``; its vertical rigid-body frequency is ``sqrt(k / (rho A))``.
  :func:`contact_parameters` gives k and c from a penetration and a damping ratio;
* friction at the contact point, in the plane: its slip velocity ``u`` (the point's velocity,
  spin included, minus its normal part) splits along the *axial* direction t (the section's s
  axis projected on the plane) and the *lateral* one ``l = N x t``; the force is

      f_t = -mu_t f_N u_t / sqrt(|u|^2 + v_eps^2),   f_l = -mu_l f_N u_l / sqrt(|u|^2 + v_eps^2)

  with ``mu_t`` the forward coefficient when ``u_t > 0`` (slipping along +s) and the backward
  one otherwise (continuous: f_t vanishes with u_t), ``mu_l`` the lateral one. Regularization
  of stick-slip: Coulomb's set-valued law is replaced by this smooth one, viscous below the
  slip velocity ``v_eps`` (``slip_velocity``); and each coefficient goes from its static value
  at rest to its kinetic value in sliding as ``mu = mu_k + (mu_s - mu_k) exp(-(|u| / v_s)^2)``
  (``v_s``: ``stribeck_velocity``; a static coefficient below the kinetic one counts as equal
  to it). A point "sticks" on a slope of angle ``alpha < atan(mu_s)`` by creeping at
  ``|u| = v_eps x / sqrt(1 - x^2)``, ``x = tan(alpha) / mu_s``; above the friction angle it
  slides with the Coulomb force to a relative ``(v_eps / |u|)^2 / 2``.

Rolling: the friction acts at the contact point and its moment ``x x f`` about the section's
centre is applied, so a cylinder on a slope rolls (the slip includes its spin, as PyElastica's
rolling friction of a rod on a plane), sliding only when ``mu_s < tan(alpha) / 3``.

The density is :func:`softloco.loads.kernels.contact_density`; its report gives the total
contact force and, per point, the penetration, normal force density and slip velocities.
"""

import math

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.loads.points import (
    COEF_COLUMNS,
    LOAD_CONTACT,
    SCALAR_COLUMNS,
    LoadRows,
    PointLoad,
    point_set_of,
    resultant,
)
from softloco.validation import as_float_array, as_number


def _coefficients(value, field):
    """(forward, backward, lateral) friction coefficients >= 0 from one number or three."""
    values = (value,) * 3 if np.ndim(value) == 0 else tuple(value)
    if len(values) != 3:
        raise field_error(ModelError, field, value,
                          "must be one coefficient or three (forward, backward, lateral)")
    return tuple(as_number(v, f"{field}[{k}]" if np.ndim(value) else field, ModelError, 0.0,
                           True) for k, v in enumerate(values))


def _unit_normal(normal):
    vector = as_float_array(normal, (3,), "normal", ModelError)
    norm = float(np.linalg.norm(vector))
    if not norm > 1e-12:
        raise field_error(ModelError, "normal", normal, "must be a non-zero vector (3,)")
    return vector / norm


def contact_parameters(weight_density, penetration, damping_ratio, mass_density):
    """``(stiffness, damping)`` of a penalty contact under which a resting load of
    ``weight_density`` (N per unit weight, N/m on a line) sinks by ``penetration`` (m), its
    vertical oscillation on ``mass_density`` (kg per unit weight) damped at ``damping_ratio``:
    ``k = w / delta``, ``c = 2 zeta sqrt(k m)``."""
    stiffness = weight_density / penetration
    return stiffness, 2.0 * damping_ratio * math.sqrt(stiffness * mass_density)


class GroundContact(PointLoad):
    """A plane ground under the material points of ``body`` (module docstring for the model).

    Parameters
    ----------
    body : str                    a body or beam with material points.
    stiffness : float             k, N/m per unit weight (N/m^2 on a line of sections), > 0.
    damping : float               c, N s/m per unit weight (N s/m^2 on a line), >= 0.
    friction : float or (3,)      kinetic coefficients: one, or (forward, backward, lateral),
                                  forward/backward along +s/-s of the point frames.
    static_friction : float, (3,) or None   static coefficients (None: the kinetic ones).
    normal : (3,)                 the plane's normal, world, out of the ground (normalized).
    origin : (3,)                 a point of the plane, world (m).
    slip_velocity : float         v_eps, m/s (> 0): the regularization of the stick-slip law.
    stribeck_velocity : float     v_s, m/s (> 0): where static friction gives way to kinetic.
    radius : float or None        a sphere swept over each point (m); None: the section of a
                                  line of sections (its elliptic half-axes), none for a cloud.
    """

    def __init__(self, body, stiffness, damping=0.0, friction=0.0, static_friction=None,
                 normal=(0.0, 0.0, 1.0), origin=(0.0, 0.0, 0.0), slip_velocity=1e-4,
                 stribeck_velocity=1e-3, radius=None):
        if not isinstance(body, str):
            raise field_error(ModelError, "body", body,
                              "must be the name of a body or beam of the model")
        self.body = body
        self.stiffness = as_number(stiffness, "stiffness", ModelError, 0.0)
        self.damping = as_number(damping, "damping", ModelError, 0.0, True)
        self.friction = _coefficients(friction, "friction")
        self.static_friction = (self.friction if static_friction is None
                                else _coefficients(static_friction, "static_friction"))
        self.normal = _unit_normal(normal)
        self.origin = as_float_array(origin, (3,), "origin", ModelError)
        self.slip_velocity = as_number(slip_velocity, "slip_velocity", ModelError, 0.0)
        self.stribeck_velocity = as_number(stribeck_velocity, "stribeck_velocity", ModelError,
                                           0.0)
        self.radius = None if radius is None else as_number(radius, "radius", ModelError, 0.0,
                                                            True)

    def _half_axes(self, points):
        """(n, 2): the elliptic half-axes (along n, along a) of the sections of ``points``."""
        section = points.points.section
        if self.radius is not None or section is None:
            return np.zeros((points.count, 2))
        if not callable(getattr(section, "properties", None)):
            raise field_error(ModelError, f"section of {self.body!r}", section,
                              "must be an EllipticSection (or CircularSection), or give radius=")
        p = section.properties(points.points.abscissa)
        return np.stack([np.broadcast_to(p.half_width, (points.count,)),
                         np.broadcast_to(p.half_height, (points.count,))], axis=1)

    def rows(self, model):
        """The load's :class:`~softloco.loads.points.LoadRows` on ``model`` (checked)."""
        points = point_set_of(model, self.body, "body")
        rows = points.count + (points.end >= 0)
        coef = np.zeros((rows, COEF_COLUMNS))
        coef[:points.count, :2] = self._half_axes(points)
        coef[:points.count, 2:5] = self.friction
        coef[:points.count, 5:8] = self.static_friction
        scalars = np.zeros(SCALAR_COLUMNS)
        scalars[:3] = self.normal
        scalars[3] = float(self.normal @ self.origin)
        scalars[4:8] = (self.stiffness, self.damping, self.slip_velocity, self.stribeck_velocity)
        scalars[8] = 0.0 if self.radius is None else self.radius
        return [LoadRows(LOAD_CONTACT, points, None, scalars, coef, np.zeros((rows, 6, 6)))]

    def describe(self):
        return (f"GroundContact(body={self.body!r}, stiffness={self.stiffness}, "
                f"damping={self.damping}, friction={list(self.friction)}, "
                f"static_friction={list(self.static_friction)}, normal={self.normal.tolist()}, "
                f"origin={self.origin.tolist()}, slip_velocity={self.slip_velocity}, "
                f"stribeck_velocity={self.stribeck_velocity}, radius={self.radius})")

    def report(self, t, model, poses, body_twists, q, dq):
        """``<body>.contact_force`` (3,): the total force of the ground, world axes (N);
        ``<body>.normal_force`` (N): its component along the normal; per point (n,):
        ``<body>.penetration`` (m), ``<body>.normal_density`` (N per unit weight),
        ``<body>.slip_axial`` and ``<body>.slip_lateral`` (m/s)."""
        motion, scratch, _, _, _, _ = self.evaluate(t, model, poses, body_twists, q, dq)
        points = model.point_set(self.body)
        first, n = points.first, points.count
        force, _, _ = resultant(motion, scratch.density, model.point_table.weight, first, n,
                                np.zeros(3))
        info = scratch.info[first:first + n]
        name = self.body
        return {f"{name}.contact_force": force, f"{name}.normal_force": float(force @ self.normal),
                f"{name}.penetration": np.maximum(info[:, 0], 0.0).copy(),
                f"{name}.normal_density": info[:, 1].copy(),
                f"{name}.slip_axial": info[:, 2].copy(), f"{name}.slip_lateral": info[:, 3].copy()}
