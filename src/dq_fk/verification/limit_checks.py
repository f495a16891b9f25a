"""Does any joint go beyond its position, velocity, acceleration or jerk limit?

Each derivative is exact (``motion.Motion``), evaluated through every piece
of the trajectory at most ``STEP`` apart and at both ends of each piece; a
limit is broken where a value passes it by more than ``RELATIVE`` of it
(``ABSOLUTE`` for positions). One ``Violation`` covers each stretch of time
a joint stays beyond one limit: where it starts, where it is worst and by
how much. Where the velocity steps (linear segments meeting), the
acceleration is unbounded: a ``Violation`` of the acceleration limit there,
of value ``inf``, whose ``step`` says by how much; where a loop jumps from
its end back to its start, the velocity is: ``jump`` says how far.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics.joint_limits import KINDS

STEP = 1e-3            # s between the instants checked inside a piece
RELATIVE = 1e-6        # of a velocity, acceleration or jerk limit
ABSOLUTE = 1e-9        # rad or m, beyond a position limit


@dataclass
class Violation:
    kind: str              # position, velocity, acceleration or jerk
    joint: str
    start: float           # s
    end: float             # s
    time: float            # s: where it is worst
    value: float           # there (signed; inf where the velocity steps)
    limit: float           # the limit it passes (signed as the value)
    step: float = None     # rad/s or m/s: a velocity step, where one is the cause
    jump: float = None     # rad or m: a loop's jump from its end to its start


def check_limits(motion, limits):
    """``[Violation]`` of ``motion`` against ``limits`` (a ``JointLimits`` of
    the motion's joints, in their order), by start time."""
    found = []
    if len(motion.spans):
        times, k, u = motion.sampled(STEP)
        for order, kind in enumerate(KINDS):
            lower, upper = limits.of_kind(kind)
            if not (np.isfinite(lower).any() or np.isfinite(upper).any()):
                continue
            values = motion.at_pieces(k, u, order)
            slack = ABSOLUTE if kind == "position" else RELATIVE * np.abs(upper)
            found += _runs(kind, motion, times, values, lower - slack, upper + slack,
                           lower, upper)
    else:
        found += _runs("position", motion, np.array([motion.start]), motion.rest[None],
                       limits.lower - ABSOLUTE, limits.upper + ABSOLUTE,
                       limits.lower, limits.upper)
    for i in np.flatnonzero(np.abs(motion.loop_jump) > ABSOLUTE):
        if math.isfinite(limits.velocity[i]):
            jump = float(motion.loop_jump[i])
            found.append(Violation("velocity", motion.joints[i].name, motion.end,
                                   motion.end, motion.end, math.copysign(math.inf, jump),
                                   math.copysign(limits.velocity[i], jump), jump=jump))
    for t, i, step in motion.steps:
        bound = limits.acceleration[i]
        if math.isfinite(bound):
            found.append(Violation("acceleration", motion.joints[i].name, t, t, t,
                                   math.copysign(math.inf, step),
                                   math.copysign(bound, step), step))
    return sorted(found, key=lambda v: (v.start, v.joint, v.kind))


def _runs(kind, motion, times, values, low, high, lower, upper):
    """One ``Violation`` per stretch of samples a joint spends beyond its limits."""
    out = []
    beyond = (values < low) | (values > high)
    for i in np.flatnonzero(beyond.any(axis=0)):
        flags = beyond[:, i].astype(np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], flags, [0]])))
        for first, last in zip(edges[::2], edges[1::2] - 1):
            window = values[first:last + 1, i]
            excess = np.maximum(window - upper[i], lower[i] - window)
            worst = first + int(np.argmax(excess))
            value = float(values[worst, i])
            limit = float(upper[i] if value > upper[i] else lower[i])
            out.append(Violation(kind, motion.joints[i].name, float(times[first]),
                                 float(times[last]), float(times[worst]), value, limit))
    return out
