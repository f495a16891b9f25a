"""What the simulated joint trajectory controller does, without ROS (the
node is ``trajectory_controller_sim``; tested without a master).

It behaves as ros_control's ``joint_trajectory_controller`` is documented
and written to behave (ros_controllers 0.x, ROS 1):

* A trajectory's joints must be the controller's, each once, in any order
  (else ``INVALID_JOINTS``); its points need the same number of values for
  each joint, finite values, times that increase (else ``INVALID_GOAL``).
  Ours also refuses a position beyond its joint's limits, from
  ``robot_description`` (``INVALID_GOAL``), which that controller leaves
  to the hardware.
* The trajectory starts at its header's stamp, or on arrival when that is
  zero. Points before then are dropped, and a trajectory whose points are
  all in the past is refused (``INVALID_GOAL``, as that controller does).
* A new trajectory replaces the one under way from its start on: until
  then the old one goes on, and a segment joins the old one's desired
  state (position, velocity, acceleration) there to the first new point.
  An action goal under way when another goal (or a trajectory on the topic)
  replaces it ends as preempted.
* Between points each joint follows a line, a cubic or a quintic, by what
  the points give (``kinematics.joint_splines``).
* Tolerances (``Tolerances``): position, velocity and acceleration of the
  error (desired minus actual) per joint, 0 for none. The parameters give
  the defaults, a goal's ``path_tolerance`` and ``goal_tolerance`` change
  them for that goal (a value above 0 replaces the default, below 0 lifts
  it, 0 keeps it), and its ``goal_time_tolerance`` the time allowed after
  the end. While the goal's segments run, an error beyond a path tolerance
  ends it with ``PATH_TOLERANCE_VIOLATED`` ("joint_2 path error 0.0123").
  After its last point it succeeds once every joint is within its goal
  tolerances (the velocity's default is ``stopped_velocity_tolerance``),
  else ends with ``GOAL_TOLERANCE_VIOLATED`` when the time allowed is over.
* A cancel holds the joints where they are, at rest, from the next step.
  On a path tolerance violation ours also holds them (ros2_control's
  controller does; ros_controllers' aborts the goal and goes on moving).

The joints follow the desired state exactly, or with ``lag`` > 0 (s) as a
first-order lag: each step moves them the fraction ``1 - exp(-dt / lag)``
of the way to the desired positions; their velocity and acceleration are
then the differences over the step.
"""

import collections
import math

import numpy as np

from ..kinematics.joint_splines import JointSplines
from ..kinematics.trajectory_points import point_problems

SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5

State = collections.namedtuple("State", "positions velocities accelerations")
Plan = collections.namedtuple("Plan", "times positions velocities accelerations tolerances")
# outcome: (goal handle, error code, error string) of a goal that ended in this step
Step = collections.namedtuple("Step", "time desired actual outcome")


class Rejected(Exception):
    """A trajectory the controller refuses: its ``code`` and ``text``."""

    def __init__(self, code, text):
        super().__init__(text)
        self.code, self.text = code, text


class Tolerances:
    """``path`` and ``goal``: ``(n, 3)`` position, velocity and acceleration
    tolerances per joint (0: none); ``goal_time`` s after the last point."""

    def __init__(self, path, goal, goal_time=0.0):
        self.path = np.array(path, dtype=float)
        self.goal = np.array(goal, dtype=float)
        self.goal_time = float(goal_time)

    @classmethod
    def defaults(cls, count, path=None, goal=None, goal_time=0.0,
                 stopped_velocity=0.01):
        """The parameters': position tolerances ``path`` and ``goal``
        ``(n,)`` (0 for none), the goal's velocity tolerance ``stopped_velocity``."""
        zero = np.zeros(count)
        path_rows = np.stack([zero if path is None else path, zero, zero], axis=1)
        goal_rows = np.stack([zero if goal is None else goal,
                              np.full(count, stopped_velocity), zero], axis=1)
        return cls(path_rows, goal_rows, goal_time)

    def for_goal(self, names, path_entries, goal_entries, goal_time):
        """These tolerances changed by a goal's entries, ``(joint, position,
        velocity, acceleration)`` each (a joint not ours is ignored), and its
        ``goal_time`` (s; 0 keeps ours, below 0 means none). ``Rejected`` when
        a value is not finite."""
        changed = Tolerances(self.path, self.goal, self.goal_time)
        index = {name: i for i, name in enumerate(names)}
        for field, rows, entries in (("path_tolerance", changed.path, path_entries),
                                     ("goal_tolerance", changed.goal, goal_entries)):
            for k, (name, *values) in enumerate(entries):
                if not all(math.isfinite(v) for v in values):
                    raise Rejected(INVALID_GOAL, f"{field}[{k}] ({name}): "
                                                 f"{values} is not finite")
                if name in index:
                    row = rows[index[name]]
                    for j, value in enumerate(values):
                        if value > 0:
                            row[j] = value
                        elif value < 0:
                            row[j] = 0.0
        if not math.isfinite(goal_time):
            raise Rejected(INVALID_GOAL, f"goal_time_tolerance: {goal_time!r} is not finite")
        if goal_time > 0:
            changed.goal_time = goal_time
        elif goal_time < 0:
            changed.goal_time = 0.0
        return changed


class TrajectoryController:
    """Joints ``joints`` (objects with ``name``, ``lower``, ``upper``) that
    start at rest at ``positions``; ``tolerances`` the defaults; ``lag`` s.

    Times are seconds on one clock, the caller's. Not thread-safe: the
    node calls it under one lock.
    """

    def __init__(self, joints, positions, tolerances, lag=0.0):
        self.joints = list(joints)
        self.names = [j.name for j in self.joints]
        self.tolerances = tolerances
        self.lag = float(lag)
        positions = np.array(positions, dtype=float)
        zero = np.zeros(len(self.names))
        self.actual = State(positions, zero, zero.copy())
        self.time = None
        self._pieces = [(-math.inf, JointSplines([0.0], [positions]))]
        self.goal = None          # the goal under way: the caller's handle
        self._goal_span = None    # (its start, its segments' start and end), s
        self._goal_tolerances = None

    def check(self, names, times, positions, velocities=None, accelerations=None,
              path_entries=(), goal_entries=(), goal_time=0.0):
        """The ``Plan`` of a trajectory in the controller's joint order, or
        ``Rejected`` with the code and text the controller answers."""
        problem = point_problems(names, times, positions, velocities, accelerations,
                                 self.joints)
        if problem:
            kind, text = problem
            raise Rejected(INVALID_JOINTS if kind == "joints" else INVALID_GOAL, text)
        order = [list(names).index(name) for name in self.names]
        columns = [None if values is None else np.asarray(values, dtype=float)[:, order]
                   for values in (positions, velocities, accelerations)]
        tolerances = self.tolerances.for_goal(self.names, path_entries, goal_entries,
                                              goal_time)
        return Plan(np.asarray(times, dtype=float), *columns, tolerances)

    def start(self, now, start, plan, goal=None):
        """Follow ``plan`` from ``start`` (s; ``now`` for "now"), replacing
        what is under way from then on. Returns the handle of the goal it
        replaced (to be told it was preempted), or None. ``Rejected`` (and
        nothing changes) when every point is before then."""
        begin = max(now, start)
        keep = start + plan.times > begin
        if not keep.any():
            late = begin - (start + plan.times[-1])
            raise Rejected(INVALID_GOAL, f"dropping all {len(plan.times)} trajectory "
                                         f"point(s), as they occur before the current "
                                         f"time: the last is {late:.6f} s in the past")
        bridge = self.desired(begin)
        count = len(self.names)
        rows = [np.vstack([value, plan_values[keep] if plan_values is not None
                           else np.full((keep.sum(), count), np.nan)])
                for value, plan_values in zip(bridge, (plan.positions, plan.velocities,
                                                       plan.accelerations))]
        splines = JointSplines(np.concatenate([[begin], start + plan.times[keep]]), *rows)
        self._pieces = [piece for piece in self._pieces if piece[0] < begin]
        self._pieces.append((begin, splines))
        replaced, self.goal = self.goal, goal
        self._goal_span = (start, begin, splines.end) if goal is not None else None
        self._goal_tolerances = plan.tolerances
        return replaced

    def hold(self, now):
        """Hold the joints at their actual positions (a cancel, an empty
        trajectory on the topic). Returns the goal under way, or None."""
        self._pieces = [(-math.inf, JointSplines([now], [self.actual.positions]))]
        held, self.goal, self._goal_span = self.goal, None, None
        return held

    def since_start(self, now):
        """Seconds since the goal under way started (0 without one)."""
        return 0.0 if self._goal_span is None else now - self._goal_span[0]

    def desired(self, t):
        """The desired ``State`` at ``t`` s."""
        # (the first piece begins at -inf)
        splines = next(s for begin, s in reversed(self._pieces) if t >= begin)
        return State(*splines.sample(t))

    def step(self, now):
        """Move the joints to ``now`` (s) and check the goal under way: a ``Step``."""
        desired = self.desired(now)
        dt = 0.0 if self.time is None else now - self.time
        self.time = now
        if self.lag <= 0:
            self.actual = State(*(np.array(v) for v in desired))
        elif dt > 0:
            fraction = -math.expm1(-dt / self.lag)
            positions = self.actual.positions + fraction * (desired.positions
                                                            - self.actual.positions)
            velocities = (positions - self.actual.positions) / dt
            self.actual = State(positions, velocities,
                                (velocities - self.actual.velocities) / dt)
        return Step(now, desired, self.actual, self._outcome(now, desired))

    def _outcome(self, now, desired):
        if self.goal is None:
            return None
        _, begin, end = self._goal_span
        if now < begin:
            return None
        tolerances = self._goal_tolerances
        error = np.stack([d - a for d, a in zip(desired, self.actual)], axis=1)   # (n, 3)
        if now < end:
            joint = _violation(error, tolerances.path)
            if joint is None:
                return None
            goal = self.hold(now)
            return goal, PATH_TOLERANCE_VIOLATED, f"{self.names[joint]} path error " \
                                                  f"{error[joint, 0]:.6f}"
        joint = _violation(error, tolerances.goal)
        if joint is None:
            goal, self.goal = self.goal, None
            return goal, SUCCESSFUL, ""
        if now < end + tolerances.goal_time:
            return None
        goal, self.goal = self.goal, None
        return goal, GOAL_TOLERANCE_VIOLATED, f"{self.names[joint]} goal error " \
                                              f"{error[joint, 0]:.6f}"


def _violation(error, tolerances):
    """The first joint whose error ``(n, 3)`` is beyond a tolerance above 0, or None."""
    beyond = (tolerances > 0) & (np.abs(error) > tolerances)
    rows = np.flatnonzero(beyond.any(axis=1))
    return int(rows[0]) if rows.size else None
