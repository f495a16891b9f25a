"""The fastest timing of one stretch of a sampled path within joint velocity
and acceleration limits, by TOPP-RA (``toppra``, PyPI).

The path is the played curve itself: ``HermitePath`` gives toppra the cubic
Hermite pieces between a ``SampledTrajectory``'s knots, with the knots'
times as the path parameter ``s``. toppra finds the path speed ``ds/dt``
at the knots from rest to rest, the path acceleration constant between
them; a grid point is added where the motion switches from its hardest
acceleration to its hardest braking inside an interval (``_switches``).
The result is again knots for cubic Hermite playback, ``KNOTS_BETWEEN``
per interval of the path's: the joint values ``q(s)``, exactly on the
untimed curve, and the velocities ``q'(s) ds/dt`` at their times.

toppra holds the limits at the grid points; the played cubics can pass
them a little in between. ``fastest`` therefore measures the played
motion's largest velocity and acceleration (exactly: per interval the
velocity is a quadratic, the acceleration a line) and stretches time by the
one factor that brings the worst of them onto its limit: slowing by ``c``
divides velocities by ``c`` and accelerations by ``c^2``, and a cubic
Hermite of stretched knots is the stretched cubic. ``scale`` (0 to 1]
slows the result by exactly ``1 / scale``: the fastest motion within
``scale`` times the velocity limits and ``scale^2`` times the acceleration
limits. Jerk limits are not taken into account.
"""

import logging

import numpy as np
import toppra.algorithm
import toppra.constraint
from toppra.interpolator import AbstractGeometricPath

# Knots of the result per grid interval: the played cubics follow the
# retimed motion to the fourth power of their spacing, within 3e-10 m on
# LIRL15's pick and place at 8 (2.9e-7 m at 1).
KNOTS_BETWEEN = 8
# A switch from accelerating to braking this near a grid point (as a
# fraction of the interval) stays on it: the played cubics' accelerations
# lose precision on shorter intervals.
SPLIT_FROM = 0.01

# toppra logs each parametrization at INFO and a failure as a warning; the
# caller reports a failure instead.
logging.getLogger("toppra").setLevel(logging.ERROR)


class HermitePath(AbstractGeometricPath):
    """Knots ``times (K,)``, ``positions (K, n)``, velocities leaving
    (``departures``) and arriving at (``arrivals``) each knot, as toppra's
    geometric path: ``path(s, order)`` gives ``q``, ``dq/ds`` or
    ``d2q/ds2`` at ``s`` (a knot's own piece is the one leaving it)."""

    def __init__(self, times, positions, departures, arrivals):
        self.times = np.asarray(times, dtype=float)
        self.positions = np.asarray(positions, dtype=float)
        self.departures = np.asarray(departures, dtype=float)
        self.arrivals = np.asarray(arrivals, dtype=float)

    @property
    def dof(self):
        return self.positions.shape[1]

    @property
    def path_interval(self):
        return np.array([self.times[0], self.times[-1]])

    def __call__(self, s, order=0):
        s = np.asarray(s, dtype=float)
        k = np.clip(np.searchsorted(self.times, s, side="right") - 1,
                    0, len(self.times) - 2)
        h = (self.times[k + 1] - self.times[k])[..., None]
        u = ((s - self.times[k])[..., None]) / h
        p0, p1 = self.positions[k], self.positions[k + 1]
        m0, m1 = self.departures[k] * h, self.arrivals[k + 1] * h
        if order == 0:
            return ((2 * u ** 3 - 3 * u ** 2 + 1) * p0 + (u ** 3 - 2 * u ** 2 + u) * m0
                    + (3 * u ** 2 - 2 * u ** 3) * p1 + (u ** 3 - u ** 2) * m1)
        if order == 1:
            return ((6 * u ** 2 - 6 * u) * (p0 - p1) + (3 * u ** 2 - 4 * u + 1) * m0
                    + (3 * u ** 2 - 2 * u) * m1) / h
        return ((12 * u - 6) * (p0 - p1) + (6 * u - 4) * m0 + (6 * u - 2) * m1) / h ** 2


def fastest(path, velocity, acceleration, scale=1.0):
    """``(times (G,) from 0, positions (G, n), velocities (G, n))``: the
    knots of the fastest rest-to-rest motion along ``path`` (a
    ``HermitePath``) within ``velocity`` and ``acceleration`` limits
    ``(n,)`` (finite accelerations; ``inf`` velocities where none), slowed
    by ``1 / scale``; None if toppra finds no timing."""
    s = path.times
    if not np.any(np.abs(path(s, 1)) > 0):      # (standing still takes no time)
        return np.zeros(1), path(s[:1], 0), np.zeros((1, path.dof))
    constraints = [toppra.constraint.JointVelocityConstraint(
                       np.column_stack([-velocity, velocity])),
                   toppra.constraint.JointAccelerationConstraint(
                       np.column_stack([-acceleration, acceleration]))]
    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=s,
                                       solver_wrapper="seidel")
    instance.compute_parameterization(0.0, 0.0)
    data = instance.problem_data
    if data.return_code != toppra.algorithm.ParameterizationReturnCode.Ok:
        return None
    grid, speed = _switches(path, s, np.maximum(data.sd_vec, 0.0), velocity, acceleration)
    # (a switch shares its interval's knots by the lengths of its parts)
    share = np.diff(grid) / np.diff(s)[np.searchsorted(s, grid[:-1], side="right") - 1]
    times, s, rate = _knots(grid, speed, np.ceil(KNOTS_BETWEEN * share - 1e-9).astype(int))
    if not np.all(np.isfinite(times)):
        return None
    q, velocities = path(s, 0), path(s, 1) * rate[:, None]
    stretch = max(_peak(times, q, velocities, velocity, acceleration), 1e-300)
    return times * (stretch / scale), q, velocities * (scale / stretch)


def _switches(path, grid, speed, velocity, acceleration):
    """``(grid, speed)`` with a grid point added inside each interval where
    the path acceleration leaves both its bounds: the switch from the
    hardest acceleration to the hardest braking, which toppra's constant
    path acceleration per interval smears over the interval."""
    x = speed ** 2
    push = np.diff(x) / (2 * np.diff(grid))
    dq, ddq = path(grid, 1), path(grid, 2)
    # toppra holds the bounds at both ends of an interval
    (upper, lower), (upper_end, lower_end) = (
        _acceleration_bounds(dq[ends], ddq[ends], x[ends], acceleration)
        for ends in (slice(None, -1), slice(1, None)))
    upper = np.maximum(np.minimum(upper, upper_end), push)
    lower = np.minimum(np.maximum(lower, lower_end), push)
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = (push - lower) / (upper - lower)
        highest = np.minimum(np.min((velocity / np.abs(dq[:-1])) ** 2, axis=1),
                             np.min((velocity / np.abs(dq[1:])) ** 2, axis=1))
    top = x[:-1] + 2 * upper * fraction * np.diff(grid)
    split = np.flatnonzero((fraction > SPLIT_FROM) & (fraction < 1 - SPLIT_FROM)
                           & (top <= highest))
    at = grid[split] + fraction[split] * np.diff(grid)[split]
    order = np.argsort(np.concatenate([grid, at]), kind="stable")
    return (np.concatenate([grid, at])[order],
            np.sqrt(np.concatenate([x, top[split]]))[order])


def _acceleration_bounds(dq, ddq, x, acceleration):
    """The largest and the smallest path acceleration ``(G,)`` at path
    speeds squared ``x`` within the joint ``acceleration`` limits, with
    ``dq``, ``ddq`` the path's derivatives ``(G, n)`` there."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (acceleration - ddq * x[:, None]) / dq
        b = (-acceleration - ddq * x[:, None]) / dq
    moving = dq != 0
    upper = np.where(moving, np.maximum(a, b), np.inf).min(axis=1)
    lower = np.where(moving, np.minimum(a, b), -np.inf).max(axis=1)
    return upper, lower


def _knots(grid, speed, pieces):
    """``(times, s, ds/dt)`` at the knots of the motion with path speeds
    ``speed`` at the ``grid`` points and a constant path acceleration
    between them, ``pieces`` knots per grid interval, times from 0."""
    steps = 2 * np.diff(grid) / (speed[:-1] + speed[1:])
    starts = np.concatenate([[0.0], np.cumsum(steps)])
    push = (speed[1:] ** 2 - speed[:-1] ** 2) / (2 * np.diff(grid))
    interval = np.repeat(np.arange(len(steps)), pieces)
    first = np.cumsum(pieces) - pieces
    tau = steps[interval] * (np.arange(len(interval)) - first[interval]) / pieces[interval]
    s = np.minimum(grid[interval] + speed[interval] * tau + 0.5 * push[interval] * tau ** 2,
                   grid[interval + 1])
    return (np.concatenate([starts[interval] + tau, starts[-1:]]),
            np.concatenate([s, grid[-1:]]),
            np.concatenate([speed[interval] + push[interval] * tau, speed[-1:]]))


def _peak(times, positions, velocities, velocity, acceleration):
    """The time factor that puts the played motion's worst velocity or
    acceleration exactly on its limit: the largest of ``|v| / limit`` and
    ``sqrt(|a| / limit)`` over the cubic Hermite of the knots."""
    h = np.diff(times)[:, None]
    step = positions[1:] - positions[:-1]
    m0, m1 = velocities[:-1] * h, velocities[1:] * h
    leaving = (6 * step - 4 * m0 - 2 * m1) / h ** 2
    arriving = (-6 * step + 2 * m0 + 4 * m1) / h ** 2
    # The velocity is largest at a knot or where the acceleration (a line
    # along each interval) crosses zero.
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.clip(np.where(leaving != arriving, leaving / (leaving - arriving), 0.0),
                    0.0, 1.0)
    middle = ((6 * u ** 2 - 6 * u) * -step + (3 * u ** 2 - 4 * u + 1) * m0
              + (3 * u ** 2 - 2 * u) * m1) / h
    fastest_velocity = np.max(np.abs(np.concatenate([velocities, middle])), axis=0)
    hardest = np.max(np.abs(np.concatenate([leaving, arriving])), axis=0)
    return float(max(np.max(fastest_velocity / velocity),
                     np.sqrt(np.max(hardest / acceleration))))
