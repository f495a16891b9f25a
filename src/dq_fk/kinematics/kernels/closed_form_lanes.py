"""The closed-form kernel across targets (``closed_form_lanes_ur.solve_batch``).

``closed_form_solve.solve`` works out one target's up to 8 solutions as a
chain of square roots, divisions and ``atan2``s, one after the other: its
time is their latency. Here a block of ``BLOCK`` targets goes through each
step together, in loops over the targets without a branch (choices as
selects) into rows (a row a value, a column a target), which LLVM compiles
to SIMD code (8 targets an instruction with AVX-512). Then target by
target ``keep`` (without its search for duplicates: ``keep_row``) takes the candidates in the order ``solve`` makes them
(shoulder front and back, elbow up and down, wrist as it is and flipped),
so counts, codes and solutions are ``solve``'s. A target where ``solve``
would leave its general path (a free angle, the wrist point on joint 1's
axis, the arm or the wrist stretched, a value not finite) is flagged and
solved by ``solve`` itself. These are the spherical arm's passes and the
pieces both kinds share; ``closed_form_lanes_ur`` has the UR-like arm's
and the entry, ``solve_batch`` and ``solve_block``.

What LLVM needs to vectorise a loop here (each found by its remarks,
``--pass-remarks-analysis=loop-vectorize``): numba's
``error_model='numpy'`` (``closed_form_numba``: a division of the default
model is a branch that raises); a ``while`` loop from 0 (numba's ``range``
leaves no plain induction variable once calls are inlined into the loop,
and an index not known ``>= 0`` is wrapped around); no value of ``g`` read
both before a loop and in it (past the loop's stores, which LLVM cannot
tell apart from ``g``, it becomes a value carried from one iteration to
the next); rows at constant offsets of one flat array a pass reads and
one it writes (rows of a 2-d array are a pointer each, too many pairs to
check at run time); no inner loop, no choice between tuples, no call left
(the larger helpers are inlined by numba: ``closed_form_numba.INLINE``).
"""

import math

import numpy as np

from .closed_form_frames import compose, mul, pose_of, stored, transpose
from .closed_form_kernel import (BASE_INV, EPS2, ELBOW_SLACK, FREE, LATERAL,
                                 SIGMA1, SIGMA4, SIGMA5, SINGULAR, STRETCHED,
                                 TOOL_INV, A2, angle, arm_fk, arm_plane, elbow_branch,
                                 elbow_cos, elbow_offset, elbow_sine, fk_errors, flip, keep,
                                 shoulder_at, unit, wrist_last, wrist_tilt)
from .closed_form_solve import roots

BLOCK = 64
"""Targets a pass (the rows, 52 KB, stay in the core's cache)."""
# rows (of ``BLOCK`` floats) of the arrays of a block: the goal (``solve``'s
# ``M``, rotation and translation) and its pass's flag; per shoulder side
# (front, back); per side and elbow branch (up, down), the labels ``keep``
# takes and both wrists' joints and squared FK errors
GOAL_FLAG = 12
GOAL_ROWS = 13
(SIDE_REACH, SIDE_R, SIDE_C1, SIDE_S1, SIDE_Q1, SIDE_X, SIDE_Y, SIDE_C, SIDE_S, SIDE_C_TO,
 SIDE_S_TO, SIDE_C_OFF, SIDE_S_OFF) = range(13)
# (names of their own: the compiled module is one namespace for all the modules)
# the UR arm's sides are a side and wrist sign each (``closed_form_lanes_ur``),
# with its frame 4 and joints 5 and 6 in more rows
SIDE_C_SUM, SIDE_S_SUM, SIDE_Q5, SIDE_Q6, SIDE_C5, SIDE_S5, SIDE_C6, SIDE_S6 = range(13, 21)
SIDE_ROWS = 22
BRANCH_S5, BRANCH_TURN, BRANCH_SIN_ELBOW = range(3)
BRANCH_CANDIDATE = 4       # then 8 rows a wrist: the joints, the squared errors
BRANCH_ROWS = BRANCH_CANDIDATE + 16


def rows_for_block():
    """The arrays of a block: goal, sides (4, ...), branches (8, ...) (the
    spherical arm's passes use the first 2 and 4)."""
    return (np.empty(GOAL_ROWS * BLOCK), np.empty((4, SIDE_ROWS * BLOCK)),
            np.empty((8, BRANCH_ROWS * BLOCK)))


def spherical_passes(g, m, goal, sides, branches):
    """The spherical arm's passes over the block's ``m`` targets (``goals``' ``goal``)."""
    for side in range(2):
        shoulders(g, side, m, goal, sides[side])
        for up in range(2):
            wrists(g, up, m, goal, sides[side], branches[2 * side + up])


def flagged(goal, sides, side_count, branches, branch_count, j):
    """Whether a pass flagged the block's target ``j`` (each in its own
    array: a row read and written in one loop is not vectorised), of the
    first ``side_count`` sides and ``branch_count`` branches."""
    flags = goal[GOAL_FLAG * BLOCK + j]
    for side in range(side_count):
        flags += sides[side, (SIDE_ROWS - 1) * BLOCK + j]
    for k in range(branch_count):
        flags += branches[k, (BRANCH_CANDIDATE - 1) * BLOCK + j]
    return flags != 0.0


def goals(g, dqs, m, goal):
    """Each target's goal (``solve``'s ``M``) into ``goal``; flagged where
    it is not finite, the wrist point on joint 1's axis or the shoulder's
    two branches one."""
    rb, bx, by, bz = stored(g, BASE_INV)
    ri, ix, iy, iz = stored(g, TOOL_INV)
    w = g[LATERAL]
    j = 0
    while j < m:
        # (a tuple, not the row: numba's view of a row is no vector load)
        rt, tx, ty, tz = pose_of((dqs[j, 0], dqs[j, 1], dqs[j, 2], dqs[j, 3], dqs[j, 4],
                                  dqs[j, 5], dqs[j, 6], dqs[j, 7]))
        target = compose(rb, bx, by, bz, rt, tx, ty, tz)
        rm, mx, my, mz = compose(target[0], target[1], target[2], target[3], ri, ix, iy, iz)
        goal[j], goal[BLOCK + j], goal[2 * BLOCK + j] = rm[0], rm[1], rm[2]
        goal[3 * BLOCK + j], goal[4 * BLOCK + j], goal[5 * BLOCK + j] = rm[3], rm[4], rm[5]
        goal[6 * BLOCK + j], goal[7 * BLOCK + j], goal[8 * BLOCK + j] = rm[6], rm[7], rm[8]
        goal[9 * BLOCK + j], goal[10 * BLOCK + j], goal[11 * BLOCK + j] = mx, my, mz
        total = (mx + my + mz + rm[0] + rm[1] + rm[2] + rm[3] + rm[4] + rm[5] + rm[6] +
                 rm[7] + rm[8])
        rho2 = mx * mx + my * my
        r = math.sqrt(max(rho2 - w * w, 0.0))
        # (over-flagged is only slower: ``solve`` decides)
        singular = (not abs(total) < math.inf) | (rho2 < 4.0 * FREE * FREE) | \
            (r <= STRETCHED * abs(w))
        goal[GOAL_FLAG * BLOCK + j] = 1.0 if singular else 0.0
        j += 1


def shoulders(g, side, m, goal, rows):
    """Joint 1 and the elbow (``shoulder``, ``elbow``) of shoulder ``side``
    (0 front, 1 back) for the block's ``m`` targets into ``rows``; flagged
    where the arm is stretched or its point on joint 2's axis."""
    branch = 1.0 - 2.0 * side
    j = 0
    while j < m:
        w = g[LATERAL]
        px, py, pz = goal[9 * BLOCK + j], goal[10 * BLOCK + j], goal[11 * BLOCK + j]
        r2 = px * px + py * py - w * w
        r = branch * math.sqrt(max(r2, 0.0))
        c1, s1 = shoulder_at(g, px, py, r)
        x, y, _ = arm_plane(g, c1, s1, px, py, pz)
        elbow_rows(g, x, y, not r2 < -2.0 * SINGULAR * abs(w), False, rows, j)
        rows[SIDE_R * BLOCK + j] = r
        rows[SIDE_C1 * BLOCK + j], rows[SIDE_S1 * BLOCK + j] = c1, s1
        rows[SIDE_Q1 * BLOCK + j] = angle(g, 0, c1, s1)
        j += 1


def elbow_rows(g, x, y, reach, singular, rows, j):
    """The elbow (``elbow``) putting the arm's point at ``(x, y)`` in the
    plane of joint 2 into a side's ``rows`` at ``j``: out of reach unless
    ``reach``; flagged where ``singular``, or within reach stretched or
    the point on joint 2's axis."""
    c = elbow_cos(g, x, y)
    within = reach & (not abs(c) > 1.0 + ELBOW_SLACK)
    c, s = elbow_sine(c)
    flag = singular | (within & ((s < STRETCHED) | (x * x + y * y < FREE * FREE)))
    c_to, s_to = unit(x, y)
    c_off, s_off = elbow_offset(g, c, s)
    rows[SIDE_REACH * BLOCK + j] = 1.0 if within else 0.0
    rows[(SIDE_ROWS - 1) * BLOCK + j] = 1.0 if flag else 0.0
    rows[SIDE_X * BLOCK + j], rows[SIDE_Y * BLOCK + j] = x, y
    rows[SIDE_C * BLOCK + j], rows[SIDE_S * BLOCK + j] = c, s
    rows[SIDE_C_TO * BLOCK + j], rows[SIDE_S_TO * BLOCK + j] = c_to, s_to
    rows[SIDE_C_OFF * BLOCK + j], rows[SIDE_S_OFF * BLOCK + j] = c_off, s_off


def goal_at(goal, j):
    """The block's target ``j``'s goal (``goals``' rows): rotation, translation."""
    return ((goal[j], goal[BLOCK + j], goal[2 * BLOCK + j], goal[3 * BLOCK + j],
             goal[4 * BLOCK + j], goal[5 * BLOCK + j], goal[6 * BLOCK + j],
             goal[7 * BLOCK + j], goal[8 * BLOCK + j]), goal[9 * BLOCK + j],
            goal[10 * BLOCK + j], goal[11 * BLOCK + j])


def wrists(g, up, m, goal, side, rows):
    """The two wrist solutions (``spherical``) of elbow branch ``up`` (0
    up, 1 down) of a shoulder side (``shoulders``' rows ``side``), their
    labels and squared FK errors into ``rows``; flagged where the wrist is
    straight."""
    branch = 1.0 - 2.0 * up
    j = 0
    while j < m:
        pose = goal_at(goal, j)
        rm = pose[0]
        c1, s1 = side[SIDE_C1 * BLOCK + j], side[SIDE_S1 * BLOCK + j]
        elbow_at = (True, side[SIDE_C * BLOCK + j], side[SIDE_S * BLOCK + j],
                    side[SIDE_C_TO * BLOCK + j], side[SIDE_S_TO * BLOCK + j],
                    side[SIDE_C_OFF * BLOCK + j], side[SIDE_S_OFF * BLOCK + j])
        c2, s2, cg, sg, sin_elbow = elbow_branch(g, elbow_at, branch)
        c3, s3 = cg, g[EPS2] * sg
        arm = arm_fk(g, c1, s1, c2, s2, c3, s3)
        rw = mul(transpose(arm[0]), rm)
        h = math.sqrt(rw[2] * rw[2] + rw[5] * rw[5])
        c4, s4, c5, s5 = wrist_tilt(g, rw, 1.0, h, -g[SIGMA4] * g[SIGMA5] * rw[8])
        c6, s6 = wrist_last(g, rw, c4, s4, c5, s5)
        singular = (side[SIDE_REACH * BLOCK + j] != 0.0) & ((h < FREE) | (s5 == 0.0))
        rows[(BRANCH_CANDIDATE - 1) * BLOCK + j] = 1.0 if singular else 0.0
        q = (side[SIDE_Q1 * BLOCK + j], angle(g, 1, c2, s2), angle(g, 2, c3, s3),
             angle(g, 3, c4, s4), angle(g, 4, c5, s5), angle(g, 5, c6, s6))
        rows[BRANCH_S5 * BLOCK + j], rows[BRANCH_SIN_ELBOW * BLOCK + j] = s5, sin_elbow
        rows[BRANCH_TURN * BLOCK + j] = g[SIGMA1] * g[A2] * (side[SIDE_X * BLOCK + j] * s2 -
                                                      side[SIDE_Y * BLOCK + j] * c2)
        distance, chord = fk_errors(g, arm, (c4, s4, c5, s5, c6, s6), pose)
        candidate(rows, BRANCH_CANDIDATE, j, q, distance, chord)
        distance, chord = fk_errors(g, arm, (-c4, -s4, c5, -s5, -c6, -s6), pose)
        candidate(rows, BRANCH_CANDIDATE + 8, j, flip(g, q), distance, chord)
        j += 1


def candidate(rows, first, j, q, distance, chord):
    """A candidate's joints and squared FK errors into rows ``first``... at ``j``."""
    rows[first * BLOCK + j], rows[(first + 1) * BLOCK + j] = q[0], q[1]
    rows[(first + 2) * BLOCK + j], rows[(first + 3) * BLOCK + j] = q[2], q[3]
    rows[(first + 4) * BLOCK + j], rows[(first + 5) * BLOCK + j] = q[4], q[5]
    rows[(first + 6) * BLOCK + j], rows[(first + 7) * BLOCK + j] = distance, chord


def kept(g, sides, branches, j, out_q, out_code, out_error):
    """``solve``'s solutions of the block's target ``j`` from its candidates
    (not flagged: each of them a solution of the general path): the count."""
    count = 0
    for side in range(2):
        if sides[side, SIDE_REACH * BLOCK + j] == 0.0:
            continue
        r = sides[side, SIDE_R * BLOCK + j]
        for up in range(2):
            rows = branches[2 * side + up]
            s5 = rows[BRANCH_S5 * BLOCK + j]
            for flipped in range(2):
                count = keep_row(g, rows, BRANCH_CANDIDATE + 8 * flipped, j,
                                 -s5 if flipped else s5, r, out_q, out_code, out_error, count)
    roots(out_error, count)
    return count


def keep_row(g, rows, first, j, s5, r, out_q, out_code, out_error, count):
    """``keep`` of the candidate in rows ``first``... at ``j`` of a branch's
    ``rows`` (``candidate``'s), labelled by ``s5``, ``r`` and the branch's
    rows, without its search for an earlier row the same: of a target no
    pass flagged, no two candidates are within ``SAME``."""
    at = first * BLOCK + j
    q = (rows[at], rows[at + BLOCK], rows[at + 2 * BLOCK], rows[at + 3 * BLOCK],
         rows[at + 4 * BLOCK], rows[at + 5 * BLOCK])
    return keep(g, q, s5, r, rows[BRANCH_TURN * BLOCK + j], rows[BRANCH_SIN_ELBOW * BLOCK + j],
                (rows[at + 6 * BLOCK], rows[at + 7 * BLOCK]), out_q, out_code, out_error, count,
                False)
