"""A sampled program with some of its moves made as fast as the joint
limits allow: ``retime_program``.

Each such move keeps its path (its knots, ``retiming.HermitePath``) and
gets the fastest timing from rest to rest within the velocity and
acceleration limits times its scale (``retiming.fastest``); it stops at
its ends as every move of the quintic law does, where a gripper acts and
paths meet at corners. The other segments keep their timing and move later
or earlier with the moves before them, and so do the attach and detach
events.
"""

import numpy as np

from ..algebra.errors import InputError
from .trajectory import SampledTrajectory

INSTALL = ("moves as fast as the limits allow need toppra 0.6 (TOPP-RA): pip install "
           "-r tools/requirements.txt (toppra==0.6.10; ./run setup does it in .ws/venv)")


def timing_limits(limits, names):
    """The ``JointLimits`` (``limits``, or None) of the joints ``names`` for
    moves as fast as the limits allow; ``InputError`` if there are none, or
    a joint has no acceleration limit."""
    if limits is None:
        raise InputError("needs the joints' acceleration limits (a MoveIt-style "
                         "joint_limits.yaml: dq-fk --limits, the player's ~limits)")
    if not all(hasattr(limits, key) for key in ("names", "velocity", "acceleration")):
        raise InputError(f"needs the joints' acceleration limits, a JointLimits; "
                         f"got {type(limits).__name__}")
    where = limits.sources.get("acceleration", "the model")
    unlimited = [n for n in names if n not in limits.names or
                 not np.isfinite(limits.acceleration[limits.names.index(n)])]
    if unlimited:
        raise InputError(f"needs an acceleration limit for every joint; "
                         f"{', '.join(unlimited)} has none in {where}")
    return limits.select(names)


def retime_program(trajectory, scales, limits):
    """``trajectory`` (a sampled program) with the segments whose labels
    ``scales`` maps to a scale (0 to 1] retimed within ``limits``
    (``JointLimits`` of its joints and maybe others)."""
    old, source = trajectory, trajectory.source
    try:
        limits = timing_limits(limits, old.joint_names)
    except InputError as error:
        raise InputError(f"{source}: {error}") from None
    try:   # (toppra is needed only here: import dq_fk runs without it)
        from .retiming import HermitePath, fastest
    except ImportError:
        raise InputError(f"{source}: {INSTALL}") from None
    # Chunks of knots (times, positions, departures, arrivals); the last
    # knot's departure is set by the segment that leaves it.
    chunks = [(old.times[:1], old.positions[:1], old.departures[:1].copy(),
               old.arrivals[:1])]
    segments, old_ends, new_ends = [], [old.times[0]], [old.times[0]]
    for label, t0, t1 in old.segments:
        i, j = np.searchsorted(old.times, [t0, t1])
        start = new_ends[-1]
        if label in scales:
            path = HermitePath(*(array[i:j + 1] for array in
                                 (old.times, old.positions, old.departures, old.arrivals)))
            result = fastest(path, limits.velocity, limits.acceleration, scales[label])
            if result is None:
                raise InputError(f"{source}: {label}: no timing within the joint "
                                 f"limits follows this path (toppra found none)")
            steps, values, velocities = result
            chunks[-1][2][-1] = velocities[0]
            chunk = (start + steps[1:], values[1:], velocities[1:].copy(), velocities[1:])
            end = start + steps[-1]
        else:
            chunks[-1][2][-1] = old.departures[i]
            chunk = (start + (old.times[i + 1:j + 1] - t0), old.positions[i + 1:j + 1],
                     old.departures[i + 1:j + 1].copy(), old.arrivals[i + 1:j + 1])
            end = start + (t1 - t0)
        if len(chunk[0]):
            chunks.append(chunk)
        segments.append((label, start, end))
        old_ends.append(t1)
        new_ends.append(end)
    chunks[-1][2][-1] = old.departures[-1]
    attachments = [(float(np.interp(t, old_ends, new_ends)), *rest)
                   for t, *rest in old.attachments]
    times, positions, departures, arrivals = (np.concatenate(arrays)
                                              for arrays in zip(*chunks))
    return SampledTrajectory(old.joint_names, times, positions, departures, arrivals,
                             old.interpolation, source, segments, attachments)
