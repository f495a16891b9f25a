"""Joint trajectories through points, interpolated as ros_control's
``joint_trajectory_controller`` interpolates a ``trajectory_msgs/JointTrajectory``.

Each point has a time and positions, and may have velocities, and then
accelerations. Between two points each joint follows one polynomial, whose
degree depends on what both points give: a line (positions only), a cubic
(positions and velocities, both matched at each end) or a quintic
(positions, velocities and accelerations matched). Before the first point
the first position is held, from the last point on the last, both at rest.
The simulated controller (``dq_fk.ros.trajectory_controller``) moves the
joints along these, and ``dq-fk plot --bag`` draws what a controller was
asked to do with them.
"""

import numpy as np

from ..algebra.errors import InputError

# d2/dtau2 of tau^j is j (j - 1) tau^(j - 2), for j = 2 .. 5
_SECOND = np.array([2.0, 6.0, 12.0, 20.0])


class JointSplines:
    """``times (K,)`` s, increasing; ``positions (K, n)``; ``velocities`` and
    ``accelerations`` ``(K, n)`` or None, a row of NaN where a point gives
    none (accelerations need velocities)."""

    def __init__(self, times, positions, velocities=None, accelerations=None):
        self.times = np.array(times, dtype=float)
        self.positions = np.array(positions, dtype=float)
        count, dof = self.positions.shape
        nan = np.full((count, dof), np.nan)
        v = nan if velocities is None else np.array(velocities, dtype=float)
        a = nan if accelerations is None else np.array(accelerations, dtype=float)
        if self.times.shape != (count,) or v.shape != (count, dof) or a.shape != (count, dof):
            raise InputError(f"joint splines: {self.times.shape} times, positions "
                             f"{self.positions.shape}, velocities {v.shape}, "
                             f"accelerations {a.shape}")
        if count > 1 and not np.all(np.diff(self.times) > 0):
            raise InputError("joint splines: times must increase")
        has_v = ~np.isnan(v).any(axis=1)
        has_a = ~np.isnan(a).any(axis=1) & has_v
        span = np.diff(self.times)[:, None]
        p0, p1 = self.positions[:-1], self.positions[1:]
        v, a = np.nan_to_num(v), np.nan_to_num(a)
        self.coefficients = np.zeros((max(count - 1, 0), dof, 6))
        self.coefficients[..., 0] = p0
        self.coefficients[..., 1] = (p1 - p0) / span
        kind = np.where(has_a[:-1] & has_a[1:], 2, np.where(has_v[:-1] & has_v[1:], 1, 0))
        cubics, quintics = kind == 1, kind == 2
        self.coefficients[cubics, :, :4] = cubic(p0[cubics], p1[cubics], v[:-1][cubics],
                                                 v[1:][cubics], span[cubics])
        self.coefficients[quintics] = quintic(p0[quintics], p1[quintics], v[:-1][quintics],
                                              v[1:][quintics], a[:-1][quintics],
                                              a[1:][quintics], span[quintics])

    @property
    def start(self):
        return float(self.times[0])

    @property
    def end(self):
        return float(self.times[-1])

    def sample(self, t):
        """``(positions, velocities, accelerations)`` at ``t`` s: each ``(n,)``
        for a number, ``(T, n)`` for ``T`` times."""
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        dof = self.positions.shape[1]
        p = np.broadcast_to(self.positions[0], (len(flat), dof)).copy()
        v, a = np.zeros_like(p), np.zeros_like(p)
        after = flat >= self.times[-1]
        p[after] = self.positions[-1]
        inside = (flat >= self.times[0]) & ~after
        if inside.any():
            k = np.searchsorted(self.times, flat[inside], side="right") - 1
            c = self.coefficients[k]                                      # (m, n, 6)
            powers = (flat[inside] - self.times[k])[:, None, None] ** np.arange(6)
            p[inside] = np.sum(c * powers, axis=-1)
            v[inside] = np.sum(c[..., 1:] * np.arange(1, 6) * powers[..., :5], axis=-1)
            a[inside] = np.sum(c[..., 2:] * _SECOND * powers[..., :4], axis=-1)
        if t.ndim == 0:
            return p[0], v[0], a[0]
        shape = t.shape + (dof,)
        return p.reshape(shape), v.reshape(shape), a.reshape(shape)


def cubic(p0, p1, v0, v1, span):
    """``(n, 4)`` coefficients (constant term first) of the cubic with
    positions ``p0``, ``p1`` and velocities ``v0``, ``v1`` at 0 and ``span``."""
    step = p1 - p0
    return np.stack([p0, v0, (3 * step - (2 * v0 + v1) * span) / span ** 2,
                     (-2 * step + (v0 + v1) * span) / span ** 3], axis=-1)


def quintic(p0, p1, v0, v1, a0, a1, span):
    """``(n, 6)`` coefficients of the quintic that also matches the
    accelerations ``a0``, ``a1`` at both ends."""
    step, t = p1 - p0, span
    return np.stack([
        p0, v0, 0.5 * a0,
        (20 * step - (8 * v1 + 12 * v0) * t - (3 * a0 - a1) * t ** 2) / (2 * t ** 3),
        (-30 * step + (14 * v1 + 16 * v0) * t + (3 * a0 - 2 * a1) * t ** 2) / (2 * t ** 4),
        (12 * step - 6 * (v1 + v0) * t + (a1 - a0) * t ** 2) / (2 * t ** 5)], axis=-1)
