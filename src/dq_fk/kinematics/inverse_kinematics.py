"""Inverse kinematics: damped least squares on the dual-quaternion pose error.

The error of a pose ``x`` against the target ``x_d`` is the logarithm of the
pose between them, ``log(x^* x_d)``: a pure dual quaternion, zero exactly
when the poses are equal, and to first order half the tool-frame twist that
carries ``x`` to ``x_d``. So with ``J`` the geometric Jacobian in the tool
frame, ``e = 2 log(x^* x_d)`` (linear part first, like ``J``'s rows) and
``J dq = e`` is the Gauss-Newton step, damped as Levenberg-Marquardt does:

    ``dq = (J^T J + lambda I)^-1 J^T e``, ``lambda = mu |e|^2``, ``mu``
    divided by 10 after a step that lowers ``|e|`` and multiplied by 10
    (the step refused) after one that does not, so every accepted step
    brings the tool closer.

A revolute joint that a step takes beyond a limit is turned by a whole
turn when that brings it within (the same pose), else clipped; a joint at a
limit that the step pushes outwards is held and the step made again without
it. A seed stops when the position error is at most ``position_tolerance``
(m) and the rotation error at most ``rotation_tolerance`` (rad), or when it
stops moving (a minimum of the error that is not the target, or a limit in
the way). Then the next seed starts: ``q0``, then seeded random
configurations within the limits, up to ``seeds`` (200: 30,000 random
reachable LIRL15 targets needed at most 88, a few in 10,000 more than 40).

Each target ends with an honest status, measured at the ``q`` returned:

* ``converged``: within both tolerances and the limits;
* ``limited``: no seed got there within the limits, but without limits one
  does: the target needs a joint beyond its limits;
* ``unreachable``: not even without limits (outside the workspace), by a
  search without limits from as many seeds as the one within them had.

For the last two ``q`` is the closest pose found within the limits, and
``position_error`` and ``rotation_error`` say how far it is. A batch of
targets is solved together, every array call over all targets still open.
"""

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..algebra.checks import as_array, require_finite
from ..algebra.dual_quaternion import (IDENTITY, dq_from_rotation_translation,
                                       dq_log, dq_normalize,
                                       dq_quaternion_conjugate, position)
from ..algebra.errors import InputError, shown

CONVERGED, LIMITED, UNREACHABLE = "converged", "limited", "unreachable"
POSITION_TOLERANCE = 1e-9   # m
ROTATION_TOLERANCE = 1e-9   # rad
SEEDS = 200
MAX_ITERATIONS = 100        # per seed
# The damping is mu |e|^2: large far from the target, vanishing at it, so
# the last steps are Gauss-Newton's (quadratic, even near a singularity).
MU_START = 1e-2
MU_MIN = 1e-6
MU_MAX = 1e12               # no step lowers the error: give up this seed
DAMPING_FLOOR = 1e-14
# A seed whose step moves no joint by this much (rad, m) has stopped: a
# minimum of the error that is not the target, or a limit in the way.
STALLED_STEP = 1e-13
# How far from unit a given target may be and still be taken (normalised):
# enough for poses printed to 7 digits, not for a mistake.
UNIT_SLACK = 1e-6
# Seeds of joints without limits (continuous joints) lie within +-pi.
FREE_RANGE = math.pi
# No robot reaches this far (m): a target farther is a wrong unit or junk,
# and at 1e308 m its arithmetic overflows (NaN errors, numpy warnings).
MAX_TARGET_DISTANCE = 1e9


@dataclass
class Problem:
    """What the solver needs of a model: the joints, their limits, which
    are revolute (``revolute``: bool per joint: their poses repeat every
    2 pi), and ``step(values (N, n + 8), backend) -> (N, 8 + 6 n)``: from
    joint values and a goal pose, the goal in the tool frame ``x^* goal``
    and then the tool-frame geometric Jacobian row by row
    (``jacobians.IK_STEP``)."""

    joint_names: list
    lower: np.ndarray
    upper: np.ndarray
    revolute: np.ndarray
    step: object


@dataclass
class IKResult:
    """The solution of one target (floats, a string) or of a batch (arrays).

    ``q`` joint values (rad, m), ``status`` one of converged, limited,
    unreachable, ``pose`` the tool pose at ``q``, ``position_error`` (m)
    and ``rotation_error`` (rad) from it to the target, ``seeds`` tried (1
    where the closed form solved it) and ``iterations`` made (all targets
    together).
    """

    q: np.ndarray
    status: object
    pose: np.ndarray
    position_error: object
    rotation_error: object
    seeds: object
    iterations: int

    @property
    def success(self):
        """True (or a bool array) where the status is converged."""
        return np.asarray(self.status) == CONVERGED if np.ndim(self.status) \
            else self.status == CONVERGED

    def describe(self):
        """One line about a single target's result."""
        if np.ndim(self.status):
            raise InputError("describe: one target at a time (index the batch)")
        what = {CONVERGED: "converged",
                LIMITED: "reachable only beyond the joint limits",
                UNREACHABLE: "unreachable"}[self.status]
        closest = "" if self.status == CONVERGED else " (closest pose found)"
        return (f"{what}: position error {self.position_error:.3g} m, rotation "
                f"error {self.rotation_error:.3g} rad{closest}, "
                f"{self.seeds} seed(s)")


def target_poses(target, field="target"):
    """``target`` as unit dual quaternions ``(..., 8)``.

    A dual quaternion ``(..., 8)``, or a pair ``(position (..., 3),
    quaternion (..., 4) (w, x, y, z))``; within ``UNIT_SLACK`` of unit, then
    normalised.
    """
    if isinstance(target, tuple) and len(target) == 2:
        translation = require_finite(as_array(target[0], 3, f"{field} position"),
                                     f"{field} position")
        quaternion = require_finite(as_array(target[1], 4, f"{field} quaternion"),
                                    f"{field} quaternion")
        try:
            np.broadcast_shapes(translation.shape[:-1], quaternion.shape[:-1])
        except ValueError:
            raise InputError(f"{field}: {translation.shape[:-1]} position(s) and "
                             f"{quaternion.shape[:-1]} quaternion(s) do not pair "
                             f"up") from None
        norm = np.linalg.norm(quaternion, axis=-1, keepdims=True)
        off = np.abs(norm - 1.0)
        if np.any(off > UNIT_SLACK):
            raise InputError(f"{field} quaternion: not a unit quaternion "
                             f"(norm {float(norm.flat[np.argmax(off)]):.9g})")
        _check_distance(translation, f"{field} position")
        return dq_from_rotation_translation(quaternion / norm, translation)
    dq = require_finite(as_array(target, 8, field), field)
    real, dual = dq[..., :4], dq[..., 4:]
    if np.any(np.abs(np.linalg.norm(real, axis=-1) - 1.0) > UNIT_SLACK) or \
            np.any(np.abs(np.sum(real * dual, axis=-1)) > UNIT_SLACK):
        raise InputError(f"{field}: not a unit dual quaternion (expected a "
                         f"unit real part orthogonal to the dual part)")
    # |t| = 2 |dual| for a unit dual quaternion
    _check_distance(2.0 * dual, field)
    return dq_normalize(dq)


def _check_distance(translation, field):
    # (each coordinate first: the norm of 1e308 m would overflow)
    largest = np.max(np.abs(translation), axis=-1)
    distance = np.where(largest <= MAX_TARGET_DISTANCE,
                        np.linalg.norm(np.minimum(np.abs(translation), MAX_TARGET_DISTANCE),
                                       axis=-1), largest)
    if np.any(distance > MAX_TARGET_DISTANCE):
        raise InputError(f"{field}: {float(np.max(distance)):.3g} m from the base, "
                         f"beyond {MAX_TARGET_DISTANCE:g} m (a wrong unit?)")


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


def solve(problem, target, q0=None, position_tolerance=POSITION_TOLERANCE,
          rotation_tolerance=ROTATION_TOLERANCE, seeds=SEEDS,
          max_iterations=MAX_ITERATIONS, respect_limits=True, seed=0,
          backend=None):
    """Solve ``problem`` for ``target`` (see ``target_poses``): an ``IKResult``.

    ``q0`` ``(n,)`` or one row per target: the first seed, clipped into the
    limits (default: the middle of each joint's limits); ``seeds`` how many
    to try in all; ``seed`` of the random generator of the others;
    ``respect_limits=False`` ignores the limits.
    """
    targets = target_poses(target)
    single = targets.ndim == 1
    goal = targets.reshape(-1, 8)
    count, dof = goal.shape[0], len(problem.joint_names)
    lower, upper = (problem.lower, problem.upper) if respect_limits else \
        (np.full(dof, -np.inf), np.full(dof, np.inf))
    check_options(position_tolerance, rotation_tolerance, seeds, max_iterations)
    start = np.broadcast_to(first_seed(problem, q0, lower, upper, targets.shape[:-1]),
                            (count, dof))
    tolerances = (position_tolerance, rotation_tolerance)
    solver = _Solver(problem, goal, lower, upper, tolerances, max_iterations, backend)
    best = solver.run(np.arange(count), start.copy())
    rng = np.random.default_rng(seed)
    tried = np.ones(count, dtype=int)
    for _ in range(seeds - 1):
        open_ = np.flatnonzero(~best.converged)
        if not open_.size:
            break
        tried[open_] += 1
        best.keep_better(open_, solver.run(open_, _random_seeds(rng, lower, upper,
                                                                open_.size)))
    status = np.where(best.converged, CONVERGED, UNREACHABLE).astype(object)
    open_ = np.flatnonzero(~best.converged)
    if open_.size and respect_limits and np.any(np.isfinite(problem.lower) |
                                                np.isfinite(problem.upper)):
        status[open_[_reachable_without_limits(problem, goal[open_], best.q[open_],
                                               tolerances, max_iterations, rng,
                                               backend, seeds)]] = LIMITED
    # the pose reached, x: the step's x^* goal with the identity for a goal
    # (goal delta^* loses digits when the goal is far)
    identity = np.broadcast_to(IDENTITY, goal.shape)
    reached = dq_quaternion_conjugate(problem.step(
        np.concatenate([best.q, identity], axis=1), backend)[:, :8])
    if single:
        return IKResult(best.q[0].copy(), str(status[0]), reached[0],
                        float(best.position_error[0]), float(best.rotation_error[0]),
                        int(tried[0]), solver.iterations)
    shape = targets.shape[:-1]
    return IKResult(best.q.reshape(shape + (dof,)), status.reshape(shape).astype(str),
                    reached.reshape(shape + (8,)), best.position_error.reshape(shape),
                    best.rotation_error.reshape(shape), tried.reshape(shape),
                    solver.iterations)


def check_options(position_tolerance=POSITION_TOLERANCE,
                  rotation_tolerance=ROTATION_TOLERANCE, seeds=SEEDS,
                  max_iterations=MAX_ITERATIONS):
    """``InputError`` naming the first option that is not as ``solve`` takes it."""
    for name, value in (("seeds", seeds), ("max_iterations", max_iterations)):
        if not isinstance(value, numbers.Integral) or isinstance(value, bool) or \
                value < 1:
            raise InputError(f"{name}: expected a whole number, at least 1, got "
                             f"{shown(value)}")
    for name, value in (("position_tolerance", position_tolerance),
                        ("rotation_tolerance", rotation_tolerance)):
        if not isinstance(value, numbers.Real) or isinstance(value, bool) or \
                not 0 < value < math.inf:
            raise InputError(f"{name}: expected a positive number, got {shown(value)}")


def first_seed(problem, q0, lower, upper, batch_shape):
    """``q0`` (default: the middle of the limits) clipped into them, ``(1 or N, n)``."""
    if q0 is None:
        bounded = np.isfinite(lower) & np.isfinite(upper)
        middle = 0.5 * (np.where(bounded, lower, 0.0) + np.where(bounded, upper, 0.0))
        return np.clip(middle, lower, upper)
    q0 = np.asarray(require_finite(as_array(q0, len(problem.joint_names), "q0"), "q0"))
    if q0.ndim > 1 and q0.shape[:-1] != batch_shape:
        raise InputError(f"q0: expected one row per target {batch_shape}, "
                         f"got {q0.shape}")
    return np.clip(q0.reshape(-1, q0.shape[-1]), lower, upper)


def _random_seeds(rng, lower, upper, count):
    low = np.where(np.isfinite(lower), lower, np.minimum(-FREE_RANGE, upper))
    high = np.where(np.isfinite(upper), upper, np.maximum(FREE_RANGE, lower))
    return rng.uniform(low, high, (count, len(lower)))


def _reachable_without_limits(problem, goal, q, tolerances, max_iterations, rng,
                              backend, seeds):
    """Which of the targets some seed reaches with the limits ignored.

    As many seeds as the search within the limits had, the first the
    closest pose that search found, the others over every revolute joint's
    whole turn (a solution beyond the limits is rarely near a seed within
    them): "unreachable" rests on as much evidence as "not within the
    limits" (with five seeds drawn within the limits, 7 of 300 LIRL15
    targets that needed joints beyond narrowed limits were called
    unreachable)."""
    free = np.full(len(problem.joint_names), np.inf)
    solver = _Solver(problem, goal, -free, free, tolerances, max_iterations, backend)
    turn = np.where(problem.revolute, math.pi, np.nan)
    low = np.where(problem.revolute, -turn, problem.lower)
    high = np.where(problem.revolute, turn, problem.upper)
    reached = solver.run(np.arange(len(goal)), q.copy()).converged
    for _ in range(seeds - 1):
        open_ = np.flatnonzero(~reached)
        if not open_.size:
            break
        trial = solver.run(open_, _random_seeds(rng, low, high, open_.size))
        reached[open_] = trial.converged
    return reached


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
    def __init__(self, problem, goal, lower, upper, tolerances, max_iterations,
                 backend):
        self.problem, self.goal = problem, goal
        self.lower, self.upper = lower, upper
        self.tolerances, self.max_iterations = tolerances, max_iterations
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

    def run(self, rows, q):
        """Levenberg-Marquardt from ``q`` for the targets ``rows``."""
        state = self.evaluate(rows, self.into_limits(q))
        mu = np.full(len(rows), MU_START)
        going = np.ones(len(rows), dtype=bool)
        for _ in range(self.max_iterations):
            active = np.flatnonzero(~state.converged & going)
            if not active.size:
                break
            self.iterations += 1
            q, jacobian, e = state.q[active], state.jacobian[active], state.e[active]
            damping = mu[active] * state.size[active] + DAMPING_FLOOR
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
            mu[active[better]] = np.maximum(mu[active[better]] / 10.0, MU_MIN)
            mu[active[~better]] *= 10.0
            stalled = (np.abs(trial_q - q).max(axis=1) < STALLED_STEP) | \
                (mu[active] > MU_MAX)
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
