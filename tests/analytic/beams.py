"""Shared helpers of the beam tests: model builders, an independent Kirchhoff-rod BVP solver and
convergence-order fits.

The reference solver integrates the static Kirchhoff rod equations written from scratch (it does
not use softloco): inextensible, unshearable centre line ``r(s)`` with frames ``R(s)``,

    dr/ds = R e1,   dR/ds = R hat(kappa),   kappa = kappa_rest + K^-1 R^T m,
    dn/ds = -q,     dm/ds = -(dr/ds) x n,

with ``n`` and ``m`` the internal force and moment (world axes) that the distal part exerts on the
proximal part, ``q`` a distributed dead force per length, ``K = diag(GJ, EI_n, EI_a)`` the
twist/bending stiffnesses (the section axes (s, n, a) as in softloco), a clamp ``r(0) = 0``,
``R(0) = R0`` and a loaded free end ``n(l) = F``, ``m(l) = M``.
"""

import numpy as np
import scipy.integrate

import softloco
from softloco.bodies import GeometricallyExact


def cantilever(beam, segments, gravity=(0.0, 0.0, 0.0), placement=None):
    """A beam clamped at its root to a (clamped) base body."""
    builder = softloco.ModelBuilder(gravity=gravity)
    builder.add_base("clamp", softloco.RigidInertia(1.0, rotational_inertia=np.eye(3)))
    builder.add_beam("rod", beam, parent="clamp", placement=placement,
                     discretization=GeometricallyExact(segments=segments))
    return builder.build()


def free_beam(beam, segments, gravity=(0.0, 0.0, 0.0)):
    """A free-floating beam: its first segment is the reference body."""
    builder = softloco.ModelBuilder(gravity=gravity)
    builder.add_beam("rod", beam, discretization=GeometricallyExact(segments=segments))
    return builder.build()


def convergence_order(sizes, errors):
    """Least-squares slope of log|error| against log(1/N): the observed order of convergence."""
    sizes, errors = np.asarray(sizes, dtype=float), np.abs(np.asarray(errors, dtype=float))
    return float(np.polyfit(np.log(1.0 / sizes), np.log(errors), 1)[0])


def _hat_many(w):
    """Skew matrices (k, 3, 3) of vectors w (k, 3)."""
    out = np.zeros((w.shape[0], 3, 3))
    out[:, 0, 1], out[:, 0, 2], out[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    return out


def kirchhoff_rod(length, stiffness, tip_force=(0, 0, 0), tip_moment=(0, 0, 0),
                  distributed_force=(0, 0, 0), rest_curvature=(0, 0, 0), root_rotation=None,
                  steps=1, nodes=51, tol=1e-8, initial=None):
    """Equilibrium of a clamped-free Kirchhoff rod by scipy's collocation BVP solver.

    ``stiffness`` = (GJ, EI_n, EI_a); loads are dead loads in world axes; ``rest_curvature`` is
    (K1, K2, K3) in the section axes. The loads are ramped in ``steps`` continuation steps, each
    solution seeding the next. Returns the solution object of the last step: ``sol.sol(s)`` rows
    0-2 position, 3-11 the frame R (row-major), 12-14 n, 15-17 m.
    """
    K = np.asarray(stiffness, dtype=float)
    kappa0 = np.asarray(rest_curvature, dtype=float)
    R0 = np.eye(3) if root_rotation is None else np.asarray(root_rotation, dtype=float)
    F, M, q = (np.asarray(v, dtype=float) for v in (tip_force, tip_moment, distributed_force))

    def rhs_factory(factor):
        def rhs(s, y):
            R = y[3:12].T.reshape(-1, 3, 3)
            n, m = y[12:15].T, y[15:18].T
            kappa = kappa0 + np.einsum("kji,kj->ki", R, m) / K
            t = R[:, :, 0]
            out = np.empty_like(y)
            out[0:3] = t.T
            out[3:12] = np.einsum("kij,kjl->kil", R, _hat_many(kappa)).reshape(-1, 9).T
            out[12:15] = -factor * q[:, None]
            out[15:18] = -np.cross(t, n).T
            return out
        return rhs

    def bc_factory(factor):
        def bc(ya, yb):
            return np.concatenate((ya[0:3], ya[3:12] - R0.ravel(), yb[12:15] - factor * F,
                                   yb[15:18] - factor * M))
        return bc

    s = np.linspace(0.0, length, nodes)
    if initial is None:
        # the unloaded rest shape, integrated as an initial value problem
        rest = scipy.integrate.solve_ivp(
            rhs_factory(0.0), (0.0, length),
            np.concatenate((np.zeros(3), R0.ravel(), np.zeros(6))), t_eval=s, rtol=1e-12,
            atol=1e-12, vectorized=True)
        y = rest.y
    else:
        y = initial.sol(s)
    sol = None
    for step in range(1, steps + 1):
        factor = step / steps
        sol = scipy.integrate.solve_bvp(rhs_factory(factor), bc_factory(factor), s, y, tol=tol,
                                        max_nodes=100000)
        if not sol.success:
            raise RuntimeError(f"reference BVP failed at load factor {factor}: {sol.message}")
        s, y = sol.x, sol.y
    return sol
