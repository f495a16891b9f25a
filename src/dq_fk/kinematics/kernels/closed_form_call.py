"""What ``ClosedForm`` does around the kernel, in compiled calls: the
kernel's up to 8 solutions a target gathered into one list, checked
(their FK errors) and turned (every turn within the limits), and one
target's whole call (input check, kernel, the rest). A call from Python
costs more than the kernel's work on one target: one call instead of
several, and no numpy indexing between them. Compiled with the kernel
(``closed_form_numba``)."""

import numpy as np

from .closed_form_io import every_turn, unit_target
from .closed_form_kernel import solve

BAD_INPUT, REPAIR, DONE = 0, 1, 2
"""What ``every_solution`` found: a target ``unit_target`` does not take
(``inverse_kinematics.target_poses`` says why), a solution that fails the
FK check (``ClosedForm.all`` repairs it), or the solutions."""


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


def every_solution(g, dq, slack, farthest, prefer, check_position, check_rotation,
                   lower, upper, respect_limits):
    """``(status, goal (1, 8), q, code, errors, target)`` of the pose ``dq``
    (8,): what ``ClosedForm.all`` gives on the goal (``gathered``), when
    the status is ``DONE``."""
    goal = np.empty((1, 8))
    q = np.empty((1, 8, 6))
    code = np.empty((1, 8), dtype=np.int64)
    errors = np.empty((1, 8, 2))
    count = np.zeros(1, dtype=np.int64)
    taken = unit_target(dq, slack, farthest, goal[0])
    if taken:
        count[0] = solve(g, prefer, goal[0], q[0], code[0], errors[0])
    passed, out_q, out_code, out_errors, target = gathered(
        q, code, errors, count, check_position, check_rotation, lower, upper,
        respect_limits)
    status = BAD_INPUT if not taken else DONE if passed else REPAIR
    return status, goal, out_q, out_code, out_errors, target
