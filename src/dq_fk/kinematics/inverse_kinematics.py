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
the way), or when ``|e|^2`` has not fallen to ``PROGRESS_FACTOR`` of itself
within ``PROGRESS_STEPS`` steps (near a solution it falls quadratically:
such a seed is on its way to a minimum that is not the target, where it
would spend most of the search's steps). A target's first seed, ``q0``,
has 20 steps for each quarter (a solution near it is wanted), its seeds
from the 17th on no check once one has come within ``|e|^2 < 1e-2`` of it
(``kernels.dls_kernel.window``). Then the next seed starts:
``q0``, then seeded random configurations within the limits, up to
``seeds`` (200: 5,000 random reachable LIRL15 targets needed at most 43,
as many Panda targets at most 22).

Each target ends with an honest status, measured at the ``q`` returned:

* ``converged``: within both tolerances and the limits;
* ``limited``: no seed got there within the limits, but without limits one
  does: the target needs a joint beyond its limits;
* ``unreachable``: not even without limits (outside the workspace), by a
  search without limits from as many seeds as the one within them had.

For the last two ``q`` is the closest pose found within the limits, and
``position_error`` and ``rotation_error`` say how far it is.

The numba backend runs the whole search compiled (``kernels.dls_numba``:
every seed and iteration of a batch in a few compiled calls, on every
core); the numpy backend (``dls_numpy``) solves a batch together, every
array call over all targets still open, and is the fallback. Both take the
same steps; the random seeds after ``q0`` come from the same generator but
in another order (the compiled search draws them in blocks), so the two
may land on different solutions of one target.
"""

import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..algebra.backend import check_backend
from ..algebra.checks import as_array, require_finite
from ..algebra.dual_quaternion import dq_from_rotation_translation, dq_normalize
from ..algebra.errors import InputError, shown
from . import dls_numpy
from .dls_numpy import pose_errors  # noqa: F401  (the library's name for it)
from .kernels.dls_kernel import POSITION, ROTATION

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
# A seed stops if its |e|^2 has not fallen to a quarter within 5 steps:
# of 5,000 random LIRL15 and Panda targets none was lost, a batch took a
# third less CPU time, an unreachable target was given up on 3 to 5 times
# sooner.
PROGRESS_STEPS, PROGRESS_FACTOR = 5, 0.25
# How far from unit a given target may be and still be taken (normalised):
# enough for poses printed to 7 digits, not for a mistake.
UNIT_SLACK = 1e-6
# Seeds of joints without limits (continuous joints) lie within +-pi.
FREE_RANGE = math.pi
# No robot reaches this far (m): a target farther is a wrong unit or junk,
# and at 1e308 m its arithmetic overflows (NaN errors, numpy warnings).
MAX_TARGET_DISTANCE = 1e9
SINGLE_KEPT = 16            # option sets a problem keeps its one-target solver for


@dataclass
class Problem:
    """What the solver needs of a model: the joints, their limits, which
    are revolute (``revolute``: bool per joint: their poses repeat every
    2 pi), ``step(values (N, n + 8), backend) -> (N, 8 + 6 n)``: from
    joint values and a goal pose, the goal in the tool frame ``x^* goal``
    and then the tool-frame geometric Jacobian row by row
    (``jacobians.IK_STEP``), and ``search()``: the same kernel's compiled
    search (``kernels.dls_numba.CompiledSearch``), or None where numba
    does not compile it."""

    joint_names: list
    lower: np.ndarray
    upper: np.ndarray
    revolute: np.ndarray
    step: object
    search: object

    def __post_init__(self):
        # Read-only: a model keeps its problem, and hands it out.
        self.lower, self.upper = (_read_only(np.array(v, dtype=float))
                                  for v in (self.lower, self.upper))
        self.revolute = _read_only(np.array(self.revolute, dtype=bool))
        self._single = {}

    @functools.cached_property
    def middle(self):
        """``first_seed`` without ``q0``: the middle of the limits, made once."""
        return _read_only(first_seed(self, None, self.lower, self.upper, None))

    def single(self, respect_limits, position_tolerance, rotation_tolerance,
               max_iterations):
        """The compiled ``one(target, q0)`` of ``dls_numba.CompiledSearch.
        single`` with these options, made once per options (binding them
        costs more than the solve from a nearby seed); None where numba
        does not compile the search."""
        key = (respect_limits, position_tolerance, rotation_tolerance, max_iterations)
        one = self._single.get(key, False)
        if one is False:
            compiled = self.search()
            one = None if compiled is None else compiled.single(
                *_limits(self, respect_limits), self.revolute,
                _settings(position_tolerance, rotation_tolerance, max_iterations),
                UNIT_SLACK, MAX_TARGET_DISTANCE)
            if len(self._single) >= SINGLE_KEPT:
                self._single.clear()
            self._single[key] = one
        return one


def _read_only(array):
    array.setflags(write=False)
    return array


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
    check_options(position_tolerance, rotation_tolerance, seeds, max_iterations)
    backend = check_backend(backend)
    if backend == "numba" and type(target) is np.ndarray and target.shape == (8,) and \
            type(q0) is np.ndarray and q0.ndim == 1 and q0.dtype == np.float64 and \
            target.dtype == np.float64:
        # One target from one seed (the teleop's case): all in one compiled
        # call where that converges; else the search below, from the start.
        one = problem.single(respect_limits, position_tolerance, rotation_tolerance,
                             max_iterations)
        quick = None if one is None else one(target, q0)
        if quick is not None:
            out, steps = quick
            dof = q0.shape[0]
            return IKResult(out[:dof], CONVERGED, out[dof + 3:dof + 11],
                            float(out[dof + POSITION]), float(out[dof + ROTATION]), 1, steps)
    dof = len(problem.joint_names)
    lower, upper = _limits(problem, respect_limits)
    settings = _settings(position_tolerance, rotation_tolerance, max_iterations)
    compiled = problem.search() if backend == "numba" else None
    targets = target_poses(target)
    single = targets.ndim == 1
    goal = targets.reshape(-1, 8)
    count = goal.shape[0]
    start = np.broadcast_to(first_seed(problem, q0, lower, upper, targets.shape[:-1]),
                            (count, dof))
    search, poses = _backend(problem, backend, compiled)
    generator = _generator(seed)
    q, errors, converged, tried, iterations = search(
        goal, start, lower, upper, settings, seeds, _sampler(generator, lower, upper))
    status = np.where(converged, CONVERGED, UNREACHABLE).astype(object)
    open_ = np.flatnonzero(~converged)
    if open_.size and respect_limits and np.any(np.isfinite(problem.lower) |
                                                np.isfinite(problem.upper)):
        status[open_[_reachable_without_limits(problem, search, goal[open_], q[open_],
                                               settings, generator, seeds)]] = LIMITED
    reached = poses(q)
    position_error, rotation_error = errors[:, POSITION], errors[:, ROTATION]
    if single:
        return IKResult(q[0].copy(), str(status[0]), reached[0],
                        float(position_error[0]), float(rotation_error[0]),
                        int(tried[0]), iterations)
    shape = targets.shape[:-1]
    return IKResult(q.reshape(shape + (dof,)), status.reshape(shape).astype(str),
                    reached.reshape(shape + (8,)), position_error.reshape(shape),
                    rotation_error.reshape(shape), tried.reshape(shape), iterations)


def _limits(problem, respect_limits):
    """``(lower, upper)``: the problem's, or none (infinite) at all."""
    if respect_limits:
        return problem.lower, problem.upper
    free = _read_only(np.full(len(problem.joint_names), np.inf))
    return -free, free


@functools.lru_cache(maxsize=64)
def _settings(position_tolerance, rotation_tolerance, max_iterations):
    """The search's numbers in the order of ``kernels.dls_kernel``'s names
    (kept: making the array costs a tenth of a solve from a nearby seed)."""
    return _read_only(np.array([position_tolerance, rotation_tolerance, max_iterations,
                                MU_START, MU_MIN, MU_MAX, DAMPING_FLOOR, STALLED_STEP,
                                PROGRESS_STEPS, PROGRESS_FACTOR],
                               dtype=float))


def _backend(problem, backend, compiled):
    """``(search, poses)``: the ``compiled`` search (None: the numpy one,
    the kernel evaluated by ``backend``), ``dls_numba.CompiledSearch``'s
    signatures with the joints' kinds bound."""
    if compiled is None:
        return ((lambda *args: dls_numpy.search(problem, *args, backend)),
                lambda q: dls_numpy.poses(problem, q, backend))
    return ((lambda goal, first, lower, upper, *rest: compiled.search(
        goal, first, lower, upper, problem.revolute, *rest)), compiled.poses)


def check_options(position_tolerance=POSITION_TOLERANCE,
                  rotation_tolerance=ROTATION_TOLERANCE, seeds=SEEDS,
                  max_iterations=MAX_ITERATIONS):
    """``InputError`` naming the first option that is not as ``solve`` takes it."""
    # (plain ints and floats first: the abstract classes' checks cost more
    # than the compiled solve from a nearby seed)
    for name, value in (("seeds", seeds), ("max_iterations", max_iterations)):
        if not (type(value) is int and value >= 1) and (
                not isinstance(value, numbers.Integral) or isinstance(value, bool) or
                value < 1):
            raise InputError(f"{name}: expected a whole number, at least 1, got "
                             f"{shown(value)}")
    for name, value in (("position_tolerance", position_tolerance),
                        ("rotation_tolerance", rotation_tolerance)):
        if not (type(value) is float and 0 < value < math.inf) and (
                not isinstance(value, numbers.Real) or isinstance(value, bool) or
                not 0 < value < math.inf):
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
    return clipped(q0, lower, upper)


def clipped(q0, lower, upper):
    """The rows ``(1 or N, n)`` of a checked ``q0`` clipped into the limits
    (``np.clip``'s numbers in half its time: a solve is some 10 us)."""
    return np.minimum(np.maximum(q0.reshape(-1, q0.shape[-1]), lower), upper)


def _generator(seed):
    """``generator()``: ``np.random.default_rng(seed)``, made when first
    asked (it costs more than a solve from a nearby seed, which needs none)."""
    made = []

    def generator():
        if not made:
            made.append(np.random.default_rng(seed))
        return made[0]
    return generator


def _sampler(generator, lower, upper):
    """``draw(count, block)``: ``(count, block, n)`` seeds uniform within the
    limits (joints without limits within ``FREE_RANGE``)."""
    low = np.where(np.isfinite(lower), lower, np.minimum(-FREE_RANGE, upper))
    high = np.where(np.isfinite(upper), upper, np.maximum(FREE_RANGE, lower))
    return lambda count, block: generator().uniform(low, high, (count, block, len(lower)))


def _reachable_without_limits(problem, search, goal, q, settings, generator, seeds):
    """Which of the targets some seed reaches with the limits ignored.

    As many seeds as the search within the limits had, the first the
    closest pose that search found, the others over every revolute joint's
    whole turn (a solution beyond the limits is rarely near a seed within
    them): "unreachable" rests on as much evidence as "not within the
    limits" (with five seeds drawn within the limits, 7 of 300 LIRL15
    targets that needed joints beyond narrowed limits were called
    unreachable)."""
    free = np.full(len(problem.joint_names), np.inf)
    turn = np.where(problem.revolute, math.pi, np.nan)
    low = np.where(problem.revolute, -turn, problem.lower)
    high = np.where(problem.revolute, turn, problem.upper)
    return search(goal, q, -free, free, settings, seeds,
                  _sampler(generator, low, high))[2]
