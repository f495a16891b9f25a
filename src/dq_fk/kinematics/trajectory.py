"""Joint-space trajectories: waypoints read from YAML or CSV, sampled in time.

The paper's robot trajectory "is defined and parsed in the joint space" (Sec.
III-B): every waypoint gives a time from start (s) and a value for each joint
it names, an angle for a revolute joint and a length for a prismatic one.
Inside the library values are radians and metres.

Between two waypoints each joint moves as ``p0 + (p1 - p0) * s(u)``, where
``u`` in [0, 1] is the fraction of the segment's time gone:

* ``quintic`` (default): ``s = 10 u^3 - 15 u^4 + 6 u^5``, zero velocity and
  zero acceleration at both ends of every segment, so the robot stops at each
  waypoint;
* ``linear``: ``s = u``, constant velocity within a segment (at a waypoint the
  velocity is the next segment's).

Either way every joint moves monotonically from one waypoint's value to the
next, so a trajectory whose waypoints are within the joint limits stays within
them. Before the first waypoint the first is held, from the last waypoint on
the last is held, both with zero velocity. ``sample(t, loop=True)`` wraps time
modulo ``duration``: the loop jumps from the last waypoint back to the first
unless the two are equal, and holds the first from 0 to its
``time_from_start``. One waypoint is a valid trajectory: it holds that pose.

Joints of the robot that a trajectory does not name are held at
``held_value``: zero, or the nearest limit when zero is outside the limits.
The trajectory player, ``dq-fk plot`` and ``dq-fk render`` all take the rule
from ``sample_joints``. The file formats (YAML, CSV) are read by
``dq_fk.description.trajectory_files``.
"""

import numpy as np

from ..algebra.errors import InputError, one_line, shown
from . import file_readers

INTERPOLATIONS = ("quintic", "linear")


def held_value(joint):
    """Where a joint the trajectory does not name is held: zero, or the
    nearest limit when zero is outside its limits."""
    return min(max(0.0, joint.lower), joint.upper)


class JointTrajectory:
    """``positions`` (K, n), rad or m, of ``joint_names`` at ``times`` (K,), s."""

    def __init__(self, joint_names, times, positions, interpolation="quintic",
                 source=""):
        self.source = str(source) or "trajectory"
        self.joint_names = list(joint_names)
        if not self.joint_names or not all(
                isinstance(n, str) and n for n in self.joint_names):
            raise self._error("joint_names", f"expected non-empty strings, "
                                             f"got {shown(self.joint_names)}")
        repeated = sorted({n for n in self.joint_names
                           if self.joint_names.count(n) > 1})
        if repeated:
            raise self._error("joint_names",
                              f"repeated: {', '.join(repeated)}")
        if interpolation not in INTERPOLATIONS:
            raise self._error("interpolation", f"{shown(interpolation)} is not one "
                                               f"of {', '.join(INTERPOLATIONS)}")
        self.interpolation = interpolation
        self.times = self._array(times, "times")
        self.positions = self._array(positions, "positions")
        if self.times.ndim != 1 or self.times.size == 0:
            raise self._error("waypoints", f"expected at least one, got times "
                                           f"of shape {self.times.shape}")
        count, dof = len(self.times), len(self.joint_names)
        if self.positions.shape != (count, dof):
            raise self._error("positions", f"expected shape ({count}, {dof}) "
                                           f"for {count} waypoint(s) of {dof} "
                                           f"joint(s), got {self.positions.shape}")
        bad = np.flatnonzero(~np.isfinite(self.times))
        if bad.size:
            raise self._error(f"waypoints[{bad[0]}].time_from_start",
                              "NaN or Inf")
        bad = np.argwhere(~np.isfinite(self.positions))
        if bad.size:
            k, i = bad[0]
            raise self._error(f"waypoints[{k}].positions "
                              f"({self.joint_names[i]})", "NaN or Inf")
        if self.times[0] < 0:
            raise self._error("waypoints[0].time_from_start",
                              f"{float(self.times[0])!r} is negative")
        bad = np.flatnonzero(np.diff(self.times) <= 0) + 1
        if bad.size:
            k = bad[0]
            raise self._error(f"waypoints[{k}].time_from_start",
                              f"{float(self.times[k])!r} is not after "
                              f"waypoints[{k - 1}]'s "
                              f"{float(self.times[k - 1])!r}")
        # A node samples these for as long as it runs; nothing may edit them.
        self.times.flags.writeable = False
        self.positions.flags.writeable = False

    @classmethod
    def from_file(cls, path, joints, interpolation=None, model=None, limits=None):
        """The trajectory in a YAML or CSV file, checked against the robot.

        ``joints`` are the robot's commandable joints: objects with ``name``,
        ``type`` (revolute, continuous or prismatic), ``lower`` and ``upper``
        (rad or m), such as ``DHChain.joints``. The file's values are
        converted by joint type and must lie within the limits.
        ``interpolation``, if given, overrides the file's. A program of
        task-space moves (``move_linear``, ``move_circular``) needs the
        robot's kinematics, ``model`` (a ``DHChain`` or ``KinematicTree``
        with those joints), and becomes a ``SampledTrajectory``. A program
        with moves as fast as the limits allow (``timing: optimal``,
        ``speed: max``) needs the joints' ``limits`` (a ``JointLimits``
        with accelerations; ``dq_fk.description.read_joint_limits``). Read
        by ``dq_fk.description.trajectory_files``.
        """
        try:
            joints = list(joints)
        except TypeError:
            joints = None
        if not joints or not all(hasattr(j, field) for j in joints
                                 for field in ("name", "type", "lower", "upper")):
            raise InputError(f"{path}: joints: expected the robot's joints (such as "
                             f"chain.joints), got {shown(joints)}")
        if model is not None and not (hasattr(model, "ik") and hasattr(model, "fk")):
            raise InputError(f"{path}: model: expected the robot's kinematics (a "
                             f"DHChain or KinematicTree), got {shown(model)}")
        return file_readers.read("trajectory", path, joints, interpolation, model,
                                 limits)

    @property
    def duration(self):
        """``time_from_start`` of the last waypoint, in seconds."""
        return float(self.times[-1])

    def sample(self, t, loop=False):
        """Positions and velocities at ``t`` seconds from start.

        ``t`` a number gives two ``(n,)`` arrays; ``t`` of shape ``(T,)``
        (or any shape ``S``) gives two ``(T, n)`` (``S + (n,)``) arrays, rad
        and rad/s or m and m/s. ``loop`` wraps ``t`` modulo ``duration``.
        """
        t = self._sample_times(t, loop)
        if len(self.times) == 1:
            positions = np.broadcast_to(self.positions[0],
                                        t.shape + self.positions[0].shape)
            return positions.copy(), np.zeros(positions.shape)
        # Segment k runs from waypoint k to k + 1; times outside the
        # trajectory fall in the first or last segment with u clipped.
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1,
                    0, len(self.times) - 2)
        start, span = self.times[k], self.times[k + 1] - self.times[k]
        u = np.clip((t - start) / span, 0.0, 1.0)[..., None]
        step = self.positions[k + 1] - self.positions[k]
        blend, rate = time_law(u, self.interpolation)
        moving = ((t >= self.times[0]) & (t < self.times[-1]))[..., None]
        velocities = np.where(moving, step * rate / span[..., None], 0.0)
        return self.positions[k] + step * blend, velocities

    def sample_joints(self, joints, t, loop=False):
        """Positions and velocities of the robot's ``joints`` at ``t``.

        Like ``sample``, with one column per joint of ``joints`` (objects with
        ``name``, ``lower`` and ``upper``, in the robot's order): the joints
        the trajectory names follow it, the others are held at
        ``held_value`` with zero velocity.
        """
        positions, velocities = self.sample(t, loop)
        column = {name: i for i, name in enumerate(self.joint_names)}
        shape = positions.shape[:-1] + (len(joints),)
        all_positions, all_velocities = np.empty(shape), np.zeros(shape)
        for index, joint in enumerate(joints):
            if joint.name in column:
                all_positions[..., index] = positions[..., column[joint.name]]
                all_velocities[..., index] = velocities[..., column[joint.name]]
            else:
                all_positions[..., index] = held_value(joint)
        return all_positions, all_velocities

    def _sample_times(self, t, loop):
        """``t`` as a float array, checked, wrapped by ``duration`` if ``loop``."""
        try:
            t = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            raise self._error("t", f"expected times in seconds, "
                                   f"got {shown(t)}") from None
        if not np.all(np.isfinite(t)):
            raise self._error("t", "contains NaN or Inf")
        return np.mod(t, self.duration) if loop and len(self.times) > 1 else t

    def _array(self, value, field):
        try:
            return np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise self._error(field, f"expected numbers, "
                                     f"got {shown(value)}") from None

    def _error(self, field, message):
        return InputError(one_line(f"{self.source}: {field}: {message}"))


def time_law(u, interpolation):
    """``(s, ds/du)`` of the fraction ``u`` in [0, 1] of a segment's time:
    how far along the segment (0 to 1) and how fast."""
    if interpolation == "quintic":
        return (u ** 3 * (10.0 + u * (-15.0 + 6.0 * u)),
                30.0 * u ** 2 * (1.0 - u) ** 2)
    return u, np.ones_like(u)


class SampledTrajectory(JointTrajectory):
    """A trajectory sampled densely at load time, played by cubic Hermite
    interpolation of positions and velocities.

    What a program of task-space moves becomes (``kinematics.task_space``):
    at every knot ``times[k]`` the joint values ``positions[k]`` come from
    inverse kinematics and the velocities from the Jacobian, so between
    knots the tool stays on its path to the fourth order of the knot spacing.
    ``departures[k]`` is the velocity leaving knot ``k``, ``arrivals[k]``
    arriving at it (they differ where linear segments meet). ``segments``
    lists ``(label, start time, end time)``; ``interpolation`` is the time
    law of each segment (quintic or linear). ``attachments`` lists
    ``(time, "attach" or "detach", object, link, label)``: where the
    program picks an object up and puts it down.
    """

    def __init__(self, joint_names, times, positions, departures, arrivals,
                 interpolation="quintic", source="", segments=(), attachments=()):
        super().__init__(joint_names, times, positions, interpolation, source)
        self.departures = self._array(departures, "departures")
        self.arrivals = self._array(arrivals, "arrivals")
        for name, array in (("departures", self.departures),
                            ("arrivals", self.arrivals)):
            if array.shape != self.positions.shape or not np.all(np.isfinite(array)):
                raise self._error(name, f"expected finite velocities of shape "
                                        f"{self.positions.shape}")
            array.flags.writeable = False
        self.segments = list(segments)
        self.attachments = list(attachments)

    def sample(self, t, loop=False):
        """As ``JointTrajectory.sample``, by cubic Hermite interpolation."""
        if len(self.times) == 1:
            return super().sample(t, loop)
        t = self._sample_times(t, loop)
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1,
                    0, len(self.times) - 2)
        span = (self.times[k + 1] - self.times[k])[..., None]
        u = np.clip((t - self.times[k]) / span[..., 0], 0.0, 1.0)[..., None]
        p0, p1 = self.positions[k], self.positions[k + 1]
        m0, m1 = self.departures[k] * span, self.arrivals[k + 1] * span
        u2, u3 = u * u, u * u * u
        positions = ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0
                     + (3 * u2 - 2 * u3) * p1 + (u3 - u2) * m1)
        velocities = ((6 * u2 - 6 * u) * (p0 - p1) + (3 * u2 - 4 * u + 1) * m0
                      + (3 * u2 - 2 * u) * m1) / span
        moving = ((t >= self.times[0]) & (t < self.times[-1]))[..., None]
        return positions, np.where(moving, velocities, 0.0)
