"""The closed-form inverse kinematics of one pose, on floats.

Plain Python on ``math``: ``closed_form_numba`` compiles these same
functions (every call between them a compiled call), and without numba they
run as they are. ``closed_form_arms`` describes what the geometry array
``g`` holds and derives the formulas; here they are only computed.

An arm in canonical form is ``M = Rz(f1) X1 Z2 X2 Z3 X3 Z4 X4 Z5 X5
Rz(f6)``: ``fi = theta_i + q_i``, ``Zi = Rz(fi) Tz(di)``, ``Xi = Tx(ai)
Rx(alpha_i)``, ``M`` the target with the base and tool folded off. A
rotation is a tuple of 9 floats, row by row. Angles are carried as their
cosine and sine, each pair made of a normalised vector of the geometry
(no trigonometric call on the way, where the cost is); ``atan2``
(``closed_form_trig``'s, without libm) gives the joint values at the end,
and the FK check runs on the same pairs (``cos(atan2(s, c))`` is ``c`` to
an ulp).
"""

import math

from .closed_form_frames import TWO_PI, compose, minus, mul, transpose, unit, wrap
from .closed_form_trig import atan2

# g: the geometry array (closed_form_arms.GEOMETRY_FIELDS, in this order)
KIND, SIGMA1, A1, A2, A3, B3, EPS2, KAPPA, LATERAL, D5 = range(10)
SIGMA4, SIGMA5, THETA, COS_ALPHA, SIN_ALPHA, A, D = 10, 11, 12, 18, 24, 30, 36
BASE_INV, TOOL, TOOL_INV = 42, 54, 66
# derived from A2, A3, B3 (a division fewer on each elbow branch):
# 1 / (2 A2 |(A3, B3)|), |(A3, B3)| and (A3, B3) / |(A3, B3)|
ELBOW_SCALE, LENGTH, COS_LINK, SIN_LINK = 78, 79, 80, 81
SIZE = 82
SPHERICAL, UR = 0.0, 1.0
# out_code bits: the configuration and the singularities within SINGULAR
BACK, DOWN, FLIP = 1, 2, 4
SHOULDER_SINGULAR, ELBOW_SINGULAR, WRIST_SINGULAR = 8, 16, 32
SINGULAR = 1e-9      # m (the wrist point from the shoulder's plane), |sin|
FREE = 1e-13         # below this an angle is free: the preferred one is taken
# A sine (or r / LATERAL) from sqrt(1 - c^2) is the root of c's rounding,
# ~1e-8 where the branches meet: below this they are one, at sin 0, which
# moves the arm by ~sin^2 (under 1e-14 m).
STRETCHED = 1e-7
ELBOW_SLACK = 1e-12  # |cos| beyond 1 by this much is rounding, not out of reach
SAME = 1e-9          # rad: two candidates this close are one solution
CHORD_TO_SINE = 1.0 / (2.0 * math.sqrt(2.0))   # |R1 - R2| = 2 sqrt(2) sin(angle / 2)


def link(g, i, c, s):
    """Rotation and translation of ``Z_i X_i`` (joint ``i`` from 0) at
    ``cos fi = c``, ``sin fi = s``."""
    ca, sa = g[COS_ALPHA + i], g[SIN_ALPHA + i]
    a, d = g[A + i], g[D + i]
    return (c, -s * ca, s * sa, s, c * ca, -c * sa, 0.0, sa, ca), a * c, a * s, d


def arm_fk(g, c1, s1, c2, s2, c3, s3):
    """Frame 3 (after X3) in base'': rotation and translation."""
    r, x, y, z = link(g, 0, c1, s1)
    rb, bx, by, bz = link(g, 1, c2, s2)
    r, x, y, z = compose(r, x, y, z, rb, bx, by, bz)
    rb, bx, by, bz = link(g, 2, c3, s3)
    return compose(r, x, y, z, rb, bx, by, bz)


def fk_errors(g, arm, cs, goal):
    """The squared distances (m^2, and of the rotation matrices) of the pose
    of the tool, ``M T``, at frame 3 ``arm`` (``arm_fk``) and the cosines
    and sines ``cs`` of joints 4 to 6 from the target's, ``goal = (R_g, p_g)
    T^-1`` (``solve``'s ``M``).

    ``M``'s rotation runs row by row through the wrist's links, each of
    them ``Rz Rx`` with its translation ``(a c, a s, d)`` (8 products and 2
    for the translation a row, not 12), the last ``Rz(f6)`` alone (``M``
    ends in it: ``canonical_rows`` gives joint 6 no twist, ``a`` or ``d``,
    exact zeros); the tool is not composed: as
    ``R_T`` is a rotation, ``|R_M R_T - R_g| = |R_M - R_g R_T^T|`` and
    ``p - p_g = (p_M - p_goal) + (R_M - R_goal) t_T``.
    """
    r, x, y, z = arm
    rg, gx, gy, gz = goal
    tx, ty, tz = g[TOOL + 9], g[TOOL + 10], g[TOOL + 11]
    chord = 0.0
    distance = 0.0
    for i in range(3):
        x0, x1, x2 = r[3 * i], r[3 * i + 1], r[3 * i + 2]
        p = (x, y, z)[i]
        for j in range(2):
            c, s = cs[2 * j], cs[2 * j + 1]
            ca, sa = g[COS_ALPHA + 3 + j], g[SIN_ALPHA + 3 + j]
            u, v = x0 * c + x1 * s, x1 * c - x0 * s
            p += g[A + 3 + j] * u + g[D + 3 + j] * x2
            x0, x1, x2 = u, v * ca + x2 * sa, x2 * ca - v * sa
        x0, x1 = x0 * cs[4] + x1 * cs[5], x1 * cs[4] - x0 * cs[5]
        e0, e1, e2 = x0 - rg[3 * i], x1 - rg[3 * i + 1], x2 - rg[3 * i + 2]
        chord += e0 * e0 + e1 * e1 + e2 * e2
        e = p - (gx, gy, gz)[i] + e0 * tx + e1 * ty + e2 * tz
        distance += e * e
    return distance, chord


def angle(g, i, c, s):
    """Joint ``i``'s value (from 0) in (-pi, pi] at ``cos fi = c``, ``sin fi = s``."""
    return wrap(atan2(s, c) - g[THETA + i])


def shoulder(g, prefer, px, py, branch):
    """``(ok, cos f1, sin f1, r)`` of a shoulder branch (+1 front, -1 back).

    The wrist point's lateral offset from the arm plane is fixed
    (``LATERAL``): ``rho sin(f1 - atan2(py, px)) = sigma1 LATERAL``; ``r``
    is its distance along DH x1 from joint 1's axis.
    """
    w = g[LATERAL]
    rho2 = px * px + py * py
    r2 = rho2 - w * w
    if r2 < -2.0 * SINGULAR * abs(w):
        return False, 1.0, 0.0, 0.0
    r = branch * math.sqrt(max(r2, 0.0))
    if abs(r) < STRETCHED * abs(w):
        r = 0.0
    if math.sqrt(rho2) < FREE:
        f1 = g[THETA] + prefer[0]
        return True, math.cos(f1), math.sin(f1), r
    c1, s1 = shoulder_at(g, px, py, r)
    return True, c1, s1, r


def shoulder_at(g, px, py, r):
    """``(cos f1, sin f1)`` of the shoulder whose wrist point is at ``r``
    along DH x1 (``shoulder``'s general case, ``(px, py)`` not 0)."""
    c_to, s_to = unit(px, py)
    c_off, s_off = unit(r, -g[SIGMA1] * g[LATERAL])
    return minus(c_to, s_to, c_off, s_off)


def arm_plane(g, c1, s1, px, py, pz):
    """A point in base'' coordinates in frame 1's coordinates: ``(x, y)``
    in the plane of joint 2, the third along its axis."""
    return c1 * px + s1 * py - g[A1], g[SIGMA1] * pz, -g[SIGMA1] * (-s1 * px + c1 * py)


def elbow(g, x, y):
    """``(ok, sin, (cos, sin) of the direction to (x, y), (cos, sin) of the
    offset at branch +1)`` of the elbow putting the arm's point at ``(x,
    y)`` in the plane of joint 2: link ``A2``, then the vector ``(A3, B3)``
    turned by ``gamma``; ``sin`` of the angle between the two links at
    branch +1. ``elbow_branch`` makes a branch of it (both from one set of
    square roots and divisions)."""
    c = elbow_cos(g, x, y)
    if abs(c) > 1.0 + ELBOW_SLACK:
        return False, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0
    c, s = elbow_sine(c)
    if s < STRETCHED:
        s = 0.0
    if x * x + y * y < FREE * FREE:       # the point on joint 2's axis
        c_to, s_to = 1.0, 0.0
    else:
        c_to, s_to = unit(x, y)
    c_off, s_off = elbow_offset(g, c, s)
    return True, c, s, c_to, s_to, c_off, s_off


def elbow_cos(g, x, y):
    """``elbow``'s cosine between its links (beyond +-1: out of reach)."""
    a2, length = g[A2], g[LENGTH]
    return (x * x + y * y - a2 * a2 - length * length) * g[ELBOW_SCALE]


def elbow_sine(c):
    """``elbow_cos``'s ``c`` within +-1, and the sine at branch +1."""
    c = min(1.0, max(-1.0, c))
    return c, math.sqrt(max(0.0, 1.0 - c * c))


def elbow_offset(g, c, s):
    """``(cos, sin)`` of the elbow's offset from the direction to its point."""
    return unit(g[A2] + g[LENGTH] * c, g[LENGTH] * s)


def elbow_branch(g, elbow_at, branch):
    """``(cos f2, sin f2, cos gamma, sin gamma, sin)`` of the elbow branch
    (+1, -1) of ``elbow_at`` (``elbow``'s)."""
    _, c, s, c_to, s_to, c_off, s_off = elbow_at
    c2, s2 = minus(c_to, s_to, c_off, branch * s_off)
    cg, sg = minus(c, branch * s, g[COS_LINK], g[SIN_LINK])
    return c2, s2, cg, sg, branch * s


def wrist(g, rw, branch, prefer4):
    """Cosines and sines of ``f4, f5, f6`` of ``rw = Rz(f4) Rx(alpha4)
    Rz(f5) Rx(alpha5) Rz(f6)``, a wrist branch (+1, -1)."""
    sigma4, sigma5 = g[SIGMA4], g[SIGMA5]
    h = math.sqrt(rw[2] * rw[2] + rw[5] * rw[5])
    c5 = -sigma4 * sigma5 * rw[8]
    if h < FREE:
        c4, s4 = math.cos(prefer4), math.sin(prefer4)
        c5, s5 = (1.0 if c5 >= 0.0 else -1.0), 0.0
    else:
        c4, s4, c5, s5 = wrist_tilt(g, rw, branch, h, c5)
    c6, s6 = wrist_last(g, rw, c4, s4, c5, s5)
    return c4, s4, c5, s5, c6, s6


def wrist_tilt(g, rw, branch, h, c5):
    """``wrist``'s ``f4`` and ``f5`` of its branch, ``h`` (``|rw[2], rw[5]|``) not 0."""
    k = g[SIGMA5] * branch / h
    c5, s5 = unit(c5, branch * h)
    return k * rw[2], k * rw[5], c5, s5


def wrist_last(g, rw, c4, s4, c5, s5):
    """``wrist``'s ``f6`` from ``f4`` and ``f5``."""
    # rw e_x against q e_x and q e_y, q = Rz(f4) Rx(alpha4) Rz(f5) Rx(alpha5):
    # Rz(f6) = q^T rw; q e_x = Rz(f4) Rx(alpha4) (c5, s5, 0), q e_y the same
    # of Rz(f5) (0, cos alpha5, sin alpha5) (the two columns alone)
    ca4, sa4 = g[COS_ALPHA + 3], g[SIN_ALPHA + 3]
    ca5, sa5 = g[COS_ALPHA + 4], g[SIN_ALPHA + 4]
    xb, xc = ca4 * s5, sa4 * s5
    ya, yb, yc = -s5 * ca5, c5 * ca5, sa5
    yb, yc = ca4 * yb - sa4 * yc, sa4 * yb + ca4 * yc
    return unit((c4 * c5 - s4 * xb) * rw[0] + (s4 * c5 + c4 * xb) * rw[3] + xc * rw[6],
                (c4 * ya - s4 * yb) * rw[0] + (s4 * ya + c4 * yb) * rw[3] + yc * rw[6])


def differ(out_q, k, q, first):
    """Whether row ``k`` and ``q`` differ in one of joints ``first`` to
    ``first + 2`` (both in (-pi, pi]: the same angle when 0 or 2 pi apart)."""
    differs = False
    for i in range(first, first + 3):
        d = abs(out_q[k, i] - q[i])
        differs |= (SAME < d) & (d < TWO_PI - SAME)
    return differs


def keep(g, q, s5, r, plane_turn, sin_elbow, errors, out_q, out_code, out_error, count,
         search):
    """Write the solution ``q`` and its squared FK ``errors``
    (``fk_errors``) into row ``count`` unless (if ``search``) an earlier row
    is the same; the new count. ``s5`` (``sin f5``), ``r`` (``shoulder``) and
    ``plane_turn`` (``sigma1 a2 (x sin f2 - y cos f2)``, the wrist point at
    ``(x, y)`` in the plane of joint 2) label it. (Without ``search`` where
    no two candidates can be within ``SAME``: ``closed_form_lanes``'s flags
    off, another side's joint 1 and another elbow's joints 2 and 3 are then
    ``STRETCHED``-sized angles apart at least, a flipped wrist's joint 4
    pi; the search is half of the labelling's time.)"""
    for k in range(count if search else 0):
        # without a branch a joint: where the first difference is found is
        # not predictable, whether the arm's joints are the same is (a
        # pattern of the branches: the wrist's flip keeps them)
        if not differ(out_q, k, q, 0):
            if not differ(out_q, k, q, 3):
                return count
    # squared: ``solve`` takes their roots after the last (independent work,
    # not on the way to the next solution)
    out_error[count, 0], out_error[count, 1] = errors
    side = 1.0 if r >= 0.0 else -1.0
    code = 0
    if side < 0.0:
        code |= BACK
    if side * plane_turn < 0.0:
        code |= DOWN
    if -g[SIGMA4] * g[SIGMA5] * s5 < 0.0:
        code |= FLIP
    if abs(r) < SINGULAR:
        code |= SHOULDER_SINGULAR
    if abs(sin_elbow) < SINGULAR:
        code |= ELBOW_SINGULAR
    if abs(s5) < SINGULAR:
        code |= WRIST_SINGULAR
    for i in range(6):
        out_q[count, i] = q[i]
    out_code[count] = code
    return count + 1


def spherical(g, prefer, c1, s1, r, goal, out_q, out_code, out_error, count):
    """The solutions with joint 1 at ``(c1, s1)`` of an arm whose wrist
    centre is ``M``'s origin (``goal``: rotation, translation): joints 2 and
    3 place it, 4 to 6 turn the rest. The flipped wrist is ``(f4 + pi,
    -f5, f6 + pi)`` of the other."""
    rm, mx, my, mz = goal
    x, y, _ = arm_plane(g, c1, s1, mx, my, mz)
    q1 = angle(g, 0, c1, s1)
    elbow_at = elbow(g, x, y)
    if not elbow_at[0]:
        return count
    # (``closed_form_lanes``' flags: the shoulder's branches or the elbow's
    # near one, the point on joint 1's or joint 2's axis)
    apart = (mx * mx + my * my >= 4.0 * FREE * FREE) & \
        (abs(r) > STRETCHED * abs(g[LATERAL])) & (elbow_at[2] != 0.0) & \
        (x * x + y * y >= FREE * FREE)
    for up in (1.0, -1.0):
        c2, s2, cg, sg, sin_elbow = elbow_branch(g, elbow_at, up)
        c3, s3 = cg, g[EPS2] * sg
        arm = arm_fk(g, c1, s1, c2, s2, c3, s3)
        rw = mul(transpose(arm[0]), rm)
        c4, s4, c5, s5, c6, s6 = wrist(g, rw, 1.0, g[THETA + 3] + prefer[3])
        q = (q1, angle(g, 1, c2, s2), angle(g, 2, c3, s3), angle(g, 3, c4, s4),
             angle(g, 4, c5, s5), angle(g, 5, c6, s6))
        turn = g[SIGMA1] * g[A2] * (x * s2 - y * c2)
        # the FK check outside ``keep``, a call of fewer arguments that
        # LLVM inlines (numba passes each float of a tuple and each field of
        # an array as an argument of its own)
        count = keep(g, q, s5, r, turn, sin_elbow,
                     fk_errors(g, arm, (c4, s4, c5, s5, c6, s6), goal),
                     out_q, out_code, out_error, count, not (apart & (s5 != 0.0)))
        if s5 != 0.0:
            count = keep(g, flip(g, q), -s5, r, turn, sin_elbow,
                         fk_errors(g, arm, (-c4, -s4, c5, -s5, -c6, -s6), goal),
                         out_q, out_code, out_error, count, not apart)
        if sin_elbow == 0.0:
            break
    return count


def flip(g, q):
    """The spherical wrist's other solution of ``q``: ``(f4 + pi, -f5, f6 + pi)``."""
    return (q[0], q[1], q[2], wrap(q[3] + math.pi), wrap(-q[4] - 2.0 * g[THETA + 4]),
            wrap(q[5] + math.pi))
