"""What ``ClosedForm`` does around the kernel, in compiled calls: the
kernel's up to 8 solutions a target gathered into one list, checked
(their FK errors) and turned (every turn within the limits), and one
target's whole call (input check, kernel, the rest). A call from Python
costs more than the kernel's work on one target: one call instead of
several, and no numpy indexing between them. Compiled with the kernel
(``closed_form_numba``)."""

import numpy as np

from .closed_form_io import every_turn, turn_ranges, unit_target, write_turns
from .closed_form_kernel import SIZE, solve

BAD_INPUT, REPAIR, DONE = 0, 1, 2
"""What ``every_solution`` found: a target ``unit_target`` does not take
(``inverse_kinematics.target_poses`` says why), a solution that fails the
FK check (``ClosedForm.all`` repairs it), or the solutions."""
CODE, TARGET = 2, 3     # columns of ``every_solution``'s ``more`` after the errors
MORE = 4
# ``every_solution``'s ``data``: the geometry array (``closed_form_kernel``),
# then the limits, the input check's slack and farthest target, and the FK
# check's tolerances (one array: a call from Python costs by the argument)
LOWER, UPPER, SLACK, FARTHEST, CHECK_POSITION, CHECK_ROTATION = (
    SIZE, SIZE + 6, SIZE + 12, SIZE + 13, SIZE + 14, SIZE + 15)


def gathered(q, code, errors, count, check_position, check_rotation, lower, upper,
             respect_limits):
    """The solutions of ``ClosedForm.raw``'s output ``(q (N, 8, 6), code,
    errors, count)`` in one list, target after target: ``(passed, q (K, 6),
    code (K,), errors (K, 2), target (K,))``. If every one is within the
    FK check's ``check_position`` and ``check_rotation``, ``passed`` and,
    if ``respect_limits``, every turn of each within ``lower, upper``
    (``every_turn``); else (for repair) without the turns."""
    total = 0
    for n in range(count.shape[0]):
        total += count[n]
    out_q = np.empty((total, 6))
    out_code = np.empty(total, dtype=np.int64)
    out_errors = np.empty((total, 2))
    target = np.empty(total, dtype=np.int64)
    passed = True
    m = 0
    for n in range(count.shape[0]):
        for k in range(count[n]):
            for i in range(6):
                out_q[m, i] = q[n, k, i]
            out_code[m] = code[n, k]
            out_errors[m, 0], out_errors[m, 1] = errors[n, k, 0], errors[n, k, 1]
            if errors[n, k, 0] > check_position or errors[n, k, 1] > check_rotation:
                passed = False
            target[m] = n
            m += 1
    if not passed or not respect_limits:
        return passed, out_q, out_code, out_errors, target
    values, rows = every_turn(out_q, lower, upper)
    return True, values, out_code[rows], out_errors[rows], target[rows]


def every_solution(data, dq, prefer, respect_limits):
    """``(status, q (K, 6), more (K, MORE))`` of the pose ``dq`` (8,): what
    ``ClosedForm.all`` gives on its goal, with the status ``DONE``; ``more``
    holds each solution's position and rotation error, its code and its
    target (0), as floats (two arrays to hand over, not five)."""
    lower, upper = data[LOWER:LOWER + 6], data[UPPER:UPPER + 6]
    check_position, check_rotation = data[CHECK_POSITION], data[CHECK_ROTATION]
    goal = np.empty(8)
    q = np.empty((8, 6))
    more = np.zeros((8, MORE))
    if not unit_target(dq, data[SLACK], data[FARTHEST], goal):
        return BAD_INPUT, q[:0], more[:0]
    count = solve(data, prefer, goal, q, more[:, CODE], more[:, :2])
    for k in range(count):
        if more[k, 0] > check_position or more[k, 1] > check_rotation:
            return REPAIR, q[:0], more[:0]
    if not respect_limits:
        return DONE, q[:count], more[:count]
    low, counts, total = turn_ranges(q[:count], lower, upper)
    turned_q, turned_more = np.empty((total, 6)), np.empty((total, MORE))
    write_turns(q[:count], low, counts, turned_q, turned_more[:, TARGET])
    for n in range(total):
        k = int(turned_more[n, TARGET])
        turned_more[n, 0], turned_more[n, 1] = more[k, 0], more[k, 1]
        turned_more[n, CODE], turned_more[n, TARGET] = more[k, CODE], 0.0
    return DONE, turned_q, turned_more
