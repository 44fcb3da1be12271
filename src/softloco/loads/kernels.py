"""The loads' compiled per-point functions: each writes the wrench density (6,) of one load at
one material point, in the point frame about the point, from the point's rotation R (3, 3)
(point to world), its twist (6,) (point frame), the flow there (world axes) and the load's
per-point coefficients. The physics of each is written up in its load's module:
:mod:`softloco.loads.hydrodynamics` (eqs. 43-48), :mod:`softloco.loads.drag`,
:mod:`softloco.loads.aerodynamics` (eqs. 40-42).
"""

import math

import numba

from softloco.spatial.action import coad_wrench_into, matvec6_into

PAPER, DICKINSON = 0, 1
_DEGREE = math.pi / 180.0


#: rows of the (WORK_ROWS, 3) work array of :func:`aerodynamic_density` (no allocation inside)
WORK_ROWS = 3


@numba.njit(cache=True, inline="always")
def _to_section(pose, i, x, y, z):
    """R^T (x, y, z) for the rotation of ``pose[i]``, as three numbers."""
    return (pose[i, 0, 0] * x + pose[i, 1, 0] * y + pose[i, 2, 0] * z,
            pose[i, 0, 1] * x + pose[i, 1, 1] * y + pose[i, 2, 1] * z,
            pose[i, 0, 2] * x + pose[i, 1, 2] * y + pose[i, 2, 2] * z)


@numba.njit(cache=True, inline="always")
def _times(matrix, i, x, y, z):
    """matrix[i][:3, :3] (x, y, z) as three numbers: a point's rotation R (of ``pose[i]``, to
    world axes) or its flow gradient G (``gradient[i]``) applied to a vector."""
    return (matrix[i, 0, 0] * x + matrix[i, 0, 1] * y + matrix[i, 0, 2] * z,
            matrix[i, 1, 0] * x + matrix[i, 1, 1] * y + matrix[i, 1, 2] * z,
            matrix[i, 2, 0] * x + matrix[i, 2, 1] * y + matrix[i, 2, 2] * z)


@numba.njit(cache=True, inline="always")
def hydrodynamic_density(i, row, pose, twist, coef, velocity, gradient, rate, gravity, out):
    """Elongated-body density (eqs. 43, 47, 48) at section i, its frame about its centre,
    without its added-inertia part (see :mod:`softloco.loads.hydrodynamics`). ``pose``
    (np, 4, 4) section to world and ``twist`` (np, 6) (section frames) of every point; ``coef``
    rows (m_f2, m_f3, I_f1, m_b, m~_a, m~_n), this section's at ``row``; flow ``velocity``
    (np, 3), ``gradient`` (np, 3, 3), ``rate`` (np, 3) world; ``gravity`` (3,) world (zero
    without buoyancy). Whole arrays and indices, and numbers inside: a per-point view of an
    array costs a reference count in the loop."""
    V1, V2, V3 = twist[i, 0], twist[i, 1], twist[i, 2]
    w1, w2, w3 = twist[i, 3], twist[i, 4], twist[i, 5]
    u0, u1, u2 = velocity[i, 0], velocity[i, 1], velocity[i, 2]
    Vf0, Vf1, Vf2 = _to_section(pose, i, u0, u1, u2)
    at0, at1, at2 = _to_section(pose, i, rate[i, 0], rate[i, 1], rate[i, 2])
    m2, m3, I1, mb = coef[row, 0], coef[row, 1], coef[row, 2], coef[row, 3]
    Vr1, Vr2, Vr3 = V1 - Vf0, V2 - Vf1, V3 - Vf2
    P2, P3 = m2 * Vr2, m3 * Vr3
    Pi1 = I1 * w1
    # the fluid acceleration minus gravity, G R V and G R P, back in the section axes
    Gv0, Gv1, Gv2 = _times(gradient, i, u0, u1, u2)
    gl0, gl1, gl2 = _to_section(pose, i, Gv0 + rate[i, 0] - gravity[0],
                                Gv1 + rate[i, 1] - gravity[1], Gv2 + rate[i, 2] - gravity[2])
    x0, x1, x2 = _times(pose, i, V1, V2, V3)
    x0, x1, x2 = _times(gradient, i, x0, x1, x2)
    GlV0, GlV1, GlV2 = _to_section(pose, i, x0, x1, x2)
    x0, x1, x2 = _times(pose, i, 0.0, P2, P3)
    x0, x1, x2 = _times(gradient, i, x0, x1, x2)
    GlP0, GlP1, GlP2 = _to_section(pose, i, x0, x1, x2)
    # q = Omega x V_f - R^T d_t v_f - G_l V   (d V_r / dt = V_dot + q)
    q2 = w3 * Vf0 - w1 * Vf2 - at1 - GlV1
    q3 = w1 * Vf1 - w2 * Vf0 - at2 - GlV2
    # f = -m_f q - Omega x P + m_b (gamma_l - g_l) - G_l P,  P = (0, P2, P3)
    out[0] = -(w2 * P3 - w3 * P2) + mb * gl0 - GlP0
    out[1] = -m2 * q2 + w1 * P3 + mb * gl1 - GlP1
    out[2] = -m3 * q3 - w1 * P2 + mb * gl2 - GlP2
    # m = -V_r x P - Omega x (Pi1, 0, 0) + couples (eq. 48, derived)
    out[3] = -(Vr2 * P3 - Vr3 * P2)
    out[4] = Vr1 * P3 - w3 * Pi1 + coef[row, 5] * q3
    out[5] = -Vr1 * P2 + w2 * Pi1 - coef[row, 4] * q2


@numba.njit(cache=True, inline="always")
def _relative_velocity(i, pose, twist, velocity):
    """V - R^T v_f at point i, three numbers: its velocity relative to the fluid, its axes."""
    Vf0, Vf1, Vf2 = _to_section(pose, i, velocity[i, 0], velocity[i, 1], velocity[i, 2])
    return twist[i, 0] - Vf0, twist[i, 1] - Vf1, twist[i, 2] - Vf2


@numba.njit(cache=True, inline="always")
def wake_wrench(i, row, pose, twist, coef, velocity, out):
    """Tip wrench of eq. 44 (sign of docs/physics.md#a8-sign-of-the-tail-wrench-eq-44) at the
    end section i, its frame about its centre: ``F = (M eta_r)(e1^T eta_r) - (1/2)(eta_r^T M
    eta_r) e1`` (arguments as :func:`hydrodynamic_density`)."""
    Vr0, Vr1, Vr2 = _relative_velocity(i, pose, twist, velocity)
    w1 = twist[i, 3]
    P2, P3, Pi1 = coef[row, 0] * Vr1, coef[row, 1] * Vr2, coef[row, 2] * w1
    out[0] = -0.5 * (Vr1 * P2 + Vr2 * P3 + w1 * Pi1)
    out[1] = P2 * Vr0
    out[2] = P3 * Vr0
    out[3] = Pi1 * Vr0
    out[4] = 0.0
    out[5] = 0.0


@numba.njit(cache=True, inline="always")
def drag_density(i, row, pose, twist, coef, velocity, out):
    """Resistive drag density (:mod:`softloco.loads.drag`) at section i, its frame: force
    ``-coef[a] |V_r,a| V_r,a`` per axis, no couple (arguments as
    :func:`hydrodynamic_density`)."""
    Vr0, Vr1, Vr2 = _relative_velocity(i, pose, twist, velocity)
    out[0] = -coef[row, 0] * abs(Vr0) * Vr0
    out[1] = -coef[row, 1] * abs(Vr1) * Vr1
    out[2] = -coef[row, 2] * abs(Vr2) * Vr2
    out[3] = out[4] = out[5] = 0.0


@numba.njit(cache=True, inline="always")
def wrench_density(i, row, pose, coef, world, out):
    """A given wrench density ``coef[row, :6]`` in the frame of point i: as is (a follower
    load), or rotated from world axes (``world``: a dead load), ``R^T f``, ``R^T m``."""
    if world:
        out[0], out[1], out[2] = _to_section(pose, i, coef[row, 0], coef[row, 1], coef[row, 2])
        out[3], out[4], out[5] = _to_section(pose, i, coef[row, 3], coef[row, 4], coef[row, 5])
    else:
        for a in range(6):
            out[a] = coef[row, a]


@numba.njit(cache=True)
def coefficients(beta, kind):
    """C_L, C_D at the folded angle of attack beta (rad, in [0, pi/2])."""
    if kind == PAPER:
        return 1.8 * math.sin(2.0 * beta), 1.92 - 1.55 * math.cos(2.0 * beta)
    b = beta / _DEGREE
    return (0.225 + 1.58 * math.sin((2.13 * b - 7.20) * _DEGREE),
            1.92 - 1.55 * math.cos((2.04 * b - 9.82) * _DEGREE))


@numba.njit(cache=True, inline="always")
def blade(c, d, n, V, W, wind, rho, kind, c_rot, out):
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
    CL, CD = coefficients(beta, kind)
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


@numba.njit(cache=True, inline="always")
def aerodynamic_density(i, row, pose, twist, coef, scalars, velocity, added, work, vectors, out,
                        info):
    """Blade-element density (eqs. 40-42) at wing section i, its frame about the section
    origin (the leading edge): the circulatory force of :func:`blade` and, when
    ``scalars[3]`` is set, the velocity part of the added-mass force
    ``ad*(eta_r) (M eta_r) - M (W x R^T w, 0)`` with ``eta_r = eta - (R^T w, 0)``.
    ``coef[row, 0]`` the chord (m); ``scalars`` = (rho, coefficients code, C_rot, added mass,
    d_n, d_a, n_n, n_a): air density, the chord direction d and plate normal n (section axes,
    no e1 component); ``velocity`` (np, 3) the wind, world; ``added`` (rows, 6, 6) the added
    inertia densities (this section's at ``row``); ``pose``, ``twist`` as
    :func:`hydrodynamic_density`; ``work`` (WORK_ROWS, 3) and ``vectors`` (3, 6) scratch.
    ``info`` (np, 4) gets at row i (angle of attack (rad), lift, drag per unit span (N/m))."""
    d, n, wind_s = work[0], work[1], work[2]
    relative, momentum, load = vectors[0], vectors[1], vectors[2]
    d[0], d[1], d[2] = 0.0, scalars[4], scalars[5]
    n[0], n[1], n[2] = 0.0, scalars[6], scalars[7]
    wind_s[0], wind_s[1], wind_s[2] = _to_section(pose, i, velocity[i, 0], velocity[i, 1],
                                                  velocity[i, 2])
    for a in range(6):
        relative[a] = twist[i, a]
    beta, lift, drag = blade(coef[row, 0], d, n, relative[:3], relative[3:], wind_s, scalars[0],
                             int(scalars[1]), scalars[2], out)
    info[i, 0], info[i, 1], info[i, 2] = beta, lift, drag
    if scalars[3] == 0.0:
        return
    for a in range(3):                       # eta_r = eta - (R^T w, 0)
        relative[a] -= wind_s[a]
    matvec6_into(added[row], relative, momentum)           # [P; L] = M eta_r
    coad_wrench_into(relative, momentum, load)             # ad*(eta_r) [P; L]
    W0, W1, W2 = relative[3], relative[4], relative[5]
    spin0 = W1 * wind_s[2] - W2 * wind_s[1]                 # W x R^T w
    spin1 = W2 * wind_s[0] - W0 * wind_s[2]
    spin2 = W0 * wind_s[1] - W1 * wind_s[0]
    for a in range(6):
        out[a] += load[a] - (added[row, a, 0] * spin0 + added[row, a, 1] * spin1
                             + added[row, a, 2] * spin2)


@numba.njit(cache=True, inline="always")
def _contact_offset(pose, i, coef, row, N0, N1, N2, radius):
    """The lowest point of section i towards the plane of unit normal N (world): its offset x
    (world, from the section's centre) and its distance h to the centre along -N. The section
    is an ellipse of half-axes ``coef[row, 0]`` along n and ``coef[row, 1]`` along a (its
    support ``sqrt(a^2 (N.n)^2 + b^2 (N.a)^2)``), swept by a sphere of ``radius``."""
    a, b = coef[row, 0], coef[row, 1]
    mn = N0 * pose[i, 0, 1] + N1 * pose[i, 1, 1] + N2 * pose[i, 2, 1]
    ma = N0 * pose[i, 0, 2] + N1 * pose[i, 1, 2] + N2 * pose[i, 2, 2]
    support = math.sqrt(a * a * mn * mn + b * b * ma * ma)
    cn = a * a * mn / support if support > 0.0 else 0.0
    ca = b * b * ma / support if support > 0.0 else 0.0
    x0 = -radius * N0 - cn * pose[i, 0, 1] - ca * pose[i, 0, 2]
    x1 = -radius * N1 - cn * pose[i, 1, 1] - ca * pose[i, 1, 2]
    x2 = -radius * N2 - cn * pose[i, 2, 1] - ca * pose[i, 2, 2]
    return x0, x1, x2, support + radius


@numba.njit(cache=True, inline="always")
def _coefficient(kinetic, static, blend):
    """The friction coefficient at the Stribeck blend ``exp(-(|u| / v_s)^2)``: from the
    static one at rest (when it exceeds the kinetic one) to the kinetic one in sliding."""
    return kinetic + (max(static, kinetic) - kinetic) * blend


@numba.njit(cache=True, inline="always")
def contact_density(i, row, pose, twist, coef, scalars, out, info):
    """Ground-contact density (:mod:`softloco.loads.contact`) at point i, its frame about its
    centre: a penalty normal force ``max(0, k delta - c v_n)`` on the penetration ``delta`` of
    the section's lowest point below the plane, and regularized anisotropic Coulomb friction
    at that point. ``scalars`` = (N (3, unit, world), N . origin (m), k, c, v_eps, v_s, sphere
    radius); ``coef[row]`` = (half-axes a, b (m), kinetic forward, backward, lateral, static
    forward, backward, lateral coefficients). ``info[i]`` gets (delta (m), normal force density,
    axial and lateral slip velocities (m/s))."""
    N0, N1, N2 = scalars[0], scalars[1], scalars[2]
    x0, x1, x2, reach = _contact_offset(pose, i, coef, row, N0, N1, N2, scalars[8])
    delta = reach + scalars[3] - (N0 * pose[i, 0, 3] + N1 * pose[i, 1, 3] + N2 * pose[i, 2, 3])
    for a in range(6):
        out[a] = 0.0
    info[i, 0], info[i, 1], info[i, 2], info[i, 3] = delta, 0.0, 0.0, 0.0
    if delta <= 0.0:
        return
    # velocity of the contact point, world: R V + (R W) x x
    v0, v1, v2 = _times(pose, i, twist[i, 0], twist[i, 1], twist[i, 2])
    w0, w1, w2 = _times(pose, i, twist[i, 3], twist[i, 4], twist[i, 5])
    v0 += w1 * x2 - w2 * x1
    v1 += w2 * x0 - w0 * x2
    v2 += w0 * x1 - w1 * x0
    vn = N0 * v0 + N1 * v1 + N2 * v2
    normal = scalars[4] * delta - scalars[5] * vn
    if normal <= 0.0:                      # separating faster than the spring pushes: no force
        return
    # axial direction: the section's s axis projected on the plane; lateral = N x axial
    s0, s1, s2 = pose[i, 0, 0], pose[i, 1, 0], pose[i, 2, 0]
    sn = N0 * s0 + N1 * s1 + N2 * s2
    t0, t1, t2 = s0 - sn * N0, s1 - sn * N1, s2 - sn * N2
    norm = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    if norm < 1e-12:                       # s along the normal: take the n axis
        s0, s1, s2 = pose[i, 0, 1], pose[i, 1, 1], pose[i, 2, 1]
        sn = N0 * s0 + N1 * s1 + N2 * s2
        t0, t1, t2 = s0 - sn * N0, s1 - sn * N1, s2 - sn * N2
        norm = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    t0, t1, t2 = t0 / norm, t1 / norm, t2 / norm
    l0, l1, l2 = N1 * t2 - N2 * t1, N2 * t0 - N0 * t2, N0 * t1 - N1 * t0
    ut = v0 * t0 + v1 * t1 + v2 * t2
    ul = v0 * l0 + v1 * l1 + v2 * l2
    speed2 = ut * ut + ul * ul
    blend = math.exp(-speed2 / (scalars[7] * scalars[7])) if scalars[7] > 0.0 else 0.0
    forward = ut > 0.0
    mt = _coefficient(coef[row, 2] if forward else coef[row, 3],
                      coef[row, 5] if forward else coef[row, 6], blend)
    ml = _coefficient(coef[row, 4], coef[row, 7], blend)
    scale = normal / math.sqrt(speed2 + scalars[6] * scalars[6])
    ft, fl = -scale * mt * ut, -scale * ml * ul
    f0 = normal * N0 + ft * t0 + fl * l0
    f1 = normal * N1 + ft * t1 + fl * l1
    f2 = normal * N2 + ft * t2 + fl * l2
    out[0], out[1], out[2] = _to_section(pose, i, f0, f1, f2)
    out[3], out[4], out[5] = _to_section(pose, i, x1 * f2 - x2 * f1, x2 * f0 - x0 * f2,
                                         x0 * f1 - x1 * f0)
    info[i, 1], info[i, 2], info[i, 3] = normal, ut, ul
