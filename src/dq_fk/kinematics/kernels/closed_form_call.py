"""One target's every solution in one call, on floats: its input check
(``closed_form_io.unit_target``), the kernel, the FK check of each
solution and every turn (``closed_form_io.every_turn``). A call from
Python costs more than the kernel's work; one call instead of three.
Compiled with the kernel (``closed_form_numba``)."""

import numpy as np

from .closed_form_io import every_turn, unit_target
from .closed_form_kernel import solve

BAD_INPUT, REPAIR, DONE = 0, 1, 2
"""What ``every_solution`` found: a target ``unit_target`` does not take
(``inverse_kinematics.target_poses`` says why), a solution that fails the
FK check (``ClosedForm.all`` repairs it), or the solutions."""


def every_solution(g, dq, slack, farthest, prefer, check_position, check_rotation,
                   lower, upper, respect_limits):
    """``(status, goal (1, 8), q (K, 6), code (K,), errors (K, 2), target
    (K,))`` of the pose ``dq`` (8,): what ``ClosedForm.all`` gives on the
    goal, every turn within ``lower, upper`` if ``respect_limits``. Only
    ``DONE`` comes with the solutions."""
    goal = np.empty((1, 8))
    q = np.empty((8, 6))
    code = np.empty(8, dtype=np.int64)
    errors = np.empty((8, 2))
    target = np.zeros(0, dtype=np.int64)
    if not unit_target(dq, slack, farthest, goal[0]):
        return BAD_INPUT, goal, q, code, errors, target
    count = solve(g, prefer, goal[0], q, code, errors)
    for k in range(count):
        if errors[k, 0] > check_position or errors[k, 1] > check_rotation:
            return REPAIR, goal, q, code, errors, target
    if not respect_limits:
        return DONE, goal, q[:count], code[:count], errors[:count], \
            np.zeros(count, dtype=np.int64)
    values, rows = every_turn(q[:count], lower, upper)
    return DONE, goal, values, code[rows], errors[rows], np.zeros(len(rows), dtype=np.int64)
