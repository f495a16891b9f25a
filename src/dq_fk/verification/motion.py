"""A trajectory as polynomials in time: its derivatives and each joint's travel.

Every trajectory the package plays is piecewise polynomial between its
waypoints or knots: ``JointTrajectory`` moves ``p0 + (p1 - p0) s(u)`` by its
time law (quintic or linear), ``SampledTrajectory`` is a cubic Hermite
spline. ``Motion`` holds those pieces, in the robot's joint order (joints the
trajectory does not name are held), so that the position and its first
three derivatives are exact at any time, not finite differences, and so is
``travel``: how far each joint has moved since the start (the integral of
``|dq/dt|``), which bounds how far anything it carries can have gone.
``steps`` are where the velocity jumps (linear segments meeting, a knot's
arrival and departure differing, a start from rest at speed): there the
acceleration is unbounded. Played in a ``loop``, the end runs into the
start: the velocity steps there by the difference of the two, and
``loop_jump`` is how far the positions jump (zero for a closed loop).
"""

import math

import numpy as np

from ..kinematics.trajectory import SampledTrajectory, held_value

DEGREE = 5
# quintic s = 10 u^3 - 15 u^4 + 6 u^5 and linear s = u, ascending powers of u
_LAWS = {"quintic": np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0]),
         "linear": np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])}
# a velocity step below this (rad/s or m/s) is rounding, not a jump
STEP_TOLERANCE = 1e-9


class Motion:
    """``trajectory`` sampled for the robot's ``joints`` (objects with
    ``name``, ``lower``, ``upper``), as pieces of polynomials."""

    def __init__(self, trajectory, joints, loop=False):
        self.joints, self.loop = list(joints), loop
        names = [j.name for j in self.joints]
        column = {n: i for i, n in enumerate(trajectory.joint_names)}
        times = np.asarray(trajectory.times, dtype=float)
        self.start, self.end = float(times[0]), float(times[-1])
        self.breaks = times
        # pieces (K, DEGREE + 1, n): position coefficients in u in [0, 1]
        given = self._pieces(trajectory)
        coefficients = np.zeros((given.shape[0], DEGREE + 1, len(names)))
        for i, joint in enumerate(self.joints):
            if joint.name in column:
                coefficients[:, :, i] = given[:, :, column[joint.name]]
            else:
                coefficients[:, 0, i] = held_value(joint)
        self.coefficients = coefficients
        first = np.asarray(trajectory.positions, dtype=float)[0]
        self.rest = np.array([first[column[j.name]] if j.name in column else held_value(j)
                              for j in self.joints])
        self.spans = np.diff(times)
        self.monotonic = not isinstance(trajectory, SampledTrajectory)
        self.steps = self._steps()
        self.loop_jump = self.at([self.start])[0] - self.at([self.end])[0] if loop else \
            np.zeros(len(names))
        self._travelled = np.vstack([np.zeros((1, len(names))),
                                     np.cumsum(self._piece_travel(), axis=0)])

    @staticmethod
    def _pieces(trajectory):
        p = np.asarray(trajectory.positions, dtype=float)
        if len(p) == 1:
            return np.zeros((0, DEGREE + 1, p.shape[1]))
        p0, p1 = p[:-1], p[1:]
        if isinstance(trajectory, SampledTrajectory):
            span = np.diff(trajectory.times)[:, None]
            m0 = trajectory.departures[:-1] * span
            m1 = trajectory.arrivals[1:] * span
            out = np.zeros((len(p0), DEGREE + 1, p.shape[1]))
            out[:, 0], out[:, 1] = p0, m0
            out[:, 2] = -3 * p0 - 2 * m0 + 3 * p1 - m1
            out[:, 3] = 2 * p0 + m0 - 2 * p1 + m1
            return out
        law = _LAWS[trajectory.interpolation]
        out = (p1 - p0)[:, None, :] * law[None, :, None]
        out[:, 0] += p0
        return out

    @property
    def duration(self):
        return self.end - self.start

    def piece(self, t):
        """The piece index of each time and ``u`` in it."""
        t = np.asarray(t, dtype=float)
        if not len(self.spans):
            return np.zeros(t.shape, dtype=np.int64), np.zeros(t.shape)
        k = np.clip(np.searchsorted(self.breaks, t, side="right") - 1, 0, len(self.spans) - 1)
        return k, np.clip((t - self.breaks[k]) / self.spans[k], 0.0, 1.0)

    def at(self, t, order=0):
        """The ``order``-th time derivative (0: positions) at times ``t``
        ``(T,)``: ``(T, n)``; zero before the start and after the end for
        ``order`` > 0 (the robot holds)."""
        t = np.asarray(t, dtype=float)
        if not len(self.spans):
            value = np.zeros((t.size, len(self.joints)))
            if order == 0:
                value[:] = self.rest
            return value
        k, u = self.piece(t)
        value = self.at_pieces(k, u, order)
        if order:
            inside = (t >= self.start) & (t <= self.end)
            value[~inside] = 0.0
        return value

    def at_pieces(self, k, u, order=0):
        """As ``at``, inside pieces ``k`` at ``u`` in [0, 1] (the end of a
        piece is its own, where the velocity may step to the next's)."""
        powers = np.arange(DEGREE + 1)
        factor = np.array([math.perm(int(i), order) if i >= order else 0 for i in powers],
                          dtype=float)
        exponent = np.maximum(powers - order, 0)
        basis = factor[None, :] * u[:, None] ** exponent[None, :]
        return np.einsum("td,tdn->tn", basis, self.coefficients[k]) \
            / self.spans[k][:, None] ** order

    def sampled(self, step):
        """``(times, k, u)``: every piece from its start to its end, at
        most ``step`` s apart (the ends of both neighbours at each break)."""
        counts = np.maximum(2, np.ceil(self.spans / step - 1e-9).astype(np.int64) + 1)
        k = np.repeat(np.arange(len(self.spans)), counts)
        first = np.repeat(np.cumsum(counts) - counts, counts)
        u = (np.arange(counts.sum()) - first) / (counts[k] - 1)
        return self.breaks[k] + u * self.spans[k], k, u

    def _steps(self):
        """``[(time, joint index, step)]`` where the velocity jumps."""
        if len(self.spans) < 1:
            return []
        leaving = self.coefficients[:, 1, :] / self.spans[:, None]
        arriving = (np.arange(DEGREE + 1)[None, :, None] * self.coefficients).sum(axis=1) \
            / self.spans[:, None]
        # into the first piece from rest (in a loop: from the last), between
        # pieces, out of the last to rest (in a loop: the same step again)
        rest = arriving[-1:] if self.loop else np.zeros((1, leaving.shape[1]))
        before = np.vstack([rest, arriving])
        after = np.vstack([leaving, rest if not self.loop else leaving[:1]])
        jump = after - before
        if self.loop:
            jump = jump[:-1]
        found = np.argwhere(np.abs(jump) > STEP_TOLERANCE)
        return [(float(self.breaks[k]), int(i), float(jump[k, i])) for k, i in found]

    def _roots(self):
        """``(K, 2, n)``: where, inside each piece, the velocity of a Hermite
        piece (quadratic in ``u``) is zero; NaN where not. Pieces of a time
        law move each joint monotonically and have none."""
        shape = (len(self.spans), 2, len(self.joints))
        if self.monotonic or not len(self.spans):
            return np.full(shape, np.nan)
        c1, c2, c3 = self.coefficients[:, 1], 2 * self.coefficients[:, 2], \
            3 * self.coefficients[:, 3]
        roots = np.full(shape, np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            linear = np.abs(c3) < 1e-300
            disc = c2 * c2 - 4 * c3 * c1
            root = np.sqrt(np.maximum(disc, 0.0))
            # the stable pair of roots of c3 u^2 + c2 u + c1 = 0
            q = -0.5 * (c2 + np.copysign(root, c2))
            first = np.where(linear, -c1 / c2, q / c3)
            second = np.where(linear, np.nan, c1 / q)
            for slot, r in enumerate((first, second)):
                ok = (disc >= 0) & np.isfinite(r) & (r > 0) & (r < 1)
                roots[:, slot] = np.where(ok, r, np.nan)
        return np.sort(roots, axis=1)

    def _within(self, k, u, roots):
        """Travel ``(T, n)`` inside pieces ``k`` from their start to ``u``."""
        n = len(self.joints)
        marks = [np.zeros((len(k), n))]
        for slot in range(roots.shape[1]):
            r = roots[k, slot]
            marks.append(np.where(np.isnan(r) | (r > u[:, None]), np.nan, r))
        marks.append(np.broadcast_to(u[:, None], (len(k), n)))
        total = np.zeros((len(k), n))
        previous = self._value_per_joint(k, marks[0])
        for mark in marks[1:]:
            here = self._value_per_joint(k, np.where(np.isnan(mark), 0.0, mark))
            step = np.abs(here - previous)
            total += np.where(np.isnan(mark), 0.0, step)
            previous = np.where(np.isnan(mark), previous, here)
        return total

    def _value_per_joint(self, k, u):
        """Positions where each joint has its own ``u``: ``u (T, n)``."""
        powers = u[:, None, :] ** np.arange(DEGREE + 1)[None, :, None]
        return (powers * self.coefficients[k]).sum(axis=1)

    def _piece_travel(self):
        if not len(self.spans):
            return np.zeros((0, len(self.joints)))
        self._root_table = self._roots()
        k = np.arange(len(self.spans))
        return self._within(k, np.ones(len(k)), self._root_table)

    def travel(self, t):
        """How far each joint has moved from the start to times ``t``:
        ``(T, n)``, the integral of ``|dq/dt|`` (rad or m)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not len(self.spans):
            return np.zeros((t.size, len(self.joints)))
        k, u = self.piece(np.clip(t, self.start, self.end))
        return self._travelled[k] + self._within(k, u, self._root_table)
