"""Robot programs: joint and task-space moves, sampled at load time into a
``SampledTrajectory``, so that playback costs what a joint trajectory costs.

A program starts at joint values and is a list of segments, each taking
``duration`` seconds (or, for the task-space moves, the path's length at
``speed``, an average: the path length over the duration):

* ``MoveJoint``: to joint values, every joint at once (the joint-space
  waypoints of ``JointTrajectory``);
* ``MoveLinear``: the tool in a straight line to a pose, the orientation by
  ScLERP (``task_paths.LinePath``);
* ``MoveCircular``: the tool on the arc through a via point to a pose
  (``task_paths.ArcPath``);
* ``Wait``: stand still;
* ``Attach`` and ``Detach``: take no time; from an ``Attach`` to the
  ``Detach`` of the same object the robot carries it on a link (the
  trajectory's ``attachments`` list them, with their times, for the
  collision checks: ``collision.model.CollisionModel.scenes_along``).

Along a segment the path parameter follows the program's time law (quintic:
stop at the end of every segment; linear: constant speed). Every
``1 / rate`` seconds (a knot) inverse kinematics, started from the last
knot's solution moved on by its velocity, gives the joint values, and the
Jacobian the joint velocities of the path's twist; playback interpolates
them (cubic Hermite). A task-space segment is refused, naming the segment
and the time, where the pose is out of reach (a position beyond the tool's
``reach`` at once), needs a joint beyond its limits, comes nearer a
singularity than ``SINGULAR_BELOW`` (the Jacobian's smallest singular
value), makes a joint jump (another configuration of the arm), or moves
too fast for its knots (``tool_model``). On an arm with a closed form the
knots keep the configuration of the segment's start, and a ``MoveJoint``
may go to a pose in a configuration (``program_configuration``).

A move that goes as fast as the limits allow (``fastest``) is sampled at
constant path speed over a nominal duration (its own, or its path at
``NOMINAL_SPEED``), then retimed within the joint ``limits``
(``program_timing``).
"""

import math

import numpy as np

from ..algebra.dual_quaternion import dq_from_rotation_translation
from ..algebra.errors import InputError, one_line
from . import program_configuration
from .jacobians import smallest_singular_value
from .program_events import EVENTS, Carried
from .program_segments import TASK_MOVES, MoveCircular, MoveJoint, MoveLinear, Wait
from .program_timing import retime_program
from .task_paths import ArcPath, LinePath, farthest
from .tool_model import ToolModel
from .trajectory import SampledTrajectory, held_value, time_law

RATE = 100.0              # knots per second
# What a program may ask, as a length has its MAX_LENGTH: a duration (s) or
# speed (m/s) outside these is a wrong unit or junk, not a robot's motion.
MIN_DURATION = 1e-3       # a millisecond
MAX_DURATION = 86_400.0   # a day
MIN_SPEED = 1e-6          # a micrometre a second
MAX_SPEED = 10.0          # faster than any arm's tool
# The most knots a program may have: loading solves about 3,000 a second.
MAX_KNOTS = 30_000
GUIDE_RATE = 20.0         # knots per second solved one after another
SINGULAR_BELOW = 1e-3     # smallest singular value of the geometric Jacobian
# A knot's joint value this far (rad or m) from where the knots before it
# lead has jumped to another solution of the inverse kinematics.
JUMP = 0.2
# The tool stays within this of its path (m and rad): knots are solved to
# well within it, and made denser (up to 2 ** REFINEMENTS times) until the
# interpolation half-way between them is within half of it.
PATH_TOLERANCE = 1e-9
KNOT_TOLERANCE = 1e-11
REFINEMENTS = 3
# How fast a move that is retimed is sampled when it gives no duration or
# speed: its path's knots then lie as densely as at these speeds.
NOMINAL_SPEED = 0.25       # m/s of the tool
NOMINAL_JOINT_SPEED = 1.0  # rad/s (m/s) of the joint that moves most
NOMINAL_SHORTEST = 0.2     # s


def sample_program(joints, start, segments, interpolation, source, model=None,
                   link=None, rate=RATE, limits=None):
    """The ``SampledTrajectory`` of a program for the robot's ``joints``.

    ``start``: ``{joint name: value}`` (the others at ``held_value``);
    ``model``: the robot's kinematics, needed by task-space moves;
    ``limits``: the joints' ``JointLimits``, needed by moves ``fastest``.
    """
    names = [j.name for j in joints]
    tool = None
    moves = segments + ([start] if isinstance(start, MoveJoint) else [])
    if any(isinstance(s, TASK_MOVES) or program_configuration.needs_model(s)
           for s in moves):
        if model is None:
            raise InputError(f"{source}: segments: move_linear and move_circular "
                             f"need the robot's kinematics (a DH table or URDF)")
        try:
            tool = ToolModel(model, link, JUMP)
        except InputError as error:
            raise InputError(f"{source}: tool_frame: {error}") from None
        if sorted(tool.joint_names) != sorted(names):
            raise InputError(f"{source}: the kinematics' joints "
                             f"({', '.join(tool.joint_names)}) are not the "
                             f"trajectory's ({', '.join(names)})")
        program_configuration.check_model(tool, moves, source)
    sampler = _Sampler(joints, tool, interpolation, source, rate)
    q = np.array([held_value(j) for j in joints], dtype=float)
    q = sampler.joint_target(start, q, 0.0) if isinstance(start, MoveJoint) else \
        np.array([start.get(j.name, held_value(j)) for j in joints], dtype=float)
    sampler.plan(segments, q)
    sampler.begin(q)
    for segment in segments:
        sampler.segment(segment)
    fastest = {s.label: s.fastest for s in segments if getattr(s, "fastest", None)}
    if not fastest:
        return sampler.trajectory()
    return retime_program(sampler.trajectory(), fastest, limits)


class _Sampler:
    def __init__(self, joints, tool, interpolation, source, rate):
        self.joints, self.tool = joints, tool
        self.names = [j.name for j in joints]
        # the tool model's joint order, as a permutation of ours
        self.order = None if tool is None else \
            [self.names.index(n) for n in tool.joint_names]
        self.interpolation, self.source, self.rate = interpolation, source, rate
        self.law = interpolation   # the time law of the segment being sampled
        self.times, self.positions, self.arrivals, self.departures = [], [], [], []
        self.labels = []
        self.carried = Carried()

    def plan(self, segments, q):
        """Refuse a program whose knots pass ``MAX_KNOTS`` before any inverse
        kinematics: each segment's duration from where the segments before
        take the tool (a joint move's target by forward kinematics, a task
        move's own), so a long program costs no more to refuse than to read."""
        t, knots, start = 0.0, 1, None
        for segment in segments:
            if isinstance(segment, EVENTS):   # (attach, detach: no motion)
                continue
            step = None
            if isinstance(segment, MoveJoint):
                target = self.joint_target(segment, q, t)
                q, step, start = target, target - q, None
            path = None
            if isinstance(segment, TASK_MOVES):
                if start is None:
                    start = self.tool.pose(q[self.order])
                path = self._path(segment, start, t)
                start = dq_from_rotation_translation(start[:4], segment.position)
            duration = self._duration(segment, path, t, step)
            knots += self._knots(segment, duration)
            self._budget(segment, t, knots, have=0)
            t += duration

    def joint_target(self, segment, q, t):
        """A ``MoveJoint``'s joint values from ``q`` (``program_configuration``)."""
        if segment.target is None:
            return np.array([segment.positions.get(n, v) for n, v in zip(self.names, q)])
        return program_configuration.joint_target(
            self.tool, segment, q[self.order], lambda m: self._error(segment, t, m)
        )[np.argsort(self.order)]

    def _duration(self, segment, path, t0, step=None):
        """The segment's duration (s), or a move's nominal one when it goes
        as fast as the limits allow and gives none; ``step``: a joint
        move's change of the joint values."""
        if segment.duration is not None:
            return segment.duration
        if getattr(segment, "fastest", None) and getattr(segment, "speed", None) is None:
            nominal = (np.max(np.abs(step)) / NOMINAL_JOINT_SPEED if path is None
                       else path.length / NOMINAL_SPEED)
            return max(float(nominal), NOMINAL_SHORTEST)
        if path.length < 1e-12:
            raise self._error(segment, t0, "the tool does not move: give a "
                                           "duration instead of a speed")
        return path.length / segment.speed

    def _knots(self, segment, duration):
        # (a wait is one interval: standing still interpolates exactly)
        return 1 if isinstance(segment, Wait) else duration * self.rate

    def _budget(self, segment, t0, count, have=None):
        """``InputError`` if ``count`` more knots (than ``have``, default
        those made so far) pass ``MAX_KNOTS``."""
        have = len(self.times) if have is None else have
        if not have + count <= MAX_KNOTS:
            raise self._error(segment, t0, f"the program needs more than {MAX_KNOTS} "
                              f"knots (about {MAX_KNOTS / RATE:g} s of motion at "
                              f"{RATE:g} per second): make it shorter, or write "
                              f"long joint motions as joint-space waypoints")

    def begin(self, q):
        self._knot(0.0, q, np.zeros_like(q))

    def _knot(self, t, q, velocity):
        self.times.append(t)
        self.positions.append(q)
        self.arrivals.append(velocity)
        self.departures.append(velocity)

    def _error(self, segment, t, message):
        return InputError(one_line(f"{self.source}: {segment.label} at t = "
                                   f"{t:.3f} s: {message}"))

    def segment(self, segment):
        if isinstance(segment, EVENTS):
            try:
                self.carried.record(segment, self.times[-1])
            except InputError as error:
                raise self._error(segment, self.times[-1], str(error)) from None
            return
        t0, q0 = self.times[-1], self.positions[-1]
        # A move retimed afterwards is sampled at constant path speed.
        self.law = "linear" if getattr(segment, "fastest", None) else self.interpolation
        path = q1 = None
        if isinstance(segment, TASK_MOVES):
            path = self._path(segment, self.tool.pose(q0[self.order]), t0)
        if isinstance(segment, MoveJoint):
            q1 = self.joint_target(segment, q0, t0)
        duration = self._duration(segment, path, t0, None if q1 is None else q1 - q0)
        count = self._knots(segment, duration)
        self._budget(segment, t0, count)   # (before ceil, which fails on inf)
        count = max(1, math.ceil(count - 1e-9))
        s0, ds0 = time_law(np.zeros(1), self.law)
        if isinstance(segment, Wait):
            u = np.ones(1)
            values = q0[None].copy()
            velocities = np.zeros_like(values)
            leaving = np.zeros_like(q0)
        elif isinstance(segment, MoveJoint):
            u = np.arange(1, count + 1) / count
            s, ds = time_law(u, self.law)
            values = q0 + (q1 - q0) * s[:, None]
            velocities = (q1 - q0) * ds[:, None] / duration
            leaving = (q1 - q0) * ds0[0] / duration
        else:
            u, values, velocities, leaving = self._task_knots(segment, path, t0,
                                                              duration, q0, count)
        self.departures[-1] = leaving
        for k in range(len(u)):
            self._knot(t0 + duration * u[k], values[k], velocities[k])
        self.departures[-1] = np.zeros_like(q0)
        self.labels.append((segment.label, t0, t0 + duration))

    def _path(self, segment, start, t0):
        """The path of a task move from the tool pose ``start``."""
        points = [("position", segment.position)]
        if isinstance(segment, MoveCircular):
            points.append(("via position", segment.via))
        for name, point in points:
            distance = float(np.linalg.norm(point))
            if distance > self.tool.reach * (1 + 1e-9):
                raise self._error(segment, t0, f"the {name} is out of reach: "
                                  f"{distance:.4g} m from the base, and no pose of "
                                  f"the tool is farther than {self.tool.reach:.4g} m "
                                  f"(a length in another unit?)")
        end_rotation = start[:4] if segment.rotation is None else segment.rotation
        try:
            if isinstance(segment, MoveLinear):
                return LinePath(start, segment.position, end_rotation)
            return ArcPath(start, segment.via, segment.position, end_rotation,
                           segment.via_rotation)
        except InputError as error:
            raise self._error(segment, t0, str(error)) from None

    def _task_knots(self, segment, path, t0, duration, q0, count):
        """``(u, joint values, velocities, velocity leaving q0)`` of a
        task-space segment at ``count`` knots, or more where needed.

        First a guide, knot by knot at ``GUIDE_RATE``, each solved from the
        last one moved on by its velocity; then all the knots at once, each
        from the guide's interpolation, twice as many until the tool stays
        on its path between them too.
        """
        start = q0[self.order]
        kept = program_configuration.kept(self.tool, segment, start,
                                          lambda m: self._error(segment, t0, m))
        leaving = self._velocities(path, np.zeros(1), duration,
                                   self.tool.jacobian(start[None]))[0]
        guide_count = max(1, math.ceil(duration * GUIDE_RATE - 1e-9))
        guide_u = np.arange(1, guide_count + 1) / guide_count
        guide_q, guide_v = self._guide(segment, path, t0, duration, start, leaving,
                                       guide_u, kept)
        guide = SampledTrajectory(
            self.tool.joint_names, t0 + duration * np.concatenate([[0.0], guide_u]),
            np.vstack([start, guide_q]), np.vstack([leaving, guide_v]),
            np.vstack([leaving, guide_v]), source=self.source)
        for _ in range(REFINEMENTS + 1):
            u = np.arange(1, count + 1) / count
            values, velocities = self._solve_all(segment, path, t0, duration, u,
                                                 guide.sample(t0 + duration * u)[0], kept)
            worst = self._worst_between(path, start, values, velocities, leaving,
                                        duration, u)
            if worst <= PATH_TOLERANCE / 2:
                back = np.argsort(self.order)   # the tool model's order -> ours
                return u, values[:, back], velocities[:, back], leaving[back]
            count *= 2
            self._budget(segment, t0, count)
        raise self._error(segment, t0, f"the tool leaves its path by {worst:.2g} "
                          f"between knots {count / 2 / duration:g} per second: "
                          f"the arm moves too fast here")

    def _guide(self, segment, path, t0, duration, q, velocity, u, kept):
        values, velocities = [], []
        s, _ = time_law(u, self.law)
        t_previous = t0
        for k in range(len(u)):
            t = t0 + duration * u[k]
            guess = q + velocity * (t - t_previous)
            result = self.tool.solve(path.pose(s[k]), guess, kept, KNOT_TOLERANCE)
            if not result.success:
                raise self._error(segment, t, self.tool.why_unsolved(
                    result, path.pose(s[k]), kept))
            jacobian = self.tool.jacobian(result.q[None])
            s_previous = s[k - 1] if k else 0.0
            self._check(segment, t, result.q[None], guess[None], jacobian, t_previous,
                        lambda i, q=q, s0=s_previous, s1=s[k], dt=t - t_previous:
                        self._too_fast(path, q, s0, s1, dt, i, kept))
            q, t_previous = result.q, t
            velocity = self._velocities(path, u[k:k + 1], duration, jacobian)[0]
            values.append(q)
            velocities.append(velocity)
        return np.array(values), np.array(velocities)

    def _solve_all(self, segment, path, t0, duration, u, seeds, kept):
        s, _ = time_law(u, self.law)
        targets = path.pose(s)
        result = self.tool.solve(targets, seeds, kept, KNOT_TOLERANCE)
        failed = np.flatnonzero(~result.success)
        if failed.size:
            k = failed[0]
            single = self.tool.solve(targets[k], seeds[k], kept, KNOT_TOLERANCE)
            raise self._error(segment, t0 + duration * u[k],
                              self.tool.why_unsolved(single, targets[k], kept))
        jacobian = self.tool.jacobian(result.q)
        self._check(segment, t0 + duration * u, result.q, seeds, jacobian)
        return result.q, self._velocities(path, u, duration, jacobian)

    def _check(self, segment, times, q, expected, jacobian, since=None,
               too_fast=None):
        """No knot far from where it was expected (another configuration
        of the arm, or a move too fast for its knots: ``too_fast(joint
        index)`` says which, a message or None), none near a singularity
        (``jacobian``: the tool's at ``q``)."""
        times = np.atleast_1d(times)
        jump = np.abs(q - expected)
        if jump.max() > JUMP:
            k, i = np.unravel_index(int(np.argmax(jump)), jump.shape)
            speed = too_fast(i) if too_fast else None
            if speed:
                raise self._error(segment, times[k], speed)
            when = "" if since is None else f" from t = {since:.3f} s"
            raise self._error(segment, times[k], f"{self.tool.joint_names[i]} would "
                              f"jump by {jump[k, i]:.3g}{when}: the path takes the "
                              f"arm through a singularity or into another "
                              f"configuration")
        sigma = smallest_singular_value(jacobian)
        if sigma.min() < SINGULAR_BELOW:
            k = int(np.argmin(sigma))
            raise self._error(segment, times[k], f"the arm is at a singularity (the "
                              f"Jacobian's smallest singular value is {sigma[k]:.2g}, "
                              f"below {SINGULAR_BELOW:g})")

    def _too_fast(self, path, q, s0, s1, dt, i, kept):
        """Why a joint jumped between two knots ``dt`` s apart when small
        steps along the path follow it there (else None): too fast."""
        end = self.tool.follows(path, q, s0, s1, JUMP, KNOT_TOLERANCE, kept)
        if end is None:
            return None
        unit = "m" if self.tool.joints[i].type == "prismatic" else "rad"
        return (f"too fast: {self.tool.joint_names[i]} moves "
                f"{abs(end[i] - q[i]):.3g} {unit} in {dt:.3g} s here; give the "
                f"segment a longer duration or a lower speed")

    def _velocities(self, path, u, duration, jacobian):
        """Joint velocities ``(K, n)`` giving the tool the path's twist at
        ``u`` (least squares, in the tool model's joint order; ``jacobian``:
        the tool's at the knots)."""
        s, ds = time_law(u, self.law)
        twists = path.rate(s) * (ds / duration)[:, None]
        return (np.linalg.pinv(jacobian) @ twists[:, :, None])[:, :, 0]

    def _worst_between(self, path, q0, values, velocities, leaving, duration, u):
        """The largest distance (m or rad) from the path of the tool at the
        middle of each interval between knots, as playback interpolates."""
        knots = np.vstack([q0[None], values])
        starts = np.vstack([leaving[None], velocities[:-1]])
        step = duration / len(u)
        middle = 0.5 * (knots[:-1] + knots[1:]) + step / 8 * (starts - velocities)
        poses = self.tool.pose(middle[:, self.order])
        s, _ = time_law(u - 0.5 / len(u), self.law)
        return farthest(poses, path.pose(s))

    def trajectory(self):
        return SampledTrajectory(self.names, self.times, self.positions,
                                 self.departures, self.arrivals, self.interpolation,
                                 self.source, self.labels, self.carried.attachments)
