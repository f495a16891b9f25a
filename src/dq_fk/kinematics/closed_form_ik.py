"""Every inverse-kinematics solution of an arm with a closed form.

``ClosedForm(chain)`` holds what ``closed_form_arms`` read from the table;
``all(targets)`` runs the kernel (``kernels.closed_form_kernel``, compiled
when the numba backend runs) on every target: up to 8 solutions each, one
per shoulder, elbow and wrist, with the joint values in ``(-pi, pi]``. Each
is checked by the table's forward kinematics: position within
``CHECK_POSITION`` and rotation within ``CHECK_ROTATION`` of the target, or
it is repaired (a few damped least-squares steps from it, checked again)
or dropped. Then every turn of every joint that fits its limits is added
(``closed_form_io.every_turn``): a joint with a range beyond +-pi gives one
solution per turn. A batch (``closed_form_batch``) writes each target's
solutions as the kernel solves it, chunk by chunk on every core, then lists
them in one; ``every(target)`` on one float target makes one compiled
call of all of it, its input check included (``every_solution``):
``chain.ik_all(dq)``'s path; ``solve`` (``chain.ik``) on one, one call
that also chooses (``nearest_solution``).

At a singularity with infinitely many solutions (joint 1 free with the
wrist centre on its axis, joints 4 and 6 in line) the free joint takes the
value preferred (``q0``'s, else 0) and one solution is returned; where two
branches meet (the elbow stretched) they are one solution. Such solutions
are marked (``arm_configurations.SINGULAR``). No solution holds NaN.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..algebra.backend import cached_default, check_backend
from ..algebra.dual_quaternion import dq_multiply, dq_quaternion_conjugate
from . import arm_configurations, closed_form_arms, closed_form_batch, inverse_kinematics
from .arm_configurations import Configuration
from .kernels import closed_form_call, closed_form_io
from .kernels import closed_form_kernel as kernel

CHECK_POSITION = 1e-12   # m
CHECK_ROTATION = 1e-12   # rad
REPAIR_TOLERANCE = 2e-13  # m and rad, what a repair aims at (then checked)
TIE = closed_form_call.TIE  # rad: nearer by less is rounding, not nearer (nearest)
PARALLEL_MIN = closed_form_batch.PARALLEL_MIN
# What ``inverse_kinematics.solve`` takes besides those ``solve`` names.
NUMERICAL_OPTIONS = ("position_tolerance", "rotation_tolerance", "seeds",
                     "max_iterations", "seed")
ANY_CONFIGURATION = arm_configurations.bits_of({})   # (made once: ~0.2 us a call)
ndarray, FLOAT = np.ndarray, np.dtype(np.float64)   # (``dtype is``: ~60 ns under ``==``)
DONE = closed_form_call.DONE


def _floats(array, n):
    """Is ``array`` a contiguous float array ``(n,)`` (as compiled code takes it)?"""
    return type(array) is ndarray and array.strides == (8,) and array.shape == (n,) and \
        array.dtype is FLOAT


@dataclass(frozen=True)
class IKSolution:
    """One solution: ``q`` (rad), its ``configuration``, the ``singular``
    names (shoulder, elbow, wrist) it is within ``SINGULAR`` of, and its
    forward kinematics' ``position_error`` (m) and ``rotation_error`` (rad)
    from the target."""

    q: np.ndarray
    configuration: Configuration
    singular: tuple
    position_error: float
    rotation_error: float


class IKSolutions:
    """The solutions of one target or a batch: arrays over all solutions,
    ``target`` the index of the target each solves (0 for one target).
    Iterating (or indexing) gives ``IKSolution``s (a slice, a list of
    them); ``for_target(i)`` the solutions of target ``i``. ``columns``:
    where in a row of ``q`` the arm's six joints are (a URDF tree's
    solutions hold its other joints too), for the configuration's turns."""

    _code = _target = None   # (made when first read; ``ClosedForm.every`` sets the rest)
    targets, columns = 1, slice(None)

    def __init__(self, q, code, errors, target, count, columns=slice(None)):
        self.q, self._code, self._errors, self._target = q, code, errors, target
        self.targets, self.columns = count, columns

    @property
    def position_error(self):
        return self._errors[:, 0]

    @property
    def rotation_error(self):
        return self._errors[:, 1]

    @property
    def code(self):
        if self._code is None:
            self._code = self._errors[:, closed_form_call.CODE].astype(np.int64)
        return self._code

    @property
    def target(self):
        if self._target is None:
            self._target = self._errors[:, closed_form_call.TARGET].astype(np.int64)
        return self._target

    def __len__(self):
        return len(self.q)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(len(self))[index]]
        q = self.q[index]
        turns = arm_configurations.turns_of(q[self.columns])
        return IKSolution(q.copy(), Configuration.of_code(int(self.code[index]), turns),
                          arm_configurations.singular_names(int(self.code[index])),
                          float(self.position_error[index]),
                          float(self.rotation_error[index]))

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def for_target(self, index):
        rows = self.target == index
        return IKSolutions(self.q[rows], self.code[rows],
                           np.column_stack([self.position_error[rows],
                                            self.rotation_error[rows]]),
                           np.zeros(int(rows.sum()), dtype=int), 1, self.columns)


class ClosedForm:
    """The closed-form solver of a chain (``closed_form_arms.recognise``)."""

    def __init__(self, chain):
        self.kind, self.geometry = closed_form_arms.recognise(chain)
        self.chain = chain
        self.lower, self.upper = chain.lower_limits, chain.upper_limits
        self.unlimited = np.flatnonzero(np.isinf(self.lower) & np.isinf(self.upper))
        self._modules = {}   # module -> backend -> the module that runs
        self._one_calls = {}   # module as ``_run`` gives it -> ``every``'s call
        problem = chain.ik_problem()   # (its seed without q0, as ``solve`` takes it)
        # by ``not respect_limits``: the seed, every_solution's data (no limits: no turns)
        limits = ((problem.lower, problem.upper), (np.full(6, -np.inf), np.full(6, np.inf)))
        self._middle = tuple(inverse_kinematics.first_seed(problem, None, *pair, ())
                             for pair in limits)
        self._one_target = tuple(np.concatenate([self.geometry, *pair, [
            inverse_kinematics.UNIT_SLACK, inverse_kinematics.MAX_TARGET_DISTANCE,
            CHECK_POSITION, CHECK_ROTATION]]) for pair in limits)
        self._no_preference = np.zeros(6)   # (the free angles' 0, made once)

    def _run(self, backend, module=kernel):
        """``module`` as ``backend`` runs it: compiled for numba, else as
        written (kept: on a call of microseconds finding it costs one)."""
        name = cached_default() if backend is None else backend
        try:
            return self._modules[module][name]
        except (KeyError, TypeError):   # (a name first seen: checked then, once)
            if check_backend(backend) == "numba":
                from .kernels.closed_form_numba import compiled  # (numba only then)
                self._modules.setdefault(module, {})[name] = compiled()
            else:
                self._modules.setdefault(module, {})[name] = module
        return self._modules[module][name]

    def goal(self, target, backend=None):
        """``target`` as unit dual quaternions ``(N, 8)``, and the shape of
        the batch (``()`` for one) (``inverse_kinematics.target_poses``; a
        float array ``(..., 8)`` by ``closed_form_io.unit_targets``, faster,
        unless it finds a row that function is to say what is wrong with)."""
        if type(target) is np.ndarray and target.dtype == np.float64 and \
                target.ndim and target.shape[-1] == 8:
            rows = np.ascontiguousarray(target.reshape(-1, 8))
            out = np.empty(rows.shape)
            if self._run(backend, closed_form_io).unit_targets(
                    rows, inverse_kinematics.UNIT_SLACK,
                    inverse_kinematics.MAX_TARGET_DISTANCE, out):
                return out, target.shape[:-1]
        targets = inverse_kinematics.target_poses(target)
        return targets.reshape(-1, 8), targets.shape[:-1]

    def all(self, goal, prefer=None, respect_limits=True, backend=None):
        """``IKSolutions`` of the targets ``goal (N, 8)``: every solution
        within the limits and every turn of it (``respect_limits=False``:
        the solutions in ``(-pi, pi]`` alone), ``closed_form_batch``."""
        prefer = np.zeros((len(goal), 6)) if prefer is None else \
            np.ascontiguousarray(np.broadcast_to(prefer, (len(goal), 6)), dtype=float)
        call = self._run(backend, closed_form_call)
        goal = np.ascontiguousarray(goal)
        compiled = call is not closed_form_call
        checks = CHECK_POSITION, CHECK_ROTATION
        found = closed_form_batch.every_solution(call, compiled, self.geometry, goal, prefer,
                                                 checks, self.lower, self.upper,
                                                 respect_limits)
        if found is not None:
            return IKSolutions(*found, len(goal))
        # (a solution failed the check: every solution, those beyond the
        # limits too, repaired, checked again, then turned)
        q, code, errors, target = closed_form_batch.every_solution(
            call, compiled, self.geometry, goal, prefer, (math.inf, math.inf), self.lower,
            self.upper, False)
        failed = np.flatnonzero((errors[:, 0] > CHECK_POSITION) |
                                (errors[:, 1] > CHECK_ROTATION))
        q[failed], errors[failed] = self._repair(goal[target[failed]], q[failed], backend)
        good = (errors[:, 0] <= CHECK_POSITION) & (errors[:, 1] <= CHECK_ROTATION)
        q, code, errors, target = q[good], code[good], errors[good], target[good]
        if respect_limits:
            q, rows = self._run(backend, closed_form_io).every_turn(q, self.lower, self.upper)
            code, errors, target = code[rows], errors[rows], target[rows]
        return IKSolutions(q, code, errors, target, len(goal))

    def every(self, target, prefer=None, respect_limits=True, backend=None):
        """``all(goal(target)[0], prefer, respect_limits)``; one float array ``(8,)``,
        ``prefer`` None or ``(6,)``: one compiled call, unless a solution needs repair."""
        # (the types ``_one_call``'s entry takes, checked here: it does not)
        if _floats(target, 8) and (prefer is None or _floats(prefer, 6)):
            status, rows = self._one_call(backend)(
                self._one_target[not respect_limits], target,
                self._no_preference if prefer is None else prefer)
            if status == DONE:
                # (the class's defaults, no ``__init__``; ``rows[1]``: errors, codes
                # and targets, made integers when first read)
                one = IKSolutions.__new__(IKSolutions)
                one.q, one._errors = rows[0], rows[1]
                return one
        return self.all(self.goal(target, backend)[0], prefer, respect_limits, backend)

    def _one_call(self, backend):
        """``closed_form_call.every_solution`` as ``backend`` runs it; for
        numba its compiled code for three contiguous float arrays, called
        without numba's dispatcher (which types each argument: 150 to 200
        ns of LIRL15's ~2.7 us call)."""
        module = self._run(backend, closed_form_call)
        try:
            return self._one_calls[module]
        except KeyError:   # (first seen)
            if module is closed_form_call:
                self._one_calls[module] = module.every_solution
            else:
                from .kernels.closed_form_numba import entry_point   # (numba only then)
                self._one_calls[module] = entry_point(module.every_solution, 3)
        return self._one_calls[module]

    def nearest_one(self, target, q0, asked, respect_limits, backend):
        """``solve``'s answer on one float pose ``(8,)``, ``q0`` None or ``(6,)``, in
        one compiled call (``closed_form_call.nearest_solution``) if it finds a
        solution in ``asked`` (``arm_configurations.bits_of``); else None."""
        q = np.empty(6)
        status, position, rotation = self._run(backend, closed_form_call).nearest_solution(
            self._one_target[not respect_limits], target,
            self._middle[not respect_limits] if q0 is None else q0, asked, q)
        if status != closed_form_call.DONE:
            return None
        return inverse_kinematics.IKResult(q, inverse_kinematics.CONVERGED,
                                           self.chain.fk(q, backend=backend),
                                           float(position), float(rotation), 1, 0)

    def _repair(self, goal, q, backend):
        """``q`` moved onto ``goal`` by damped least squares, and the errors."""
        result = inverse_kinematics.solve(
            self.chain.ik_problem(), goal, q, position_tolerance=REPAIR_TOLERANCE,
            rotation_tolerance=REPAIR_TOLERANCE, seeds=1, respect_limits=False,
            backend=backend)
        reached = self.chain.fk(result.q, backend=backend)
        _, position, rotation = inverse_kinematics.pose_errors(
            dq_multiply(dq_quaternion_conjugate(reached), goal))
        wrapped = result.q - 2 * math.pi * arm_configurations.turns_of(result.q)
        return wrapped, np.column_stack([position, rotation])


def routes(closed_form, options):
    """Does ``chain.ik`` with these ``options`` go to the closed form? Not
    when the caller asks for seeds (a search from ``q0``: the program
    sampler's knots follow the knot before this way) or for tolerances
    finer than the check's."""
    return closed_form is not None and (not options or "seeds" not in options and
        options.get("position_tolerance", CHECK_POSITION) >= CHECK_POSITION and
        options.get("rotation_tolerance", CHECK_ROTATION) >= CHECK_ROTATION)


def solve(closed_form, target, q0=None, configuration=None, respect_limits=True,
          backend=None, **options):
    """``chain.ik`` by the closed form: an ``IKResult``, per target the
    solution nearest ``q0`` (Euclidean, in joint space; default: the middle
    of the limits) of those in ``configuration`` (any labels of
    ``arm_configurations.wanted``; default: all).

    A target without such a solution within the limits: with a
    configuration, ``limited`` (that configuration reaches it beyond the
    limits) or ``unreachable`` (it does not), ``q`` then the first seed;
    without, the numerical search decides (``inverse_kinematics.solve``
    with ``options``), as for any other model.
    """
    if options:
        unknown = sorted(set(options) - set(NUMERICAL_OPTIONS))
        if unknown:
            raise TypeError(f"ik() got an unexpected keyword argument {unknown[0]!r}")
        inverse_kinematics.check_options(**{k: v for k, v in options.items()
                                            if k != "seed"})
    asked = {} if configuration is None else arm_configurations.wanted(configuration, 6)
    if type(target) is ndarray and target.shape == (8,) and target.dtype is FLOAT and (
            q0 is None or type(q0) is ndarray and q0.shape == (6,) and q0.dtype is FLOAT):
        # (one pose in one compiled call: the rest below is for a batch, or
        # for a pose without a solution in ``asked`` or with bad input)
        found = closed_form.nearest_one(target, q0, arm_configurations.bits_of(asked) if asked
                                        else ANY_CONFIGURATION, respect_limits, backend)
        if found is not None:
            return found
    problem = closed_form.chain.ik_problem()
    goal, shape = closed_form.goal(target, backend)
    lower, upper = (problem.lower, problem.upper) if respect_limits else \
        (np.full(6, -np.inf), np.full(6, np.inf))
    start = np.broadcast_to(inverse_kinematics.first_seed(
        problem, q0, lower, upper, shape), (len(goal), 6))
    solutions = closed_form.all(goal, start, respect_limits, backend)
    chosen = nearest(solutions, start, asked)
    found = chosen >= 0
    q = start.copy()
    q[found] = solutions.q[chosen[found]]
    status = np.where(found, inverse_kinematics.CONVERGED, "").astype(object)
    seeds, iterations = np.ones(len(goal), dtype=int), 0
    # (the errors of a solution are its FK check's)
    errors = np.zeros((len(goal), 2))
    errors[found] = np.column_stack([solutions.position_error, solutions.rotation_error]
                                    )[chosen[found]]
    reached = closed_form.chain.fk(q, backend=backend)
    missing = np.flatnonzero(~found)
    if missing.size and asked:
        free = closed_form.all(goal[missing], start[missing], False, backend)
        beyond = nearest(free, start[missing], {k: v for k, v in asked.items()
                                                if k != "turns"}) >= 0
        status[missing] = np.where(beyond, inverse_kinematics.LIMITED,
                                   inverse_kinematics.UNREACHABLE)
        _, *off = inverse_kinematics.pose_errors(
            dq_multiply(dq_quaternion_conjugate(reached[missing]), goal[missing]))
        errors[missing] = np.column_stack(off)
    elif missing.size:
        numeric = inverse_kinematics.solve(problem, goal[missing], start[missing],
                                           respect_limits=respect_limits,
                                           backend=backend, **options)
        q[missing], status[missing], reached[missing] = numeric.q, numeric.status, \
            numeric.pose
        errors[missing] = np.column_stack([numeric.position_error, numeric.rotation_error])
        seeds[missing], iterations = numeric.seeds, numeric.iterations
    position, rotation = errors[:, 0], errors[:, 1]
    if shape == ():
        return inverse_kinematics.IKResult(q[0], str(status[0]), reached[0],
                                           float(position[0]), float(rotation[0]),
                                           int(seeds[0]), iterations)
    return inverse_kinematics.IKResult(q.reshape(shape + (6,)),
                                       status.reshape(shape).astype(str),
                                       reached.reshape(shape + (8,)),
                                       position.reshape(shape), rotation.reshape(shape),
                                       seeds.reshape(shape), iterations)


def nearest(solutions, start, asked):
    """Per target the index into ``solutions`` of the one nearest its row
    of ``start`` among those with the labels ``asked``; -1 where none.
    Solutions within ``TIE`` of the nearest count as equally near, and of
    those the one with the largest sum of joint values is taken: a half
    turn from 0 (a wrist flipped from straight) goes to +pi whatever sign
    the rounding of 0 had, so two models of one arm agree."""
    fits = np.ones(len(solutions), dtype=bool)
    for name, value in asked.items():
        if name == "turns":
            fits &= np.all(arm_configurations.turns_of(solutions.q) == value, axis=1)
        else:
            bit = arm_configurations.BITS[name]
            fits &= (solutions.code & bit != 0) == (value != arm_configurations.CHOICES[name][0])
    rows = np.flatnonzero(fits)
    targets = solutions.target[rows]
    distance = np.linalg.norm(solutions.q[rows] - start[targets], axis=1)
    least = np.full(len(start), np.inf)
    np.minimum.at(least, targets, distance)
    tied = distance <= least[targets] + TIE
    order = rows[np.lexsort((np.where(tied, -solutions.q[rows].sum(axis=1), distance),
                             ~tied, targets))]
    chosen = np.full(len(start), -1)
    first = np.unique(solutions.target[order], return_index=True)
    chosen[first[0]] = order[first[1]]
    return chosen
