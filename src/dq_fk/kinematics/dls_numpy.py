"""The numpy backend of ``inverse_kinematics``'s search: every array call
over all targets still open, the model's kernel once per iteration.

The fallback where numba is missing or a model too large to compile
(``kernels.dls_numba`` is the compiled search); the same steps, on arrays:
``inverse_kinematics`` says what they are, ``kernels.dls_kernel`` orders
the ``settings`` both take.
"""

import math

import numpy as np

from ..algebra.dual_quaternion import dq_log, dq_quaternion_conjugate, position
from .kernels.dls_kernel import (DAMPING_FLOOR, FIRST_WINDOW, MAX_ITERATIONS, MU_MAX,
                                 MU_MIN, MU_START, PATIENT_AFTER, PATIENT_SIZE,
                                 POSITION_TOLERANCE,
                                 PROGRESS_FACTOR, PROGRESS_STEPS, ROTATION_TOLERANCE,
                                 STALLED_STEP)


def pose_errors(delta):
    """``(e (N, 6), position error (N,), rotation error (N,))`` of the poses
    ``delta = x^* target`` ``(N, 8)`` of targets in tool frames: ``e`` is
    ``2 log(delta)``, linear part first; the position error is the length
    of ``delta``'s translation (the same in either frame)."""
    log = dq_log(delta)
    e = 2.0 * np.concatenate([log[:, 5:8], log[:, 1:4]], axis=1)
    position_error = np.linalg.norm(position(delta), axis=1)
    rotation_error = 2.0 * np.arctan2(np.linalg.norm(delta[:, 1:4], axis=1),
                                      np.abs(delta[:, 0]))
    return e, position_error, rotation_error


def search(problem, goal, first, lower, upper, settings, seeds, draw, backend):
    """``dls_numba.CompiledSearch.search``'s answer, on arrays: a round of
    seeds at a time for the targets still open (``draw(count, 1)``), the
    kernel evaluated by ``backend``."""
    solver = _Solver(problem, goal, lower, upper, settings, backend)
    best = solver.run(np.arange(len(goal)), first.copy(), np.full(len(goal), FIRST_WINDOW))
    tried = np.ones(len(goal), dtype=np.int64)
    for _ in range(seeds - 1):
        open_ = np.flatnonzero(~best.converged)
        if not open_.size:
            break
        # (dls_kernel.window, on arrays)
        patient = (tried[open_] >= PATIENT_AFTER) & (best.size[open_] < PATIENT_SIZE)
        window = np.where(patient, 0, int(settings[PROGRESS_STEPS]))
        tried[open_] += 1
        best.keep_better(open_, solver.run(open_, draw(open_.size, 1)[:, 0], window))
    errors = np.column_stack([best.size, best.position_error, best.rotation_error])
    return best.q, errors, best.converged, tried, solver.iterations


def poses(problem, q, backend):
    """The tool poses ``(N, 8)`` at ``q (N, n)``: the step's ``x^* goal``
    with the identity for a goal, conjugated (``goal delta^*`` loses digits
    when the goal is far)."""
    identity = np.zeros((len(q), 8))
    identity[:, 0] = 1.0
    return dq_quaternion_conjugate(problem.step(np.concatenate([q, identity], axis=1),
                                                backend)[:, :8])


class _State:
    """Per target: ``q``, the target in the tool frame ``delta``, the tool
    Jacobian, the error ``e`` and its size, the position and rotation
    errors, and whether it converged."""

    def __init__(self, q, delta, jacobian, errors, tolerances):
        self.q, self.delta, self.jacobian = q, delta, jacobian
        self.e, self.position_error, self.rotation_error = errors
        self.size = np.einsum("ij,ij->i", self.e, self.e)
        self.converged = (self.position_error <= tolerances[0]) & \
                         (self.rotation_error <= tolerances[1])

    def take(self, rows, other, other_rows=None):
        """Rows ``rows`` of self from ``other`` (its rows ``other_rows``)."""
        other_rows = slice(None) if other_rows is None else other_rows
        for name in ("q", "delta", "jacobian", "e", "position_error",
                     "rotation_error", "size", "converged"):
            getattr(self, name)[rows] = getattr(other, name)[other_rows]

    def keep_better(self, rows, other):
        """Where ``other`` (one row per ``rows``) converged or is closer."""
        better = other.converged | (other.size < self.size[rows])
        self.take(rows[better], other, better)


class _Solver:
    def __init__(self, problem, goal, lower, upper, settings, backend):
        self.problem, self.goal = problem, goal
        self.lower, self.upper = lower, upper
        self.tolerances = (settings[POSITION_TOLERANCE], settings[ROTATION_TOLERANCE])
        self.max_iterations = int(settings[MAX_ITERATIONS])
        self.settings = settings
        self.backend = backend
        self.iterations = 0

    def evaluate(self, rows, q):
        out = self.problem.step(np.concatenate([q, self.goal[rows]], axis=1),
                                self.backend)
        delta = out[:, :8]
        jacobian = out[:, 8:].reshape(len(q), 6, q.shape[1])
        return _State(q, delta, jacobian, pose_errors(delta), self.tolerances)

    def into_limits(self, q):
        """``q`` with each revolute joint beyond a limit turned by a whole
        turn where that brings it within (the same pose), then clipped."""
        for turn in (2 * math.pi, -2 * math.pi):
            turned = q + turn
            fits = self.problem.revolute & ((q < self.lower) | (q > self.upper)) & \
                (turned >= self.lower) & (turned <= self.upper)
            q = np.where(fits, turned, q)
        return np.clip(q, self.lower, self.upper)

    def run(self, rows, q, window):
        """Levenberg-Marquardt from ``q`` for the targets ``rows``, each to
        quarter its error every ``window`` steps (0: no check)."""
        settings = self.settings
        state = self.evaluate(rows, self.into_limits(q))
        mu = np.full(len(rows), settings[MU_START])
        going = np.ones(len(rows), dtype=bool)
        checkpoint = state.size.copy()
        for iteration in range(1, self.max_iterations + 1):
            active = np.flatnonzero(~state.converged & going)
            if not active.size:
                break
            self.iterations += 1
            q, jacobian, e = state.q[active], state.jacobian[active], state.e[active]
            damping = mu[active] * state.size[active] + settings[DAMPING_FLOOR]
            step = _step(jacobian, e, damping)
            # A joint at a limit that the step pushes further out stays there,
            # and the others make up for it: the step again without its column.
            blocked = ((q <= self.lower) & (step < 0)) | ((q >= self.upper) & (step > 0))
            again = np.flatnonzero(blocked.any(axis=1))
            if again.size:
                step[again] = _step(jacobian[again] * ~blocked[again, None, :],
                                    e[again], damping[again])
            trial_q = self.into_limits(q + step)
            trial = self.evaluate(rows[active], trial_q)
            better = trial.converged | (trial.size < state.size[active])
            state.take(active[better], trial, better)
            mu[active[better]] = np.maximum(mu[active[better]] / 10.0, settings[MU_MIN])
            mu[active[~better]] *= 10.0
            stalled = (np.abs(trial_q - q).max(axis=1) < settings[STALLED_STEP]) | \
                (mu[active] > settings[MU_MAX])
            checked = (window[active] > 0) & (iteration % np.maximum(window[active], 1) == 0)
            size = state.size[active]
            stalled |= checked & ~state.converged[active] & \
                (size > settings[PROGRESS_FACTOR] * checkpoint[active])
            checkpoint[active] = np.where(checked, size, checkpoint[active])
            going[active[stalled]] = False
        return state


def _step(jacobian, e, damping):
    """``(J^T J + lambda I)^-1 J^T e``, or the same as ``J^T (J J^T + lambda
    I)^-1 e`` when there are more joints than 6 (the smaller system)."""
    transposed = np.swapaxes(jacobian, 1, 2)
    dof = jacobian.shape[2]
    if dof <= 6:
        normal = transposed @ jacobian + damping[:, None, None] * np.eye(dof)
        return np.linalg.solve(normal, (transposed @ e[:, :, None]))[:, :, 0]
    normal = jacobian @ transposed + damping[:, None, None] * np.eye(6)
    return (transposed @ np.linalg.solve(normal, e[:, :, None]))[:, :, 0]
