"""The closed-form kernel across targets for a UR-like arm, and the entry
for both kinds: ``solve_batch``, ``solve_block``.

``closed_form_solve.offset_wrist`` as passes over a block of targets, as
``closed_form_lanes`` does for the spherical arm (its rows, its rules for
what LLVM vectorises): per shoulder side and wrist sign (``elbows``) joint
1, joints 5 and 6, frame 4's point and the planar elbow (the shoulder and
the joints 5 and 6 are worked out twice, once a wrist sign: a pass reads
one array, the goal, and writes one); per side, wrist sign and elbow
branch (``candidates``) joints 2 to 4 and the FK check (one pass, so the
FK check is compiled once). Then ``kept_ur`` takes the candidates in
``offset_wrist``'s order (side, wrist sign, elbow branch). A target where
``offset_wrist`` leaves its general path (the wrist straight, ``h <
FREE``, or ``sin f5`` 0; the elbow stretched, or its point on joint 2's
axis; and ``goals``' flags) goes to ``solve``.
"""

import math

from .closed_form_frames import unit, wrap
from .closed_form_kernel import (A2, FREE, KIND, LATERAL, SIGMA1, SPHERICAL, THETA, angle,
                                 arm_fk, elbow_branch, fk_errors, shoulder_at)
from .closed_form_lanes import (BLOCK, BRANCH_CANDIDATE, BRANCH_S5, BRANCH_SIN_ELBOW,
                                BRANCH_TURN, SIDE_C, SIDE_C1, SIDE_C5, SIDE_C6, SIDE_C_OFF,
                                SIDE_C_SUM, SIDE_C_TO, SIDE_Q1, SIDE_Q5, SIDE_Q6, SIDE_R,
                                SIDE_REACH, SIDE_S, SIDE_S1, SIDE_S5, SIDE_S6, SIDE_S_OFF,
                                SIDE_S_SUM, SIDE_S_TO, SIDE_X, SIDE_Y, candidate, elbow_rows,
                                flagged, goal_at, goals, keep_row, kept, rows_for_block,
                                spherical_passes)
from .closed_form_solve import frame_four, planar_wrist, roots, solve, tool_axes
from .closed_form_trig import atan2


def solve_batch(g, prefer, dqs, out_q, out_code, out_error, out_count):
    """``solve`` for every row of ``dqs (N, 8)`` and ``prefer (N, 6)``."""
    goal, sides, branches = rows_for_block()
    for start in range(0, dqs.shape[0], BLOCK):
        stop = min(start + BLOCK, dqs.shape[0])
        solve_block(g, prefer, dqs, start, stop, goal, sides, branches, out_q[start:stop],
                    out_code[start:stop], out_error[start:stop], out_count[start:stop])


def solve_block(g, prefer, dqs, start, stop, goal, sides, branches, out_q, out_code,
                out_error, out_count):
    """``solve_batch`` on rows ``start`` to ``stop`` (at most ``BLOCK``) of
    ``dqs`` and ``prefer``, through the arrays of ``rows_for_block``, into
    rows 0 to ``stop - start`` of the ``out`` arrays."""
    m = stop - start
    goals(g, dqs[start:stop], m, goal)
    spherical = g[KIND] == SPHERICAL
    if spherical:
        spherical_passes(g, m, goal, sides, branches)
    else:
        for side in range(2):
            for flipped in range(2):
                elbows(g, side, flipped, m, goal, sides[2 * side + flipped])
                for up in range(2):
                    candidates(g, up, m, goal, sides[2 * side + flipped],
                               branches[4 * side + 2 * flipped + up])
    for n in range(start, stop):
        j = n - start
        if flagged(goal, sides, 2 if spherical else 4, branches, 4 if spherical else 0, j):
            out_count[j] = solve(g, prefer[n], dqs[n], out_q[j], out_code[j], out_error[j])
        elif spherical:
            out_count[j] = kept(g, sides, branches, j, out_q[j], out_code[j], out_error[j])
        else:
            out_count[j] = kept_ur(g, sides, branches, j, out_q[j], out_code[j], out_error[j])


def elbows(g, side, flipped, m, goal, rows):
    """Joint 1 of shoulder ``side`` (0 front, 1 back), joints 5 and 6 of
    wrist sign ``flipped`` (0 as ``offset_wrist`` takes it first, 1 the
    other), frame 4 and the elbow (``elbow_rows``) for the block's ``m``
    targets into ``rows``; flagged where the wrist is straight."""
    branch, noflip = 1.0 - 2.0 * side, 1.0 - 2.0 * flipped
    j = 0
    while j < m:
        w = g[LATERAL]
        pose = goal_at(goal, j)
        px, py = pose[1], pose[2]
        r = branch * math.sqrt(max(px * px + py * py - w * w, 0.0))
        c1, s1 = shoulder_at(g, px, py, r)
        c5_all, h, c6, s6 = tool_axes(g, c1, s1, pose[0])
        c5, s5 = unit(c5_all, h)
        c6, s6 = unit(c6, s6)
        f5 = atan2(s5, c5)
        s5, c6, s6 = noflip * s5, noflip * c6, noflip * s6
        x, y, c_sum, s_sum = frame_four(g, c1, s1, pose, c5, s5, c6, s6)
        elbow_rows(g, x, y, True, (h < FREE) | (s5 == 0.0), rows, j)
        rows[SIDE_R * BLOCK + j] = r
        rows[SIDE_C1 * BLOCK + j], rows[SIDE_S1 * BLOCK + j] = c1, s1
        rows[SIDE_Q1 * BLOCK + j] = angle(g, 0, c1, s1)
        rows[SIDE_C_SUM * BLOCK + j], rows[SIDE_S_SUM * BLOCK + j] = c_sum, s_sum
        rows[SIDE_Q5 * BLOCK + j] = wrap(noflip * f5 - g[THETA + 4])
        rows[SIDE_Q6 * BLOCK + j] = angle(g, 5, c6, s6)
        rows[SIDE_C5 * BLOCK + j], rows[SIDE_S5 * BLOCK + j] = c5, s5
        rows[SIDE_C6 * BLOCK + j], rows[SIDE_S6 * BLOCK + j] = c6, s6
        j += 1


def candidates(g, up, m, goal, side, rows):
    """The solution of elbow branch ``up`` (0 up, 1 down) of a side and
    wrist sign (``elbows``' rows ``side``), its labels and squared FK
    errors into ``rows``."""
    branch = 1.0 - 2.0 * up
    j = 0
    while j < m:
        c1, s1 = side[SIDE_C1 * BLOCK + j], side[SIDE_S1 * BLOCK + j]
        c5, s5 = side[SIDE_C5 * BLOCK + j], side[SIDE_S5 * BLOCK + j]
        c6, s6 = side[SIDE_C6 * BLOCK + j], side[SIDE_S6 * BLOCK + j]
        elbow_at = (True, side[SIDE_C * BLOCK + j], side[SIDE_S * BLOCK + j],
                    side[SIDE_C_TO * BLOCK + j], side[SIDE_S_TO * BLOCK + j],
                    side[SIDE_C_OFF * BLOCK + j], side[SIDE_S_OFF * BLOCK + j])
        c2, s2, cg, sg, sin_elbow = elbow_branch(g, elbow_at, branch)
        c3, s3, c4, s4 = planar_wrist(g, side[SIDE_C_SUM * BLOCK + j],
                                      side[SIDE_S_SUM * BLOCK + j], c2, s2, cg, sg)
        q = (side[SIDE_Q1 * BLOCK + j], angle(g, 1, c2, s2), angle(g, 2, c3, s3),
             angle(g, 3, c4, s4), side[SIDE_Q5 * BLOCK + j], side[SIDE_Q6 * BLOCK + j])
        distance, chord = fk_errors(g, arm_fk(g, c1, s1, c2, s2, c3, s3),
                                    (c4, s4, c5, s5, c6, s6), goal_at(goal, j))
        candidate(rows, BRANCH_CANDIDATE, j, q, distance, chord)
        rows[BRANCH_S5 * BLOCK + j], rows[BRANCH_SIN_ELBOW * BLOCK + j] = s5, sin_elbow
        rows[BRANCH_TURN * BLOCK + j] = g[SIGMA1] * g[A2] * (side[SIDE_X * BLOCK + j] * s2 -
                                                      side[SIDE_Y * BLOCK + j] * c2)
        j += 1


def kept_ur(g, sides, branches, j, out_q, out_code, out_error):
    """``offset_wrist``'s solutions of the block's target ``j`` from its
    candidates (not flagged: each of them a solution of the general path): the count."""
    count = 0
    for side in range(2):
        for flipped in range(2):
            rows = sides[2 * side + flipped]
            if rows[SIDE_REACH * BLOCK + j] == 0.0:
                continue
            r = rows[SIDE_R * BLOCK + j]
            for up in range(2):
                branch = branches[4 * side + 2 * flipped + up]
                count = keep_row(g, branch, BRANCH_CANDIDATE, j, branch[BRANCH_S5 * BLOCK + j],
                                 r, out_q, out_code, out_error, count)
    roots(out_error, count)
    return count
