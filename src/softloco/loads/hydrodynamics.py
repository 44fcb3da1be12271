"""Large-amplitude elongated-body theory (LAEBT) of a swimming beam in an ambient flow.

The reactive hydrodynamic load of the paper's Appendix 1.2 (eqs. 43-48, after Candelier, Porez
and Boyer 2013; Boyer et al. 2010, Candelier, Boyer and Leroyer 2011 in a fluid at rest) on a
geometrically exact beam with elliptic sections, applied at the Gauss points of its segments.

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

Performance: the per-point arithmetic is one Numba kernel; everything constant (points, offsets,
weights, section coefficients, the segments' added inertias) is computed once per model (cached
on the model object). Measured, 50 segments x 6 Gauss points + tip: ``wrenches`` 13-27 us in a
fluid at rest, 30-40 us with a UniformFlow of which ~11 us is the flow's own ``evaluate``
(kernel alone ~12 us) on this 2-core machine.
"""


import numba
import numpy as np

from softloco.bodies.sections import EllipticSection
from softloco.errors import ModelError, StateError, field_error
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


# ---------------------------------------------------------------------------------------------
# Compiled kernels
# ---------------------------------------------------------------------------------------------
# coef columns
_M2, _M3, _I1, _MB, _MTA, _MTN = range(6)


@numba.njit(cache=True)
def _point_positions(poses, body, offset):
    """World positions (n, 3) of the points ``offset[i] e1`` of the frames ``poses[body[i]]``."""
    n = body.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        j = body[i]
        x = offset[i]
        for r in range(3):
            out[i, r] = poses[j, r, 3] + poses[j, r, 0] * x
    return out


@numba.njit(cache=True)
def _hydrodynamic_wrenches(poses, twists, body, offset, weight, coef, velocity, gradient, rate,
                           gravity, wake, nb):
    """Body wrenches (nb, 6) of the LAEBT load without its added-inertia part, and the tip
    (wake) wrench (7,): [0:6] in the tip section frame about the tip, [6] its power in the
    relative motion ``F . eta_r`` (W).

    Points 0..n-1 are Gauss points (weights ``weight``); point n (if ``wake``) is the tip.
    ``velocity``, ``gradient``, ``rate``: flow at the points, world axes.
    """
    n = weight.shape[0]
    out = np.zeros((nb, 6))
    tip = np.zeros(7)
    count = n + 1 if wake else n
    Vf = np.empty(3)
    at = np.empty(3)
    gl = np.empty(3)
    work = np.empty((7, 3))
    vw, pw, Gv, GV, GP, GlV, GlP = work[0], work[1], work[2], work[3], work[4], work[5], work[6]
    for i in range(count):
        j = body[i]
        x = offset[i]
        R = poses[j, :3, :3]
        w1, w2, w3 = twists[j, 3], twists[j, 4], twists[j, 5]
        # point velocity V + Omega x (x e1)
        V1 = twists[j, 0]
        V2 = twists[j, 1] + x * w3
        V3 = twists[j, 2] - x * w2
        for r in range(3):
            Vf[r] = R[0, r] * velocity[i, 0] + R[1, r] * velocity[i, 1] + R[2, r] * velocity[i, 2]
        m2, m3, I1 = coef[i, _M2], coef[i, _M3], coef[i, _I1]
        Vr1, Vr2, Vr3 = V1 - Vf[0], V2 - Vf[1], V3 - Vf[2]
        P2, P3 = m2 * Vr2, m3 * Vr3       # P1 = 0
        Pi1 = I1 * w1                     # angular impulse (I1 w1, 0, 0)
        if i == n:
            # tip (eq. 44): F = (M eta_r)(e1^T eta_r) - (1/2)(eta_r^T M eta_r) e1
            half_energy = 0.5 * (Vr2 * P2 + Vr3 * P3 + w1 * Pi1)
            f1, f2, f3 = -half_energy, P2 * Vr1, P3 * Vr1
            tip[0], tip[1], tip[2] = f1, f2, f3
            tip[3], tip[4], tip[5] = Pi1 * Vr1, 0.0, 0.0
            tip[6] = f1 * Vr1 + f2 * Vr2 + f3 * Vr3 + tip[3] * w1
            out[j, 0] += f1
            out[j, 1] += f2
            out[j, 2] += f3
            out[j, 3] += Pi1 * Vr1
            out[j, 4] += -x * f3
            out[j, 5] += x * f2
            continue
        # world-frame products with the gradient: G v, G (R V), G (R P)
        for r in range(3):
            vw[r] = R[r, 0] * V1 + R[r, 1] * V2 + R[r, 2] * V3
            pw[r] = R[r, 1] * P2 + R[r, 2] * P3
        for r in range(3):
            Gv[r] = (gradient[i, r, 0] * velocity[i, 0] + gradient[i, r, 1] * velocity[i, 1]
                     + gradient[i, r, 2] * velocity[i, 2])
            GV[r] = gradient[i, r, 0] * vw[0] + gradient[i, r, 1] * vw[1] + gradient[i, r, 2] * vw[2]
            GP[r] = gradient[i, r, 0] * pw[0] + gradient[i, r, 1] * pw[1] + gradient[i, r, 2] * pw[2]
        # local: R^T d_t v, R^T (d_t v + G v - g) (fluid acceleration minus gravity), G_l V, G_l P
        for r in range(3):
            at[r] = R[0, r] * rate[i, 0] + R[1, r] * rate[i, 1] + R[2, r] * rate[i, 2]
            gl[r] = (R[0, r] * (rate[i, 0] + Gv[0] - gravity[0])
                     + R[1, r] * (rate[i, 1] + Gv[1] - gravity[1])
                     + R[2, r] * (rate[i, 2] + Gv[2] - gravity[2]))
            GlV[r] = R[0, r] * GV[0] + R[1, r] * GV[1] + R[2, r] * GV[2]
            GlP[r] = R[0, r] * GP[0] + R[1, r] * GP[1] + R[2, r] * GP[2]
        # q = Omega x V_f - R^T d_t v_f - G_l V   (d V_r / dt = V_dot + q)
        q2 = w3 * Vf[0] - w1 * Vf[2] - at[1] - GlV[1]
        q3 = w1 * Vf[1] - w2 * Vf[0] - at[2] - GlV[2]
        mb = coef[i, _MB]
        # f = -m_f q - Omega x P + m_b (gamma_l - g_l) - G_l P,  P = (0, P2, P3)
        f1 = -(w2 * P3 - w3 * P2) + mb * gl[0] - GlP[0]
        f2 = -m2 * q2 + w1 * P3 + mb * gl[1] - GlP[1]
        f3 = -m3 * q3 - w1 * P2 + mb * gl[2] - GlP[2]
        # m = -V_r x P - Omega x (Pi1, 0, 0) + couples (eq. 48, derived)
        c1 = -(Vr2 * P3 - Vr3 * P2)
        c2 = -(Vr3 * 0.0 - Vr1 * P3) - w3 * Pi1 + coef[i, _MTN] * q3
        c3 = -(Vr1 * P2 - Vr2 * 0.0) + w2 * Pi1 - coef[i, _MTA] * q2
        wt = weight[i]
        out[j, 0] += wt * f1
        out[j, 1] += wt * f2
        out[j, 2] += wt * f3
        # about the segment origin: m + (x e1) x f
        out[j, 3] += wt * c1
        out[j, 4] += wt * (c2 - x * f3)
        out[j, 5] += wt * (c3 + x * f2)
    return out, tip


# ---------------------------------------------------------------------------------------------
# The load
# ---------------------------------------------------------------------------------------------
class _Setup:
    """Constant per-model arrays of an :class:`ElongatedBodyHydrodynamics` load."""

    def __init__(self, load, model):
        layout = model.beam_layout(load.beam)
        section = layout.beam.section
        if not isinstance(section, EllipticSection):
            raise field_error(ModelError, f"section of beam {load.beam!r}", section,
                              "must be an EllipticSection (or CircularSection)")
        point_bodies, offsets, X, weight = layout.material_point_bodies(model)
        bodies = np.array([model.body_index(name) for name in layout.segment_bodies],
                          dtype=np.int64)
        length = layout.beam.length
        # Gauss points, then the tip X = l on the last segment (x = h)
        X_all = np.concatenate((X, [length]))
        self.body = np.concatenate((point_bodies, bodies[-1:]))
        self.offset = np.concatenate((offsets, [layout.h]))
        self.weight = np.ascontiguousarray(weight, dtype=float)
        a = self._profile(section.half_width, X_all, "half_width", load.beam)
        b = self._profile(section.half_height, X_all, "half_height", load.beam)
        rho = load.fluid_density
        m2, m3, I1, mb = elliptic_added_mass(a, b, rho)
        coef = np.zeros((X_all.size, 6))
        coef[:, _M2], coef[:, _M3], coef[:, _I1], coef[:, _MB] = m2, m3, I1, mb
        if load.flow_couple == "derived":
            delta = 1e-6 * length
            lo, hi = np.clip(X - delta, 0.0, length), np.clip(X + delta, 0.0, length)
            da = (self._profile(section.half_width, hi, "half_width", load.beam)
                  - self._profile(section.half_width, lo, "half_width", load.beam)) / (hi - lo)
            db = (self._profile(section.half_height, hi, "half_height", load.beam)
                  - self._profile(section.half_height, lo, "half_height", load.beam)) / (hi - lo)
            mta, mtn = _couple_coefficients(a[:-1], b[:-1], da, db, rho)
            coef[:-1, _MTA], coef[:-1, _MTN] = mta, mtn
        self.coef = coef
        # added inertia per segment: sum_w Ad_x^T M_p Ad_x, Ad_x = [[I, -x e1^], [0, I]]
        added = np.zeros((model.nb, 6, 6))
        e1_hat = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
        for i in range(X.size):
            Mp = np.diag([0.0, m2[i], m3[i], I1[i], 0.0, 0.0])
            Mp[1, 5] = Mp[5, 1] = coef[i, _MTA]
            Mp[2, 4] = Mp[4, 2] = -coef[i, _MTN]
            T = np.eye(6)
            T[:3, 3:] = -self.offset[i] * e1_hat
            added[self.body[i]] += weight[i] * (T.T @ Mp @ T)
        self._check_definite(model, bodies, added, load)
        self.added = added
        gravity = np.asarray(model.gravity, dtype=float)
        self.gravity = gravity.copy() if load.buoyancy else np.zeros(3)
        n = X_all.size
        self.rest = (np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3)))
        self.npoints = n

    @staticmethod
    def _profile(function, X, field, beam):
        values = np.asarray(function(X), dtype=float) * np.ones_like(X)
        bad = ~np.isfinite(values) | (values < 0.0)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise field_error(ModelError, f"{field} of beam {beam!r}", float(values[k]),
                              f"must be finite and >= 0 (at X = {float(X[k]):.6g} m)")
        return values

    @staticmethod
    def _check_definite(model, bodies, added, load):
        """The body inertia plus the added inertia of every segment must stay positive definite
        (the derived eq. 48 coupling can break it on very short, steeply tapered segments)."""
        for k, j in enumerate(bodies):
            total = model.body_inertia[j] + added[j]
            if np.linalg.eigvalsh(0.5 * (total + total.T))[0] <= 0.0:
                raise field_error(
                    ModelError, "flow_couple", load.flow_couple,
                    f"makes the inertia of segment {k} of beam {load.beam!r} indefinite "
                    "(segments too short for the section slopes): use fewer segments or "
                    "flow_couple='none'")


class ElongatedBodyHydrodynamics:
    """Reactive LAEBT hydrodynamics (eqs. 43-48) on the geometrically exact beam ``beam``.

    Parameters
    ----------
    beam : str
        Name of a geometrically exact beam of the model with an elliptic (or circular) section.
    flow : AmbientFlow, optional
        Ambient flow (:mod:`softloco.loads.flows`: ``evaluate(points (n, 3), t)`` returning a
        FlowSample); None is a fluid at rest.
    fluid_density : float
        rho, kg/m^3.
    wake : bool
        Apply the tip wrench of eq. 44 at X = l (vorticity shed at the tail).
    flow_couple : {"derived", "none"}
        The couple of eq. 48 with the derived coefficients and its reciprocal term in the added
        inertia, or none (module docstring).
    buoyancy : bool
        Add the hydrostatic buoyancy ``-rho A g`` (g the model's gravity) to the Froude-Krylov
        force; nothing when the model has no gravity.

    ``wrenches`` returns the wrench on each segment (body frame, about its origin) without the
    acceleration term, and the added inertia (nb, 6, 6): the load ``-A eta_dot`` of
    ``-M_f d(eta_r)/dt`` (and of the eq. 48 couple), constant in the segment frames.
    ``report`` gives, in world axes: ``hydro_force`` (3,) N and ``hydro_moment`` (3,) N m about
    the base origin of the hydrodynamic load EXCLUDING the added-mass reaction ``-A eta_dot``
    (it needs the accelerations, which a load does not see), ``wake_force`` / ``wake_moment``,
    the same for the tip wrench alone (zero with ``wake=False``), and ``wake_power`` (1,) W,
    the tip wrench's power in the relative motion ``F(l) . eta_r(l) = (eta_r^T M_f eta_r)
    (e1^T eta_r) / 2``: minus the kinetic energy shed into the wake per unit time.
    """

    def __init__(self, beam, flow=None, fluid_density=1000.0, wake=True, flow_couple="derived",
                 buoyancy=True):
        if not isinstance(beam, str):
            raise field_error(ModelError, "beam", beam, "must be the name of a beam of the model")
        if flow is not None and not callable(getattr(flow, "evaluate", None)):
            raise field_error(ModelError, "flow", flow,
                              "must be None (fluid at rest) or an AmbientFlow with evaluate()")
        rho = as_number(fluid_density, "fluid_density", ModelError, minimum=0.0)
        wake, buoyancy = as_flag(wake, "wake", ModelError), as_flag(buoyancy, "buoyancy", ModelError)
        if flow_couple not in FLOW_COUPLES:
            raise field_error(ModelError, "flow_couple", flow_couple,
                              f"must be one of {list(FLOW_COUPLES)}")
        self.beam = beam
        self.flow = flow
        self.fluid_density = rho
        self.wake = wake
        self.flow_couple = flow_couple
        self.buoyancy = buoyancy
        self._setups = {}

    def _setup(self, model):
        entry = self._setups.get(id(model))
        if entry is None or entry[0] is not model:
            entry = (model, _Setup(self, model))   # the model is kept: its id stays unique
            self._setups[id(model)] = entry
        return entry[1]

    def _flow_at(self, setup, poses, t):
        if self.flow is None:
            return setup.rest
        points = _point_positions(poses, setup.body, setup.offset)
        sample = self.flow.evaluate(points, t)
        n = setup.npoints
        velocity = np.ascontiguousarray(sample.velocity, dtype=np.float64)
        gradient = np.ascontiguousarray(sample.gradient, dtype=np.float64)
        rate = np.ascontiguousarray(sample.time_derivative, dtype=np.float64)
        if velocity.shape != (n, 3) or gradient.shape != (n, 3, 3) or rate.shape != (n, 3):
            raise field_error(StateError, f"flow sample of {type(self.flow).__name__}",
                              (velocity.shape, gradient.shape, rate.shape),
                              f"must have shapes ({n}, 3), ({n}, 3, 3), ({n}, 3)")
        return velocity, gradient, rate

    def _compute(self, t, model, poses, body_twists):
        setup = self._setup(model)
        poses = np.ascontiguousarray(poses, dtype=np.float64)
        twists = np.ascontiguousarray(body_twists, dtype=np.float64)
        velocity, gradient, rate = self._flow_at(setup, poses, t)
        wrench, tip = _hydrodynamic_wrenches(
            poses, twists, setup.body, setup.offset, setup.weight, setup.coef, velocity,
            gradient, rate, setup.gravity, self.wake, model.nb)
        return setup, wrench, tip

    def wrenches(self, t, model, poses, body_twists, q, dq):
        """``(external_wrench (nb, 6), added_inertia (nb, 6, 6))``, body frames (see class)."""
        setup, wrench, _ = self._compute(t, model, poses, body_twists)
        return wrench, setup.added.copy()

    def report(self, t, model, poses, body_twists, q, dq):
        """World-axis resultants about the base origin (added-mass reaction excluded)."""
        setup, wrench, tip = self._compute(t, model, poses, body_twists)
        poses = np.asarray(poses, dtype=float)
        R, p = poses[:, :3, :3], poses[:, :3, 3] - poses[0, :3, 3]
        f = np.einsum("kab,kb->ka", R, wrench[:, :3])
        m = np.einsum("kab,kb->ka", R, wrench[:, 3:]) + np.cross(p, f)
        last = setup.body[-1]
        tip_point = p[last] + R[last, :, 0] * setup.offset[-1]
        tip_force = R[last] @ tip[:3]
        tip_moment = R[last] @ tip[3:6] + np.cross(tip_point, tip_force)
        return {"hydro_force": f.sum(axis=0), "hydro_moment": m.sum(axis=0),
                "wake_force": tip_force, "wake_moment": tip_moment, "wake_power": tip[6:7]}
