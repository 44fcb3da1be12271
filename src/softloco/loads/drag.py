"""Resistive (viscous) drag on an elongated body: Taylor's resistive-force model, per unit length.

The elongated-body theory of :mod:`softloco.loads.hydrodynamics` is inviscid: a straight body
aligned with a uniform stream feels no force at all. Real bodies also feel skin friction along
their axis and form drag across it. Per unit length, in the section frame, with the relative
velocity of the section's centre ``V_r = V - R^T v_f`` (m/s),

    f_s = -1/2 rho C_f P |V_r,s| V_r,s          (skin friction, wetted perimeter P)
    f_n = -1/2 rho C_D (2 b) |V_r,n| V_r,n       (form drag across n, frontal height 2 b)
    f_a = -1/2 rho C_D (2 a) |V_r,a| V_r,a       (form drag across a, frontal width 2 a)

with ``a(X)``, ``b(X)`` the half-width (along n) and half-height (along a) of the elliptic section
and ``P`` its perimeter (Ramanujan's approximation). The load is not in the paper; the dead-fish
scenario uses it to show that, without the vortices, the body drifts downstream.
"""

import numpy as np

from softloco.errors import ModelError, field_error
from softloco.loads.flows import AmbientFlow, UniformFlow
from softloco.loads.points import (
    COEF_COLUMNS,
    LOAD_DRAG,
    SCALAR_COLUMNS,
    LoadRows,
    PointLoad,
    point_set_of,
    resultant,
)
from softloco.validation import as_number


def ellipse_perimeter(a, b):
    """Perimeter (m) of ellipses of half-axes a, b (m), Ramanujan's second approximation."""
    h = ((a - b) / (a + b)) ** 2
    return np.pi * (a + b) * (1.0 + 3.0 * h / (10.0 + np.sqrt(4.0 - 3.0 * h)))


class ResistiveDrag(PointLoad):
    """Skin friction and form drag on the sections of the body or beam ``body`` in ``flow``.

    Parameters
    ----------
    body : str                  a body or beam whose material points are a line of elliptic
                                sections (a beam, or ``points=ElongatedBody(..., section=...)``).
    flow : AmbientFlow, optional  the fluid's velocity field (default: at rest).
    fluid_density : float       kg/m^3.
    friction_coefficient : float  C_f (skin friction on the wetted perimeter); 0.01 is typical of
                                  a fish-sized body at Re ~ 1e5.
    form_coefficient : float    C_D across the body (about 1 for an elliptic cylinder).

    The per-point density is :func:`softloco.loads.kernels.drag_density`.
    """

    def __init__(self, body, flow=None, fluid_density=1000.0, friction_coefficient=0.01,
                 form_coefficient=1.0):
        if not isinstance(body, str):
            raise field_error(ModelError, "body", body,
                              "must be the name of a body or beam of the model")
        self.body = body
        self.flow = UniformFlow() if flow is None else flow
        if not isinstance(self.flow, AmbientFlow):
            raise field_error(ModelError, "flow", flow, "must be a softloco AmbientFlow")
        self.fluid_density = as_number(fluid_density, "fluid_density", ModelError, 0.0, True)
        self.friction_coefficient = as_number(friction_coefficient, "friction_coefficient",
                                              ModelError, 0.0, True)
        self.form_coefficient = as_number(form_coefficient, "form_coefficient", ModelError, 0.0,
                                          True)

    def rows(self, model):
        """The load's :class:`~softloco.loads.points.LoadRows` on ``model`` (checked)."""
        points = point_set_of(model, self.body, "body")
        section = points.points.section
        if section is None or not callable(getattr(section, "properties", None)):
            raise field_error(ModelError, f"section of {self.body!r}", section,
                              "must be an EllipticSection (or CircularSection) of a line of "
                              "sections (a beam, or points=ElongatedBody(..., section=...))")
        p = section.properties(points.points.abscissa)
        half_rho = 0.5 * self.fluid_density
        rows = points.count + (points.end >= 0)
        coef = np.zeros((rows, COEF_COLUMNS))
        coef[:points.count, 0] = half_rho * self.friction_coefficient * ellipse_perimeter(
            p.half_width, p.half_height)
        coef[:points.count, 1] = half_rho * self.form_coefficient * 2.0 * p.half_height
        coef[:points.count, 2] = half_rho * self.form_coefficient * 2.0 * p.half_width
        return [LoadRows(LOAD_DRAG, points, self.flow, np.zeros(SCALAR_COLUMNS), coef,
                         np.zeros((rows, 6, 6)))]

    def describe(self):
        return (f"ResistiveDrag(body={self.body!r}, flow={type(self.flow).__name__}, "
                f"fluid_density={self.fluid_density}, "
                f"friction_coefficient={self.friction_coefficient}, "
                f"form_coefficient={self.form_coefficient})")

    def report(self, t, model, poses, body_twists, q, dq):
        """``<body>.drag_force`` (3,): the total drag force, world axes (N)."""
        motion, scratch, _, _, _, _ = self.evaluate(t, model, poses, body_twists, q, dq)
        points = model.point_set(self.body)
        force, _, _ = resultant(motion, scratch.density, model.point_table.weight, points.first,
                             points.count, np.zeros(3))
        return {f"{self.body}.drag_force": force}
