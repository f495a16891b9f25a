"""One target's closed-form solutions: ``solve``, and the UR-like arm's path.

``solve`` takes the shoulder's branches (``closed_form_kernel.shoulder``)
and for each the path of the arm's kind: ``closed_form_kernel.spherical``,
or ``offset_wrist`` here, split into the pieces that
``closed_form_lanes_ur`` runs across targets (the same IEEE operations:
the same bits).
"""

import math

from .closed_form_frames import apply, compose, minus, pose_of, stored, unit, wrap
from .closed_form_kernel import (A2, BASE_INV, COS_ALPHA, CHORD_TO_SINE, D5, ELBOW_SLACK,
                                 EPS2, FREE, KAPPA, KIND, LENGTH, SIGMA1, SIGMA4, SIGMA5,
                                 SIN_ALPHA, SPHERICAL, THETA, TOOL_INV, angle, arm_fk,
                                 arm_plane, elbow, elbow_branch, elbow_cos, fk_errors, keep,
                                 shoulder, spherical)
from .closed_form_trig import asin, atan2


def solve(g, prefer, dq, out_q, out_code, out_error):
    """Every solution of the pose ``dq`` (8,) into ``out_q (8, 6)``, their
    codes (``BACK``...) and FK errors (m, rad) ``out_error (8, 2)``: the count.
    Where a joint's angle is free (a singularity), it is ``prefer``'s."""
    rt, tx, ty, tz = pose_of(dq)
    rb, bx, by, bz = stored(g, BASE_INV)
    target = compose(rb, bx, by, bz, rt, tx, ty, tz)
    ri, ix, iy, iz = stored(g, TOOL_INV)
    goal = compose(target[0], target[1], target[2], target[3], ri, ix, iy, iz)
    count = 0
    for side in (1.0, -1.0):
        ok, c1, s1, r = shoulder(g, prefer, goal[1], goal[2], side)
        if not ok:
            continue
        if g[KIND] == SPHERICAL:
            count = spherical(g, prefer, c1, s1, r, goal, out_q, out_code, out_error, count)
        else:
            count = offset_wrist(g, prefer, c1, s1, r, goal, out_q, out_code, out_error,
                                 count)
        if r == 0.0:
            break
    roots(out_error, count)
    return count


def roots(out_error, count):
    """The squared FK errors of ``keep``'s first ``count`` rows made distances (m, rad)."""
    for k in range(count):
        out_error[k, 0] = math.sqrt(out_error[k, 0])
        out_error[k, 1] = 2.0 * asin(min(1.0, math.sqrt(out_error[k, 1]) * CHORD_TO_SINE))


def offset_wrist(g, prefer, c1, s1, r, goal, out_q, out_code, out_error, count):
    """The solutions with joint 1 at ``(c1, s1)`` of a UR-like arm (joints 2,
    3, 4 parallel; ``M``'s origin, ``goal``'s translation, on the axes of
    joints 5 and 6): joint 5 from the tool axis against joint 2's axis
    ``n``, joint 6 from ``n`` in the tool frame, then the planar arm from
    the pose of frame 4."""
    q1 = angle(g, 0, c1, s1)
    c5_all, h, c6_front, s6_front = tool_axes(g, c1, s1, goal[0])
    # the flipped wrist is (c5, -s5) and -(c6, s6): the same roots and
    # divisions, and atan2's odd symmetry (exact) for joint 5
    if h < FREE:
        c5, s5_front = (1.0 if c5_all >= 0.0 else -1.0), 0.0
        f6 = g[THETA + 5] + prefer[5]
        c6_front, s6_front = reaching_six(g, c1, s1, goal, c5, math.cos(f6), math.sin(f6))
    else:
        c5, s5_front = unit(c5_all, h)
        c6_front, s6_front = unit(c6_front, s6_front)
    f5 = atan2(s5_front, c5)
    for noflip in (1.0, -1.0):
        s5, c6, s6 = noflip * s5_front, noflip * c6_front, noflip * s6_front
        x, y, c_sum, s_sum = frame_four(g, c1, s1, goal, c5, s5, c6, s6)
        q5, q6 = wrap(noflip * f5 - g[THETA + 4]), angle(g, 5, c6, s6)
        elbow_at = elbow(g, x, y)
        for up in (1.0, -1.0):
            if not elbow_at[0]:
                break
            c2, s2, cg, sg, sin_elbow = elbow_branch(g, elbow_at, up)
            c3, s3, c4, s4 = planar_wrist(g, c_sum, s_sum, c2, s2, cg, sg)
            q = (q1, angle(g, 1, c2, s2), angle(g, 2, c3, s3), angle(g, 3, c4, s4), q5, q6)
            errors = fk_errors(g, arm_fk(g, c1, s1, c2, s2, c3, s3),
                               (c4, s4, c5, s5, c6, s6), goal)
            count = keep(g, q, s5, r, g[SIGMA1] * g[A2] * (x * s2 - y * c2), sin_elbow,
                         errors, out_q, out_code, out_error, count, True)
            if sin_elbow == 0.0:
                break
        if s5 == 0.0:
            break
    return count


def reaching_six(g, c1, s1, goal, c5, c6, s6):
    """``(cos f6, sin f6)`` of joint 6 where the wrist is straight (``f6``
    free): ``(c6, s6)``, the preferred, where the elbow reaches frame 4's
    point, else of the two values putting the elbow at a right angle the
    nearer (or, out of that, the point nearest it). Frame 4's point goes
    round a circle of radius D5 with ``f6`` there (the tool's x and y axes
    lie in the arm's plane), so a preferred value beyond the elbow's reach
    would drop a family of solutions that others reach."""
    x, y, _, _ = frame_four(g, c1, s1, goal, c5, 0.0, c6, s6)
    if abs(elbow_cos(g, x, y)) <= 1.0 + ELBOW_SLACK:
        return c6, s6
    # (x, y) is affine in (cos f6, sin f6): p0 + u cos f6 + v sin f6, |u| =
    # |v| = D5 and u.v = 0, so |(x, y)|^2 = a2^2 + L^2 (the elbow's cosine
    # 0) is a cos f6 + b sin f6 = k
    xa, ya, _, _ = frame_four(g, c1, s1, goal, c5, 0.0, 1.0, 0.0)
    xb, yb, _, _ = frame_four(g, c1, s1, goal, c5, 0.0, -1.0, 0.0)
    xc, yc, _, _ = frame_four(g, c1, s1, goal, c5, 0.0, 0.0, 1.0)
    x0, y0 = 0.5 * (xa + xb), 0.5 * (ya + yb)
    a = 2.0 * (x0 * (xa - x0) + y0 * (ya - y0))
    b = 2.0 * (x0 * (xc - x0) + y0 * (yc - y0))
    k = g[A2] ** 2 + g[LENGTH] ** 2 - x0 * x0 - y0 * y0 - (xa - x0) ** 2 - (ya - y0) ** 2
    amplitude = math.sqrt(a * a + b * b)
    if amplitude < FREE:    # (the circle's centre on joint 2's axis: every f6 alike)
        return c6, s6
    middle, spread = atan2(b, a), math.acos(min(1.0, max(-1.0, k / amplitude)))
    preferred = atan2(s6, c6)
    f6 = middle + spread
    if abs(wrap(middle - spread - preferred)) < abs(wrap(f6 - preferred)):
        f6 = middle - spread
    return math.cos(f6), math.sin(f6)


def tool_axes(g, c1, s1, rm):
    """``offset_wrist``'s ``cos f5`` times ``h = |sin f5|``, ``h``, and
    ``(cos f6, sin f6)`` of the unflipped wrist times a positive factor (of
    ``n`` against ``rm``'s columns)."""
    nx, ny, k = g[SIGMA1] * s1, -g[SIGMA1] * c1, g[SIGMA4] * g[KAPPA]
    return (-g[SIGMA4] * g[SIGMA5] * g[KAPPA] * (nx * rm[2] + ny * rm[5]),
            math.sqrt((c1 * rm[2] + s1 * rm[5]) ** 2 + rm[8] ** 2),
            k * (rm[0] * nx + rm[3] * ny), -k * (rm[1] * nx + rm[4] * ny))


def frame_four(g, c1, s1, goal, c5, s5, c6, s6):
    """``offset_wrist``'s point ``(x, y)`` of frame 4 in the plane of joint
    2 and its x axis there ``(cos, sin)`` (of the sum of the planar angles).

    Frame 4 before X4 is ``M Rz(-f6) X5^-1 Z5^-1 X4^-1``, of which only its
    x axis, (c5, -s5, 0) in ``M Rz(-f6) Rx(-alpha5)`` (its x and y axes,
    rm times (c6, -s6, 0) and (s6 ca5, c6 ca5, -sa5)), and its origin, -D5
    along the z axis (rm times (s6 sa5, c6 sa5, ca5)).
    """
    rm, mx, my, mz = goal
    ca5, sa5, d5 = g[COS_ALPHA + 4], g[SIN_ALPHA + 4], g[D5]
    ex = apply(rm, c6, -s6, 0.0)
    ey = apply(rm, s6 * ca5, c6 * ca5, -sa5)
    ez = apply(rm, s6 * sa5, c6 * sa5, ca5)
    x, y, _ = arm_plane(g, c1, s1, mx - d5 * ez[0], my - d5 * ez[1], mz - d5 * ez[2])
    c_sum, s_sum = unit(c1 * (c5 * ex[0] - s5 * ey[0]) + s1 * (c5 * ex[1] - s5 * ey[1]),
                        g[SIGMA1] * (c5 * ex[2] - s5 * ey[2]))
    return x, y, c_sum, s_sum


def planar_wrist(g, c_sum, s_sum, c2, s2, cg, sg):
    """``(cos f3, sin f3, cos f4, sin f4)`` of an elbow branch of
    ``offset_wrist`` (``elbow_branch``'s) and the sum of the planar angles."""
    c4, s4 = minus(c_sum, s_sum, c2, s2)
    c4, s4 = minus(c4, s4, cg, sg)
    return cg, g[EPS2] * sg, c4, g[KAPPA] * s4
