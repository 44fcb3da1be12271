"""The compact rigid inertia product (mass, centre of mass, 3x3 rotational inertia about it)
of the recursive Newton-Euler path, against its definition on a cloud of point masses: the
momentum ``[sum m_i u_i; sum r_i x m_i u_i]`` of points at r_i moving with the twist [v; w]
(u_i = v + w x r_i), about the origin."""

import numpy as np

from softloco.spatial.action import rigid_inertia_times_into


def test_compact_product_is_the_momentum_of_point_masses():
    rng = np.random.default_rng(5)
    for _ in range(20):
        masses = rng.uniform(0.1, 2.0, size=7)
        points = rng.normal(scale=0.5, size=(7, 3)) + rng.normal(size=3)
        mass = masses.sum()
        com = masses @ points / mass
        arms = points - com
        J = sum(m * (a @ a * np.eye(3) - np.outer(a, a)) for m, a in zip(masses, arms, strict=True))
        x = rng.normal(size=6)
        velocities = x[:3] + np.cross(x[3:], points)
        linear = masses @ velocities
        angular = sum(m * np.cross(r, u) for m, r, u in zip(masses, points, velocities, strict=True))
        out = np.empty(6)
        rigid_inertia_times_into(mass, com, J, x, out)
        scale = np.abs(np.concatenate([linear, angular])).max()
        np.testing.assert_allclose(out, np.concatenate([linear, angular]), rtol=0,
                                   atol=1e-14 * scale)
