"""What ``ClosedForm`` does around the kernel, in compiled calls: the
kernel's up to 8 solutions a target gathered into one list, checked
(their FK errors) and turned (every turn within the limits), and one
target's whole call (input check, kernel, the rest). A call from Python
costs more than the kernel's work on one target: one call instead of
several, and no numpy indexing between them. ``nearest_solution`` is ``chain.ik``'s
one target: the same call, then the solution nearest the seed. Compiled
with the kernel (``closed_form_numba``)."""

import math

import numpy as np

from .closed_form_io import fitting, ranges_into, unit_target, write_turns
from .closed_form_kernel import SIZE
from .closed_form_solve import solve
from .closed_form_lanes import BLOCK, rows_for_block
from .closed_form_lanes_ur import solve_block

BAD_INPUT, REPAIR, DONE, NONE_FITS = 0, 1, 2, 3
"""What ``every_solution`` found: a target ``unit_target`` does not take
(``inverse_kinematics.target_poses`` says why), a solution that fails the
FK check (``ClosedForm.all`` repairs it), or the solutions; and
``nearest_solution``: none with the labels asked (the caller's
``closed_form_ik.solve`` says why, the statuses and the numerical search)."""
CODE, TARGET = 2, 3     # columns of ``every_solution``'s ``rows[1]`` after the errors
WORK, WORK_INTS = 25, 9
"""Rows (of 8) of ``every_solution``'s work: goal, q, errors, the first
turns (floats), then the turns' counts and the codes (int64)."""
# ``every_solution``'s ``data``: the geometry array (``closed_form_kernel``),
# then the limits, the input check's slack and farthest target, and the FK
# check's tolerances (one array: a call from Python costs ~140 ns an array
# argument)
LOWER, UPPER, SLACK, FARTHEST, CHECK_POSITION, CHECK_ROTATION = (
    SIZE, SIZE + 6, SIZE + 12, SIZE + 13, SIZE + 14, SIZE + 15)
MASK, BITS, HAS_TURNS, TURNS = 0, 1, 2, 3
"""``nearest_solution``'s ``asked`` (int64): the configuration bits that
must match (``closed_form_kernel.BACK, DOWN, FLIP``), their values, and
whether the whole turns (``arm_configurations.turns_of``) must be the six
that follow."""
TIE = 1e-9   # rad: nearer by less is rounding, not nearer (``closed_form_ik.nearest``)


def solved(g, prefer, goal, check_position, check_rotation, lower, upper, respect_limits,
           expand, first, q, errors, code, target, low, counts):
    """The kernel (``closed_form_lanes_ur.solve_block``: ``solve`` across a
    block of targets) on each target of ``goal (n, 8)``, free angles from ``prefer (n, 6)``, then its solutions, while
    in cache, into ``q (R, 6), errors (R, 2), code, target (R,)`` (``first +
    `` its row) from row 0, target after target. Without
    ``respect_limits``, each solution; with it and ``expand``, each turn of
    each within ``lower, upper`` (``closed_form_io.every_turn``); else each
    solution with a turn within them, its turns' ranges into ``low, counts
    (R, 6)`` (``gathered`` lists them). ``(all within the FK check's
    check_position and check_rotation?, rows written (-1: more than
    ``R``), solutions with their turns)``. (No array views in the loops:
    each costs numba two atomic reference counts, a cache line the cores
    would pass to and fro.)"""
    solution_q, solution_errors = np.empty((8, 6)), np.empty((8, 2))
    solution_code = np.empty(8, np.int64)
    poses, sides, branches = rows_for_block()
    block_q, block_errors = np.empty((BLOCK, 8, 6)), np.empty((BLOCK, 8, 2))
    block_code, block_count = np.empty((BLOCK, 8), np.int64), np.empty(BLOCK, np.int64)
    turn_low, turn_counts = np.empty((8, 6)), np.empty((8, 6), np.int64)
    passed = True
    r = every = 0
    for n in range(goal.shape[0]):
        j = n % BLOCK
        if j == 0:
            solve_block(g, prefer, goal, n, min(n + BLOCK, goal.shape[0]), poses, sides,
                        branches, block_q, block_code, block_errors, block_count)
        count = block_count[j]
        for k in range(count):   # (a copy: a view costs two atomic reference counts)
            for i in range(6):
                solution_q[k, i] = block_q[j, k, i]
            solution_errors[k, 0], solution_errors[k, 1] = block_errors[j, k, 0], \
                block_errors[j, k, 1]
            solution_code[k] = block_code[j, k]
        for k in range(count):
            if solution_errors[k, 0] > check_position or solution_errors[k, 1] > check_rotation:
                passed = False
        if respect_limits and expand:
            total = ranges_into(solution_q, count, lower, upper, turn_low, turn_counts)
            if r + total > q.shape[0]:
                return passed, -1, 0
            write_turns(solution_q, count, turn_low, turn_counts, q, target, r)
            for j in range(r, r + total):
                k = target[j]
                code[j], target[j] = solution_code[k], first + n
                errors[j, 0], errors[j, 1] = solution_errors[k, 0], solution_errors[k, 1]
            r += total
            every += total
            continue
        for k in range(count):
            product = fitting(solution_q, k, lower, upper, low, counts, r) \
                if respect_limits else 1
            if product:
                for i in range(6):
                    q[r, i] = solution_q[k, i]
                errors[r, 0], errors[r, 1] = solution_errors[k, 0], solution_errors[k, 1]
                code[r], target[r] = solution_code[k], first + n
                every += product
                r += 1
    return passed, r, every


def gathered(q, errors, code, target, low, counts, rows, out_q, out_errors, out_code,
             out_target):
    """The second pass after ``solved`` without ``expand``: its first
    ``rows`` solutions (``q``...), each turn of each, into the ``out`` arrays."""
    write_turns(q, rows, low, counts, out_q, out_target, 0)
    for m in range(out_q.shape[0]):
        k = out_target[m]
        out_code[m], out_target[m] = code[k], target[k]
        out_errors[m, 0], out_errors[m, 1] = errors[k, 0], errors[k, 1]


def every_solution(data, dq, prefer):
    """``(status, rows (2, K, 6))`` of the pose ``dq`` (8,), free angles from
    ``prefer`` (6,): what ``ClosedForm.all`` gives on its goal, with the
    status ``DONE``; ``rows[0]`` the solutions, ``rows[1]`` each one's
    position and rotation error, its code and its target (0), as floats
    (one array to hand over, not five: each costs some 350 ns to box).
    Every turn within ``data``'s limits (infinite: none but the solutions
    themselves)."""
    lower, upper = data[LOWER:LOWER + 6], data[UPPER:UPPER + 6]
    # (two allocations for everything before the answer, rows of them its
    # arrays: each array made in compiled code costs ~50 ns, numba's
    # allocator counting and marking it, and a ``reshape`` about as much)
    work, ints = np.empty((WORK, 8)), np.empty((WORK_INTS, 8), np.int64)
    goal, q, errors, low = work[0], work[1:9], work[9:17], work[17:25]
    counts, code = ints[:8], ints[8]
    if not unit_target(dq, data[SLACK], data[FARTHEST], goal):
        return BAD_INPUT, np.empty((2, 0, 6))
    count = solve(data, prefer, goal, q, code, errors)
    for k in range(count):
        if errors[k, 0] > data[CHECK_POSITION] or errors[k, 1] > data[CHECK_ROTATION]:
            return REPAIR, np.empty((2, 0, 6))
    total = ranges_into(q, count, lower, upper, low, counts)
    rows = np.empty((2, total, 6))
    more = rows[1]
    write_turns(q, count, low, counts, rows[0], more[:, CODE], 0)
    for n in range(total):
        k = int(more[n, CODE])
        more[n, 0], more[n, 1], more[n, CODE] = errors[k, 0], errors[k, 1], code[k]
        more[n, TARGET], more[n, 4], more[n, 5] = 0.0, 0.0, 0.0
    return DONE, rows


def nearest_solution(data, dq, q0, asked, out):
    """``(status, position error, rotation error)``, the solution into
    ``out (6,)``: of the pose ``dq`` (8,)'s solutions (``every_solution``,
    ``q0`` the preferred free angles once clipped into ``data``'s limits),
    the one nearest ``q0`` with the configuration ``asked`` (``MASK``...),
    ties as ``closed_form_ik.nearest`` breaks them; ``BAD_INPUT`` also for
    a ``q0`` not finite. (An ``out`` made by the caller: an array made here
    would cost more to hand over than the search.) ``out`` holds the start
    until the end, ``rows[1]``'s target column the distances."""
    start = out
    for i in range(6):
        if not math.isfinite(q0[i]):
            return BAD_INPUT, 0.0, 0.0
        start[i] = min(max(q0[i], data[LOWER + i]), data[UPPER + i])
    status, rows = every_solution(data, dq, start)
    if status != DONE:
        return status, 0.0, 0.0
    q, more = rows[0], rows[1]
    distance = more[:, TARGET]
    least = math.inf
    for k in range(q.shape[0]):
        distance[k] = math.inf
        fits = (int(more[k, CODE]) & asked[MASK]) == asked[BITS]
        for i in range(6 if asked[HAS_TURNS] else 0):
            fits = fits and math.ceil((q[k, i] - math.pi) / (2.0 * math.pi)) == \
                asked[TURNS + i]
        if fits:
            squares = 0.0
            for i in range(6):
                squares += (q[k, i] - start[i]) ** 2
            distance[k] = math.sqrt(squares)
            least = min(least, distance[k])
    if least == math.inf:
        return NONE_FITS, 0.0, 0.0
    best, largest = 0, -math.inf
    for k in range(q.shape[0]):
        if distance[k] <= least + TIE:
            total = 0.0
            for i in range(6):
                total += q[k, i]
            if total > largest:
                best, largest = k, total
    for i in range(6):
        out[i] = q[best, i]
    return DONE, more[best, 0], more[best, 1]
