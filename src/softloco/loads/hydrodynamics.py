"""Large-amplitude elongated-body theory (LAEBT) of a swimming body in an ambient flow.

The reactive hydrodynamic load of the paper's Appendix 1.2 (eqs. 43-48, after Candelier, Porez
and Boyer 2013; Boyer et al. 2010, Candelier, Boyer and Leroyer 2011 in a fluid at rest) on an
elongated body with elliptic sections (a beam or a rigid body), applied at its material points.

Notation (docs/physics.md#conventions)
--------------------------------------
Section frame ``(s, n, a)`` at abscissa X, rotation R (section to world), origin O(X) on the
axis; ``eta = (V, Omega)`` its twist (section frame); ``v_f``, ``G = grad v_f`` (world,
``G[i, j] = d v_i / d x_j``), ``d_t v_f`` (partial time derivative) the ambient flow at O(X);
local quantities ``V_f = R^T v_f``, ``G_l = R^T G R``, ``gamma_l = R^T (d_t v_f + G v_f)`` (the
fluid particles' acceleration). Relative twist ``eta_r = (V_r, Omega)``, ``V_r = V - V_f``
(resolution A5: the angular part is the section's own Omega).

Section added mass (per unit length, 2-D potential flow about an ellipse)
-------------------------------------------------------------------------
An ellipse of semi-axis ``A`` along its motion and ``B`` across it has the added mass
``rho pi B^2`` (its surface potential is ``phi = -W (B / A) x``, kinetic energy
``-rho/2 \\oint phi d phi/dN = rho pi B^2 W^2 / 2``; a flat plate moving broadside, ``A -> 0``,
keeps ``rho pi B^2``, edgewise ``B -> 0`` none). With the half-width ``a`` along n and the
half-height ``b`` along a (:class:`~softloco.bodies.EllipticSection`)::

    m_f2 = rho pi b^2   (motion along n),   m_f3 = rho pi a^2   (motion along a),
    I_f1 = rho pi (a^2 - b^2)^2 / 8          (roll about s),     m_f1 = I_f2 = I_f3 = 0,

``M_f = diag(0, m_f2, m_f3, I_f1, 0, 0)`` and the displaced mass ``m_b = rho pi a b``
(:func:`elliptic_added_mass`).

Distributed load (eq. 43 with eqs. 47-48), per unit length, section frame, about O(X)
-------------------------------------------------------------------------------------
``F = -M_f d(eta_r)/dt + ad*_{eta_r}(M_f eta_r) - F_flow``, with ``d/dt`` at fixed X of the
section-frame components. The flow seen by the moving section changes as

    d/dt (R^T v_f(p(t), t)) = -Omega x V_f + R^T d_t v_f + G_l V        (p_dot = R V),

so ``d V_r/dt = V_dot + q``, ``q = Omega x V_f - R^T d_t v_f - G_l V``. The body-acceleration part
``-M_f eta_dot`` is returned as added inertia (exact, no lag); the rest is a force::

    f = -m_f q - Omega x P + m_b R^T (gamma_f - g) - G_l P,        P = m_f V_r,
    m = -V_r x P - Omega x (I_f Omega) + couple (eq. 48, below).

``m_b R^T gamma_f`` is the Froude-Krylov force (ambient pressure gradient, eq. 47; m_b the
displaced fluid mass ``rho_fluid x area``); ``-m_b R^T g`` is the buoyancy (``buoyancy=True``,
``g`` the model's gravity); ``-G_l P`` is the second term of eq. 47 (``R^T nabla_X v_f = G R``:
the gradient along the beam coordinates, footnote 14). Checks (tests/analytic/
test_hydrodynamics.py): a fixed body in a steady linear irrotational flow gets Taylor's force
``m_b G u + G M u = m_b (u.grad) u + grad(u.M u / 2)``; a moving circular cylinder in such a flow
gets Auton, Hunt and Prud'homme's ``(m_b + m_a) Du/Dt - m_a V_dot``, independent of V; in a fluid
at rest a rigid body obeys Kirchhoff's equations (impulse and energy conserved).

Tip (wake) wrench, eq. 44, at X = l (``wake=True``)
--------------------------------------------------
``F(l) = +(M_f eta_r)(e1^T eta_r) - (1/2)(eta_r^T M_f eta_r) e1``, ``F(0) = 0``, with M_f at X = l.
SIGN: this is the opposite of eq. 44's usual form (``-(M eta)(e1^T eta) + 1/2 ...``;
docs/physics.md#a8-sign-of-the-tail-wrench-eq-44),
which is the correct one only for ``e1`` pointing from the tail into the body. Here e1 = s points
from X = 0 (the nose, the reference frame) to X = l (the tail), and a fish swimming forward has
``e1^T eta_r < 0``. Independent checks fix the sign: the momentum balance (the wake
behind the tail gains the lateral impulse ``m w`` per unit length at the rate ``-V_s``, so the
body gets ``V_s m w``); Lighthill's (1960) mean thrust ``T = [m (h_t^2 - U^2 h_x^2) / 2]_tail``;
Jones' slender-wing lift ``m(l) U^2 alpha`` with induced drag ``L alpha / 2``, and the power of
the tip wrench ``-(1/2) m w^2 |V_s| <= 0`` (energy shed into the wake). The printed sign gives a
destabilising lateral tip force and a wake that feeds energy into the body.
The nose term ``F(0) = 0`` assumes a pointed nose (``m_f(0) = 0``).

Couple of eq. 48 (``flow_couple``)
---------------------------------
The printed coefficient ``m~_f = (m_f / 4)(a db/dX + 3 b da/dX`` is garbled (A7). Derivation:
on a tapered body the surface normal has the axial component
``N_s = -(a' b cos^2 t + a b' sin^2 t)`` (per ``dt dX``, surface ``(X, a cos t, b sin t)``); the
pressure ``p = -rho d_t phi = rho W_dot b cos t`` of the lateral acceleration ``W_dot`` along n
pushes it axially, off the axis, so the strip carries the couple about a::

    m_a = \\oint x_n p N_s dt = -m~_a W_dot,   m~_a = (rho pi a b / 4)(a b' + 3 b a'),

the printed bracket with the prefactor ``rho pi a b / 4 = m_b / 4`` (not the lateral added mass).
The same calculation for a lateral acceleration along a gives the couple about n
``+m~_n W3_dot``, ``m~_n = (rho pi a b / 4)(b a' + 3 a b')``. ``W_dot`` is the relative
acceleration ``d V_r / dt`` of eq. 48 (so ``V_dot + q``). Its body-acceleration part must be
added inertia, and the added inertia of a potential flow is symmetric (Green's reciprocity: the
rotation of a tapered section about a moves its surface axially, ``(e_a x x) . N = -x_n N_s``,
and that boundary velocity carries the lateral impulse ``-m~_a Omega3``): ``flow_couple="derived"``
therefore adds the entries ``A[1, 5] = A[5, 1] = m~_a`` and ``A[2, 4] = A[4, 2] = -m~_n`` to the
section's added mass, i.e. eq. 48's couple plus its reciprocal lateral force ``-m~_a Omega3_dot``
(and ``-m~_n`` along a); the velocity- and flow-dependent part ``-m~_a q_2``, ``+m~_n q_3`` is
a force. PLANAR-ONLY: eq. 48 is the paper's planar (swimming in the plane (s, n)) couple, about
a; the couple about n is the same derivation in the other plane and vanishes in planar motion.
The velocity-squared pressure couples of the same (higher) slender-body order are not modelled
in either plane, and neither is the couple of the ambient pressure on the tapered surface (that
one only redistributes the Froude-Krylov force along the body). ``flow_couple="none"`` drops
both; m~ vanishes on uniform sections. Section slopes a', b' come from central differences of
the section profiles.

Cost of "derived" on a rounded nose. For ``a, b ~ sqrt(X)`` the strip density
``m_b + m_f2 ~ X`` vanishes at the nose while ``m~_a ~ X`` has a finite slope; integrating the
coupling ``2 m~ W Omega3 ~ m~ d(W^2)/dX`` by parts shows an effective lateral density
``m_b + m_f2 - dm~/dX``, negative over the first ~0.6 mm of the surrogate fish of
docs/physics.md#a6-fish-profile (slender-body
theory does not hold there). With 50 segments the nose segment's inertia stays positive but
nearly singular (smallest/largest eigenvalue 4.5e-8, against 1.4e-6 with "none"): explicit
methods then take ~10 times more steps (DOP853, 0.02 s of the A6 fish in still water: 16704
steps against 1562), Radau does not care (0.02 s in the 0.57 m/s stream: 336 against 314
steps). From ~80 segments on the nose segment becomes indefinite, and the load refuses the
model (ModelError naming ``flow_couple``).

Where it acts: on the material points of any elongated body (:mod:`softloco.model.points`):
the Gauss points of a geometrically exact beam's segments, the sections of a floating-frame
beam (its added inertia then reaches the modes), or a rigid body declared with
``points=ElongatedBody(length, section)``; the tip wrench at the line's end section. The
per-point density is :func:`softloco.loads.kernels.hydrodynamic_density`, evaluated inside the
compiled step loop (:mod:`softloco.loads.points`).
"""


import numpy as np

from softloco.bodies.sections import EllipticSection
from softloco.errors import ModelError, field_error
from softloco.loads.flows import AmbientFlow
from softloco.loads.points import (
    COEF_COLUMNS,
    LOAD_HYDRODYNAMICS,
    SCALAR_COLUMNS,
    LoadRows,
    PointLoad,
    point_set_of,
    rest_definiteness,
    resultant,
)
from softloco.validation import as_flag, as_number

FLOW_COUPLES = ("derived", "none")


def elliptic_added_mass(half_width, half_height, fluid_density=1000.0):
    """Added-mass coefficients per unit length of elliptic sections (arrays or numbers).

    ``half_width`` a along n, ``half_height`` b along a (m); returns ``(m_f2, m_f3, I_f1, m_b)``
    = ``(rho pi b^2, rho pi a^2, rho pi (a^2 - b^2)^2 / 8, rho pi a b)``: lateral added masses
    along n and a (kg/m), roll added inertia about s (kg m) and displaced mass (kg/m).
    """
    a = np.asarray(half_width, dtype=float)
    b = np.asarray(half_height, dtype=float)
    rho = float(fluid_density)
    return (rho * np.pi * b**2, rho * np.pi * a**2, rho * np.pi * (a**2 - b**2) ** 2 / 8.0,
            rho * np.pi * a * b)


def _couple_coefficients(a, b, da, db, fluid_density):
    """``(m~_a, m~_n)`` of the derived eq. 48 couples (kg), see the module docstring."""
    scale = fluid_density * np.pi * a * b / 4.0
    return scale * (a * db + 3.0 * b * da), scale * (b * da + 3.0 * a * db)


class ElongatedBodyHydrodynamics(PointLoad):
    """Reactive LAEBT hydrodynamics (eqs. 43-48) on the sections of an elongated body.

    Parameters
    ----------
    body : str
        A body or beam of the model whose material points are a line of elliptic (or circular)
        sections: a geometrically exact or floating-frame beam, or a rigid body declared with
        ``points=ElongatedBody(length, section=EllipticSection(...))``.
    flow : AmbientFlow, optional
        Ambient flow (:mod:`softloco.loads.flows`); None is a fluid at rest.
    fluid_density : float
        rho, kg/m^3.
    wake : bool
        Apply the tip wrench of eq. 44 at the end section X = l (vorticity shed at the tail).
    flow_couple : {"derived", "none"}
        The couple of eq. 48 with the derived coefficients and its reciprocal term in the added
        inertia, or none (module docstring).
    buoyancy : bool
        Add the hydrostatic buoyancy ``-rho A g`` (g the model's gravity) to the Froude-Krylov
        force; nothing when the model has no gravity.

    Through the loads interface, ``wrenches`` gives the wrench on each body (body frame, about
    its origin) without the acceleration term, and the added inertia: the load ``-A eta_dot``
    of ``-M_f d(eta_r)/dt`` (and of the eq. 48 couple), on the modes too for a floating-frame
    body. ``report`` gives, in world axes: ``hydro_force`` (3,) N and ``hydro_moment`` (3,) N m
    about the base origin of the hydrodynamic load EXCLUDING the added-mass reaction
    ``-A eta_dot`` (it needs the accelerations, which a load does not see), ``wake_force`` /
    ``wake_moment``, the same for the tip wrench alone (zero with ``wake=False``), and
    ``wake_power`` (1,) W, the tip wrench's power in the relative motion ``F(l) . eta_r(l) =
    (eta_r^T M_f eta_r) (e1^T eta_r) / 2``: minus the kinetic energy shed into the wake per
    unit time.
    """

    def __init__(self, body, flow=None, fluid_density=1000.0, wake=True, flow_couple="derived",
                 buoyancy=True):
        if not isinstance(body, str):
            raise field_error(ModelError, "body", body,
                              "must be the name of a body or beam of the model")
        if flow is not None and not isinstance(flow, AmbientFlow):
            raise field_error(ModelError, "flow", flow,
                              "must be None (fluid at rest) or a softloco AmbientFlow")
        rho = as_number(fluid_density, "fluid_density", ModelError, minimum=0.0)
        wake, buoyancy = as_flag(wake, "wake", ModelError), as_flag(buoyancy, "buoyancy", ModelError)
        if flow_couple not in FLOW_COUPLES:
            raise field_error(ModelError, "flow_couple", flow_couple,
                              f"must be one of {list(FLOW_COUPLES)}")
        self.body = body
        self.flow = flow
        self.fluid_density = rho
        self.wake = wake
        self.flow_couple = flow_couple
        self.buoyancy = buoyancy

    def rows(self, model):
        """The load's :class:`~softloco.loads.points.LoadRows` on ``model`` (checked)."""
        points = point_set_of(model, self.body, "body")
        section, length = points.points.section, points.points.length
        if not isinstance(section, EllipticSection) or length is None:
            raise field_error(ModelError, f"section of {self.body!r}", section,
                              "must be an EllipticSection (or CircularSection) of a line of "
                              "sections (a beam, or points=ElongatedBody(..., section=...))")
        X = np.append(points.points.abscissa, length)       # the points, then the end
        a = _profile(section.half_width, X, "half_width", self.body)
        b = _profile(section.half_height, X, "half_height", self.body)
        rho = self.fluid_density
        m2, m3, I1, mb = elliptic_added_mass(a, b, rho)
        coef = np.zeros((X.size, COEF_COLUMNS))
        coef[:, 0], coef[:, 1], coef[:, 2], coef[:, 3] = m2, m3, I1, mb
        if self.flow_couple == "derived":
            delta = 1e-6 * length
            lo, hi = np.clip(X[:-1] - delta, 0.0, length), np.clip(X[:-1] + delta, 0.0, length)
            da = (_profile(section.half_width, hi, "half_width", self.body)
                  - _profile(section.half_width, lo, "half_width", self.body)) / (hi - lo)
            db = (_profile(section.half_height, hi, "half_height", self.body)
                  - _profile(section.half_height, lo, "half_height", self.body)) / (hi - lo)
            coef[:-1, 4], coef[:-1, 5] = _couple_coefficients(a[:-1], b[:-1], da, db, rho)
        added = np.zeros((X.size, 6, 6))
        for k in range(X.size - 1):
            added[k] = np.diag([0.0, m2[k], m3[k], I1[k], 0.0, 0.0])
            added[k, 1, 5] = added[k, 5, 1] = coef[k, 4]
            added[k, 2, 4] = added[k, 4, 2] = -coef[k, 5]
        scalars = np.zeros(SCALAR_COLUMNS)
        scalars[0], scalars[1] = float(self.wake), float(self.buoyancy)
        rows = [LoadRows(LOAD_HYDRODYNAMICS, points, self.flow, scalars, coef, added)]
        rest_definiteness(model, rows, "flow_couple", self.flow_couple,
                          "sections too short for the section slopes; use fewer segments or "
                          "flow_couple='none'")
        return rows

    def describe(self):
        return (f"ElongatedBodyHydrodynamics(body={self.body!r}, flow={type(self.flow).__name__}, "
                f"fluid_density={self.fluid_density}, wake={self.wake}, "
                f"flow_couple={self.flow_couple!r}, buoyancy={self.buoyancy})")

    def report(self, t, model, poses, body_twists, q, dq):
        """World-axis resultants about the base origin (added-mass reaction excluded)."""
        motion, scratch, _, _, _, _ = self.evaluate(t, model, poses, body_twists, q, dq)
        points = model.point_set(self.body)
        origin = np.asarray(poses, dtype=float)[0, :3, 3]
        force, moment, _ = resultant(motion, scratch.density, model.point_table.weight,
                                  points.first, points.count + 1, origin)
        end = points.end
        wake_force, wake_moment, _ = resultant(motion, scratch.density, model.point_table.weight,
                                            end, 1, origin)
        eta = motion.twist[end].copy()
        eta[:3] -= motion.pose[end, :3, :3].T @ scratch.velocity[end]
        return {"hydro_force": force, "hydro_moment": moment, "wake_force": wake_force,
                "wake_moment": wake_moment,
                "wake_power": np.array([scratch.density[end] @ eta])}


def _profile(function, X, field, body):
    values = np.asarray(function(X), dtype=float) * np.ones_like(X)
    bad = ~np.isfinite(values) | (values < 0.0)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise field_error(ModelError, f"{field} of {body!r}", float(values[k]),
                          f"must be finite and >= 0 (at X = {float(X[k]):.6g} m)")
    return values
