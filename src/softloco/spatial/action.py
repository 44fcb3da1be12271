"""Actions of SE(3) and se(3) on twists, wrenches and inertias, written into output arrays.

These are the hot-path forms of ``Ad(g) @ x``, ``ad(x) @ y``, ``coad(x) @ f`` and of moving a
6x6 inertia between frames, used by the recursive algorithms; each equals the product with the
corresponding matrix of :mod:`softloco.spatial.lie`. They use scalar loops (no BLAS call, no
allocation) because on 3- and 6-vectors the call overhead of a BLAS routine dominates.
Twists are ``[v; w]`` and wrenches ``[f; m]``; ``g`` is a (4, 4) pose (body to reference frame).
Outputs must not alias inputs.
"""

import numba


@numba.njit(cache=True, inline="always")
def compose_into(a, b, out):
    """out = a @ b for (4, 4) rigid transformations.

    This helper and the small ones below read their inputs into locals before writing ``out``:
    the compiler cannot tell that ``out`` is not one of the inputs, and reloads after every
    store whatever it reads afterwards (the kinematics pass 4.0 -> 3.7 us at 50 bodies)."""
    b00, b01, b02, b03 = b[0, 0], b[0, 1], b[0, 2], b[0, 3]
    b10, b11, b12, b13 = b[1, 0], b[1, 1], b[1, 2], b[1, 3]
    b20, b21, b22, b23 = b[2, 0], b[2, 1], b[2, 2], b[2, 3]
    for r in range(3):
        a0, a1, a2, a3 = a[r, 0], a[r, 1], a[r, 2], a[r, 3]
        out[r, 0] = a0 * b00 + a1 * b10 + a2 * b20
        out[r, 1] = a0 * b01 + a1 * b11 + a2 * b21
        out[r, 2] = a0 * b02 + a1 * b12 + a2 * b22
        out[r, 3] = a0 * b03 + a1 * b13 + a2 * b23 + a3
    out[3, 0] = out[3, 1] = out[3, 2] = 0.0
    out[3, 3] = 1.0


@numba.njit(cache=True, inline="always")
def matvec6_into(M, x, out):
    """out = M @ x for a (6, 6) matrix."""
    x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
    for r in range(6):
        out[r] = (M[r, 0] * x0 + M[r, 1] * x1 + M[r, 2] * x2
                  + M[r, 3] * x3 + M[r, 4] * x4 + M[r, 5] * x5)


@numba.njit(cache=True, inline="always")
def Ad_twist_into(g, x, out):
    """out = Ad(g) @ x for a twist x (6,): (R v + p x R w, R w)."""
    for r in range(3):
        out[3 + r] = g[r, 0] * x[3] + g[r, 1] * x[4] + g[r, 2] * x[5]
        out[r] = g[r, 0] * x[0] + g[r, 1] * x[1] + g[r, 2] * x[2]
    out[0] += g[1, 3] * out[5] - g[2, 3] * out[4]
    out[1] += g[2, 3] * out[3] - g[0, 3] * out[5]
    out[2] += g[0, 3] * out[4] - g[1, 3] * out[3]


@numba.njit(cache=True, inline="always")
def Ad_inv_twist_into(g, x, out):
    """out = Ad(g)^-1 @ x for a twist x (6,): (R^T (v - p x w), R^T w)."""
    v0 = x[0] - (g[1, 3] * x[5] - g[2, 3] * x[4])
    v1 = x[1] - (g[2, 3] * x[3] - g[0, 3] * x[5])
    v2 = x[2] - (g[0, 3] * x[4] - g[1, 3] * x[3])
    for r in range(3):
        out[r] = g[0, r] * v0 + g[1, r] * v1 + g[2, r] * v2
        out[3 + r] = g[0, r] * x[3] + g[1, r] * x[4] + g[2, r] * x[5]


@numba.njit(cache=True, inline="always")
def Ad_transpose_wrench_into(g, f, out):
    """out = Ad(g)^T @ f: a wrench (6,) about the reference origin, into the frame of g."""
    m0 = f[3] - (g[1, 3] * f[2] - g[2, 3] * f[1])
    m1 = f[4] - (g[2, 3] * f[0] - g[0, 3] * f[2])
    m2 = f[5] - (g[0, 3] * f[1] - g[1, 3] * f[0])
    for r in range(3):
        out[r] = g[0, r] * f[0] + g[1, r] * f[1] + g[2, r] * f[2]
        out[3 + r] = g[0, r] * m0 + g[1, r] * m1 + g[2, r] * m2


@numba.njit(cache=True, inline="always")
def Ad_inv_transpose_wrench_into(g, f, out):
    """out = Ad(g)^-T @ f: a wrench (6,) in the frame of g, into the reference frame."""
    for r in range(3):
        out[r] = g[r, 0] * f[0] + g[r, 1] * f[1] + g[r, 2] * f[2]
        out[3 + r] = g[r, 0] * f[3] + g[r, 1] * f[4] + g[r, 2] * f[5]
    out[3] += g[1, 3] * out[2] - g[2, 3] * out[1]
    out[4] += g[2, 3] * out[0] - g[0, 3] * out[2]
    out[5] += g[0, 3] * out[1] - g[1, 3] * out[0]


@numba.njit(cache=True, inline="always")
def ad_twist_into(x, y, out):
    """out = ad(x) @ y for twists (6,): (w_x x v_y + v_x x w_y, w_x x w_y)."""
    x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
    y0, y1, y2, y3, y4, y5 = y[0], y[1], y[2], y[3], y[4], y[5]
    out[0] = x4 * y2 - x5 * y1 + x1 * y5 - x2 * y4
    out[1] = x5 * y0 - x3 * y2 + x2 * y3 - x0 * y5
    out[2] = x3 * y1 - x4 * y0 + x0 * y4 - x1 * y3
    out[3] = x4 * y5 - x5 * y4
    out[4] = x5 * y3 - x3 * y5
    out[5] = x3 * y4 - x4 * y3


@numba.njit(cache=True, inline="always")
def coad_wrench_into(x, f, out):
    """out = ad(x)^T @ f for a twist x and a wrench f (6,): (-w x f, -v x f - w x m)."""
    x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
    f0, f1, f2, f3, f4, f5 = f[0], f[1], f[2], f[3], f[4], f[5]
    out[0] = -(x4 * f2 - x5 * f1)
    out[1] = -(x5 * f0 - x3 * f2)
    out[2] = -(x3 * f1 - x4 * f0)
    out[3] = -(x1 * f2 - x2 * f1) - (x4 * f5 - x5 * f4)
    out[4] = -(x2 * f0 - x0 * f2) - (x5 * f3 - x3 * f5)
    out[5] = -(x0 * f1 - x1 * f0) - (x3 * f4 - x4 * f3)


@numba.njit(cache=True, inline="always")
def rigid_inertia_in_frame_into(g, mass, com, rotational_inertia, out):
    """out (6, 6) = Ad(g)^-T M Ad(g)^-1: the inertia of a rigid body posed at g, about the
    reference origin. M is built from mass (kg), com (3,) m and J_c (3, 3) kg m^2 about the
    centre of mass, both in the body frame. Exactly symmetric: each entry of the rotational
    block is computed once and written on both sides (the articulated-body reduction amplifies
    any skew part, docs/design.md). Every input is read into locals before ``out`` is written
    (:func:`compose_into`): 0.34 -> 0.28 us for the body terms of a 10-body chain."""
    g00, g01, g02, g03 = g[0, 0], g[0, 1], g[0, 2], g[0, 3]
    g10, g11, g12, g13 = g[1, 0], g[1, 1], g[1, 2], g[1, 3]
    g20, g21, g22, g23 = g[2, 0], g[2, 1], g[2, 2], g[2, 3]
    x0, x1, x2 = com[0], com[1], com[2]
    c0 = g00 * x0 + g01 * x1 + g02 * x2 + g03                  # the centre in reference axes
    c1 = g10 * x0 + g11 * x1 + g12 * x2 + g13
    c2 = g20 * x0 + g21 * x1 + g22 * x2 + g23
    cc = c0 * c0 + c1 * c1 + c2 * c2
    J = rotational_inertia
    J00, J01, J02 = J[0, 0], J[0, 1], J[0, 2]
    J10, J11, J12 = J[1, 0], J[1, 1], J[1, 2]
    J20, J21, J22 = J[2, 0], J[2, 1], J[2, 2]
    # the columns k_b of J R^T (J applied to row b of R), computed once: 27 products
    k00, k01, k02 = (J00 * g00 + J01 * g01 + J02 * g02, J10 * g00 + J11 * g01 + J12 * g02,
                     J20 * g00 + J21 * g01 + J22 * g02)
    k10, k11, k12 = (J00 * g10 + J01 * g11 + J02 * g12, J10 * g10 + J11 * g11 + J12 * g12,
                     J20 * g10 + J21 * g11 + J22 * g12)
    k20, k21, k22 = (J00 * g20 + J01 * g21 + J02 * g22, J10 * g20 + J11 * g21 + J12 * g22,
                     J20 * g20 + J21 * g21 + J22 * g22)
    # (R J R^T)_ab + m (|c|^2 delta_ab - c_a c_b), one triangle, mirrored
    out[3, 3] = g00 * k00 + g01 * k01 + g02 * k02 - mass * c0 * c0 + mass * cc
    out[3, 4] = out[4, 3] = g00 * k10 + g01 * k11 + g02 * k12 - mass * c0 * c1
    out[3, 5] = out[5, 3] = g00 * k20 + g01 * k21 + g02 * k22 - mass * c0 * c2
    out[4, 4] = g10 * k10 + g11 * k11 + g12 * k12 - mass * c1 * c1 + mass * cc
    out[4, 5] = out[5, 4] = g10 * k20 + g11 * k21 + g12 * k22 - mass * c1 * c2
    out[5, 5] = g20 * k20 + g21 * k21 + g22 * k22 - mass * c2 * c2 + mass * cc
    out[0, 0] = out[1, 1] = out[2, 2] = mass
    out[0, 1] = out[1, 0] = out[0, 2] = out[2, 0] = out[1, 2] = out[2, 1] = 0.0
    m0, m1, m2 = mass * c0, mass * c1, mass * c2
    # upper-right block -m c^, lower-left block m c^
    out[0, 3], out[0, 4], out[0, 5] = 0.0, m2, -m1
    out[1, 3], out[1, 4], out[1, 5] = -m2, 0.0, m0
    out[2, 3], out[2, 4], out[2, 5] = m1, -m0, 0.0
    out[3, 0], out[4, 0], out[5, 0] = 0.0, m2, -m1
    out[3, 1], out[4, 1], out[5, 1] = -m2, 0.0, m0
    out[3, 2], out[4, 2], out[5, 2] = m1, -m0, 0.0


@numba.njit(cache=True, inline="always")
def rigid_inertia_times_into(mass, com, rotational_inertia, x, out):
    """out = M @ x for the rigid inertia M of mass (kg), centre of mass com (3,) m and J_c
    (3, 3) kg m^2 about it, all in the axes of the twist x (6,) and about its origin, without
    forming M (Pinocchio's compact inertia): linear part ``l = m (v - c x w)``, angular part
    ``J_c w + c x l``; about 24 multiplications against 36 for the (6, 6) product, and none to
    build M."""
    c0, c1, c2 = com[0], com[1], com[2]
    w0, w1, w2 = x[3], x[4], x[5]
    l0 = mass * (x[0] - (c1 * w2 - c2 * w1))
    l1 = mass * (x[1] - (c2 * w0 - c0 * w2))
    l2 = mass * (x[2] - (c0 * w1 - c1 * w0))
    J = rotational_inertia
    out[0], out[1], out[2] = l0, l1, l2
    out[3] = J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2 + (c1 * l2 - c2 * l1)
    out[4] = J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2 + (c2 * l0 - c0 * l2)
    out[5] = J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2 + (c0 * l1 - c1 * l0)


@numba.njit(cache=True, inline="always")
def _rotated_block(R, inertia, r0, c0, a, b):
    """(R S R^T)[a, b] for the 3x3 block S of sym(inertia) at rows r0, columns c0."""
    total = 0.0
    for k in range(3):
        row = 0.0
        for m in range(3):
            row += 0.5 * (inertia[r0 + k, c0 + m] + inertia[c0 + m, r0 + k]) * R[b, m]
        total += R[a, k] * row
    return total


@numba.njit(cache=True, inline="always")
def rotate_inertia_into(g, inertia, out):
    """out (6, 6) = diag(R, R) sym(inertia) diag(R, R)^T, R the rotation of the pose g (its
    translation is not used): an inertia given in the axes of g, in the reference axes, about
    the same point. Exactly symmetric (one triangle of each diagonal block, mirrored)."""
    for a in range(3):
        for b in range(3):
            out[a, 3 + b] = out[3 + b, a] = _rotated_block(g, inertia, 0, 3, a, b)
            if b >= a:
                out[a, b] = out[b, a] = _rotated_block(g, inertia, 0, 0, a, b)
                out[3 + a, 3 + b] = out[3 + b, 3 + a] = _rotated_block(g, inertia, 3, 3, a, b)


@numba.njit(cache=True, inline="always")
def inertia_in_frame_into(g, inertia, out, rotated):
    """out (6, 6) = Ad(g)^-T @ sym(inertia) @ Ad(g)^-1 for an inertia (6, 6) given in the frame
    of g: rotated into the reference axes (:func:`rotate_inertia_into`, into the (6, 6) scratch
    ``rotated``), then moved from the origin of g to the reference origin
    (:func:`shift_inertia_add_into`). Exactly symmetric (inertias are symmetric; rounding would
    leave a skew part that the articulated-body reduction amplifies, docs/design.md)."""
    rotate_inertia_into(g, inertia, rotated)
    out[:, :] = 0.0
    shift_inertia_add_into(rotated, g[:3, 3], out)


@numba.njit(cache=True, inline="always")
def symmetrize(A, n):
    """Replace the leading (n, n) block of A by its symmetric part, in place."""
    for r in range(n):
        for col in range(r + 1, n):
            A[r, col] = A[col, r] = 0.5 * (A[r, col] + A[col, r])


@numba.njit(cache=True, inline="always")
def shift_twist_into(x, d, out):
    """out = the twist x (6,) given at a point P, expressed at the point P + d (same axes):
    (v + w x d, w). ``out`` may be ``x`` (in place)."""
    x3, x4, x5, d0, d1, d2 = x[3], x[4], x[5], d[0], d[1], d[2]
    out[0] = x[0] + x4 * d2 - x5 * d1
    out[1] = x[1] + x5 * d0 - x3 * d2
    out[2] = x[2] + x3 * d1 - x4 * d0
    out[3], out[4], out[5] = x3, x4, x5


@numba.njit(cache=True, inline="always")
def shift_wrench_add_into(f, d, out):
    """out += the wrench f (6,) given about the point P + d, taken about the point P (same
    axes): (f, m + d x f)."""
    f0, f1, f2, f3, f4, f5 = f[0], f[1], f[2], f[3], f[4], f[5]
    d0, d1, d2 = d[0], d[1], d[2]
    out[0] += f0
    out[1] += f1
    out[2] += f2
    out[3] += f3 + d1 * f2 - d2 * f1
    out[4] += f4 + d2 * f0 - d0 * f2
    out[5] += f5 + d0 * f1 - d1 * f0


@numba.njit(cache=True, inline="always")
def _shifted_coupling_row(inertia, d, r):
    """Row r (3-tuple) of E = B - A d^ for inertia = [[A, B], [B^T, C]]."""
    a0, a1, a2 = inertia[r, 0], inertia[r, 1], inertia[r, 2]
    return (inertia[r, 3] - (a1 * d[2] - a2 * d[1]), inertia[r, 4] - (a2 * d[0] - a0 * d[2]),
            inertia[r, 5] - (a0 * d[1] - a1 * d[0]))


@numba.njit(cache=True, inline="always")
def shift_inertia_add_into(inertia, d, out):
    """out (6, 6) += X^T inertia X: a symmetric inertia given about the point P + d, taken about
    the point P (same axes), X = ``[[I, -d^], [0, I]]`` the twist shift of
    :func:`shift_twist_into`. With inertia = [[A, B], [B^T, C]] (3x3 blocks) and
    E = B - A d^, the shifted inertia is ``[[A, E], [E^T, C + d^ E - B^T d^]]``; its lower
    block is computed on one triangle, so a symmetric ``out`` stays exactly symmetric."""
    E = (_shifted_coupling_row(inertia, d, 0), _shifted_coupling_row(inertia, d, 1),
         _shifted_coupling_row(inertia, d, 2))
    for r in range(3):
        for col in range(3):
            out[r, col] += inertia[r, col]
            out[r, 3 + col] += E[r][col]
            out[3 + col, r] += E[r][col]
    for r in range(3):
        # row r of B^T d^ is (B[:, r] x d)^T; column col of d^ E is d x E[:, col]
        b0, b1, b2 = inertia[0, 3 + r], inertia[1, 3 + r], inertia[2, 3 + r]
        Bd = (b1 * d[2] - b2 * d[1], b2 * d[0] - b0 * d[2], b0 * d[1] - b1 * d[0])
        r1, r2 = (r + 1) % 3, (r + 2) % 3
        for col in range(r, 3):
            value = inertia[3 + r, 3 + col] + d[r1] * E[r2][col] - d[r2] * E[r1][col] - Bd[col]
            out[3 + r, 3 + col] += value
            if col != r:
                out[3 + col, 3 + r] += value
