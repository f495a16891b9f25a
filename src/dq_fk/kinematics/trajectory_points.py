"""A trajectory as the points a joint trajectory controller takes, and the
checks that a controller makes of such points.

``controller_points`` gives every joint of the robot at every knot of a
trajectory, so that a controller interpolating them as
``joint_splines`` does (ros_control's ``joint_trajectory_controller``)
moves the joints as the trajectory player plays them:

* waypoints with the quintic time law: positions, with velocities and
  accelerations zero, which the controller's quintic makes into the same
  ``10 u^3 - 15 u^4 + 6 u^5`` (exactly);
* waypoints with the linear law: positions only, which it joins by lines
  (exactly);
* a program (``SampledTrajectory``, cubic Hermite between knots 10 ms
  apart): positions, velocities and accelerations. The velocity is the
  knot's, or where two segments of the linear law meet (the velocity
  jumps) the mean of the two; the acceleration, which a cubic Hermite does
  not keep continuous, is the mean of the cubics' on either side, and zero
  where the joints are at rest on both sides (a stop of the quintic law).
  The controller's quintics then keep the acceleration continuous, and
  stay within 1e-9 m of the player's cubics on LIRL15's programs; where
  the velocity jumps no controller can follow (``largest_velocity_jump``).

Joints the trajectory does not name are held where the player holds them.

``point_problems`` is what a controller refuses in such points (the
simulated controller answers with it; the player checks its goal with it
before sending).
"""

import collections

import numpy as np

from .trajectory import SampledTrajectory, held_value

ControllerPoints = collections.namedtuple(
    "ControllerPoints", "names times positions velocities accelerations")


def controller_points(trajectory, joints):
    """``ControllerPoints`` of ``trajectory`` for the robot's ``joints``
    (objects with ``name``, ``lower``, ``upper``): times ``(K,)`` s from
    the start, positions ``(K, n)``, velocities and accelerations ``(K, n)``
    or None."""
    times = np.array(trajectory.times, dtype=float)
    count = len(times)
    if isinstance(trajectory, SampledTrajectory) and count > 1:
        named = (trajectory.positions,) + _hermite_knots(trajectory)
    elif trajectory.interpolation == "quintic":
        rest = np.zeros(trajectory.positions.shape)
        named = (trajectory.positions, rest, rest)
    else:
        named = (trajectory.positions,)
    column = {name: i for i, name in enumerate(trajectory.joint_names)}
    arrays = [np.zeros((count, len(joints))) for _ in named]
    for index, joint in enumerate(joints):
        if joint.name not in column:
            arrays[0][:, index] = held_value(joint)
            continue
        for array, values in zip(arrays, named):
            array[:, index] = values[:, column[joint.name]]
    arrays += [None] * (3 - len(arrays))
    return ControllerPoints([j.name for j in joints], times, *arrays)


def _hermite_knots(trajectory):
    """Velocities and accelerations ``(K, n)`` at the knots of a
    ``SampledTrajectory``: each the mean of the two sides' where they differ."""
    span = np.diff(trajectory.times)[:, None]
    p, departures, arrivals = (trajectory.positions, trajectory.departures,
                               trajectory.arrivals)
    step = p[1:] - p[:-1]
    m0, m1 = departures[:-1] * span, arrivals[1:] * span
    # The cubic's second derivative at the start and the end of each segment.
    leaving = (6 * step - 4 * m0 - 2 * m1) / span ** 2
    arriving = (-6 * step + 2 * m0 + 4 * m1) / span ** 2
    velocities = 0.5 * (departures + arrivals)
    velocities[0], velocities[-1] = departures[0], arrivals[-1]
    accelerations = np.empty_like(p)
    accelerations[0], accelerations[-1] = leaving[0], arriving[-1]
    accelerations[1:-1] = 0.5 * (leaving[1:] + arriving[:-1])
    # At rest on both sides the quintic law stops with no acceleration;
    # the cubics' estimate there is off by the knot spacing.
    accelerations[~np.any(departures, axis=1) & ~np.any(arrivals, axis=1)] = 0.0
    return velocities, accelerations


def largest_velocity_jump(trajectory):
    """``(jump, time, joint name)`` of the largest difference between the
    velocity arriving at a knot and the one leaving it (rad/s or m/s), where
    segments of the linear law meet; None for a trajectory without such
    jumps. No controller follows a jump: the arm leaves the path there."""
    if not isinstance(trajectory, SampledTrajectory):
        return None
    jumps = np.abs(trajectory.departures - trajectory.arrivals)
    k, i = np.unravel_index(np.argmax(jumps), jumps.shape)
    if jumps[k, i] == 0:
        return None
    return float(jumps[k, i]), float(trajectory.times[k]), trajectory.joint_names[i]


def point_problems(names, times, positions, velocities, accelerations, joints):
    """What a controller of ``joints`` refuses in these points, or None.

    ``(kind, text)``: kind ``"joints"`` when the names are not those of
    ``joints`` (each once, in any order), ``"goal"`` for everything else:
    no points, a number of values that is not the number of joints, a time
    that is negative, not finite or not after the one before, a value that
    is not finite, a position outside its joint's limits. ``times (K,)``;
    ``positions``, ``velocities``, ``accelerations`` ``(K, n)`` arrays in
    the order of ``names``, or for the last two None, or lists of rows
    (whose lengths then differ). The text names the point and the joint.
    """
    expected = [j.name for j in joints]
    repeated = sorted({n for n in names if list(names).count(n) > 1})
    unknown = [n for n in names if n not in expected]
    missing = [n for n in expected if n not in names]
    if repeated or unknown or missing:
        parts = [f"{label}: {', '.join(which)}" for label, which in
                 (("repeated", repeated), ("unknown", unknown), ("missing", missing))
                 if which]
        return "joints", (f"the trajectory's joints are not the controller's "
                          f"({', '.join(expected)}): {'; '.join(parts)}")
    times = np.asarray(times, dtype=float)
    if times.size == 0:
        return "goal", "the trajectory has no points"
    if velocities is None and accelerations is not None:
        return "goal", "the points give accelerations without velocities"
    for field, values in (("positions", positions), ("velocities", velocities),
                          ("accelerations", accelerations)):
        if values is None and field != "positions":
            continue
        problem = _values_problem(field, values, len(times), names)
        if problem:
            return "goal", problem
    bad = np.flatnonzero(~np.isfinite(times) | (times < 0))
    if bad.size:
        return "goal", (f"points[{bad[0]}].time_from_start: {times[bad[0]]!r} "
                        f"is not a time from the start")
    bad = np.flatnonzero(np.diff(times) <= 0) + 1
    if bad.size:
        k = bad[0]
        return "goal", (f"points[{k}].time_from_start: {times[k]:.9g} s is not after "
                        f"points[{k - 1}]'s {times[k - 1]:.9g} s")
    return _limit_problem(np.asarray(positions, dtype=float), names,
                          {j.name: j for j in joints})


def _values_problem(field, values, count, names):
    rows = values if isinstance(values, list) else list(values)
    if len(rows) != count:
        return f"{len(rows)} rows of {field} for {count} points"
    for k, row in enumerate(rows):
        if len(row) != len(names):
            return (f"points[{k}].{field}: {len(row)} values for "
                    f"{len(names)} joints")
    array = np.asarray(rows, dtype=float)
    bad = np.argwhere(~np.isfinite(array))
    if bad.size:
        k, i = bad[0]
        return f"points[{k}].{field} ({names[i]}): {array[k, i]!r} is not finite"
    return None


def _limit_problem(positions, names, joints):
    for i, name in enumerate(names):
        joint = joints[name]
        for bound, outside, label in ((joint.lower, positions[:, i] < joint.lower, "lower"),
                                      (joint.upper, positions[:, i] > joint.upper, "upper")):
            if outside.any():
                k = int(np.flatnonzero(outside)[0])
                return "goal", (f"points[{k}].positions ({name}): {positions[k, i]:.9g} "
                                f"is beyond its {label} limit {bound:.9g}")
    return None
