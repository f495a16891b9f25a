"""The tool paths of task-space moves, in the base frame.

A path takes the tool from its start pose (``s = 0``) to an end pose
(``s = 1``): the position along a straight line (``LinePath``,
``move_linear``) or a circular arc through a via point (``ArcPath``,
``move_circular``), the orientation by ScLERP of the rotations (between two
pure rotations ScLERP is the rotation at constant angular velocity about one
axis, the shorter way round). ``pose(s)`` gives the unit dual quaternion,
``rate(s)`` the tool's twist per unit of ``s``: the velocity of the tool
point and the angular velocity, both in the base frame (the order of
``jacobian``'s rows).

A path that cannot be made (a via point on the line through the ends, or
on an end) raises ``InputError``; the caller adds which segment.
"""

import math

import numpy as np

from ..algebra.dual_quaternion import (dq_exp, dq_from_rotation_translation,
                                       dq_log, position, sclerp)
from ..algebra.errors import InputError
from ..algebra.quaternion import quat_conjugate, quat_multiply, rotate_vectors

# Points closer than this (m) are one point; an arc whose three points are
# this close to a line has no circle.
COINCIDENT = 1e-9


class Rotation:
    """ScLERP from rotation ``r0`` to ``r1`` (unit quaternions, w first),
    bent smoothly through ``via`` at ``s = split`` if given.

    The bend is a rotation ``C(s)`` applied after the ScLERP rotation
    ``A(s)``: ``r(s) = A(s) C(s)``, ``C = exp(b(s) bend / 2)``, where
    ``bend`` is the rotation (axis times angle, in ``A(split)``'s frame)
    from ``A(split)`` to ``via`` and ``b`` rises from 0 at ``s = 0`` to 1 at
    ``split`` and falls back to 0 at ``s = 1`` as ``sin^2``, with zero slope
    at all three: the tool passes through ``via`` and its angular velocity
    changes without a jump (two ScLERPs meeting at the via point turned it
    abruptly there, a corner no playback of knots can follow).
    """

    def __init__(self, r0, r1, via=None, split=None):
        self.start = _pure_rotation(r0)
        self.end = _pure_rotation(r1)
        # the shorter way's angular velocity per unit s: constant, and the
        # same in the base frame all the way (the axis does not turn)
        body = 2.0 * dq_log(np.concatenate([quat_multiply(quat_conjugate(r0), r1),
                                            np.zeros(4)]))[1:4]
        self.angular = rotate_vectors(r0, body)
        self.bend = None
        if via is not None:
            self.split = split
            deviation = quat_multiply(quat_conjugate(self._straight(split)), via)
            self.bend = 2.0 * dq_log(_pure_rotation(deviation))[1:4]

    def _straight(self, s):
        return sclerp(self.start, self.end, s)[..., :4]

    def _bump(self, s):
        """``(b(s), db/ds)``."""
        rising = s <= self.split
        width = np.where(rising, self.split, 1.0 - self.split)
        x = 0.5 * math.pi * np.where(rising, s, 1.0 - s) / width
        slope = 0.5 * math.pi / width * np.where(rising, 1.0, -1.0)
        return np.sin(x) ** 2, np.sin(2.0 * x) * slope

    def at(self, s):
        """The rotations ``(..., 4)`` at ``s`` ``(...)``."""
        straight = self._straight(s)
        if self.bend is None:
            return straight
        b, _ = self._bump(s)
        half = np.concatenate([np.zeros(np.shape(s) + (1,)), 0.5 * b[..., None] * self.bend,
                               np.zeros(np.shape(s) + (4,))], axis=-1)
        return quat_multiply(straight, dq_exp(half)[..., :4])

    def rate(self, s):
        """The angular velocities ``(..., 3)`` per unit s, base frame."""
        angular = np.broadcast_to(self.angular, np.shape(s) + (3,))
        if self.bend is None:
            return angular.copy()
        _, slope = self._bump(s)
        return angular + rotate_vectors(self._straight(s), slope[..., None] * self.bend)


def _pure_rotation(r):
    return np.concatenate([np.asarray(r, dtype=float), np.zeros(4)])


class LinePath:
    """A straight line from ``start`` (a pose) to ``end_position``, the
    orientation from ``start``'s to ``end_rotation``."""

    def __init__(self, start, end_position, end_rotation):
        self.p0 = position(start)
        self.p1 = np.asarray(end_position, dtype=float)
        self.rotation = Rotation(start[:4], end_rotation)
        self.length = float(np.linalg.norm(self.p1 - self.p0))

    def pose(self, s):
        """Poses ``(..., 8)`` at ``s`` ``(...)``, 0 to 1."""
        s = np.asarray(s, dtype=float)
        return dq_from_rotation_translation(
            self.rotation.at(s), self.p0 + s[..., None] * (self.p1 - self.p0))

    def rate(self, s):
        """Twists per unit s ``(..., 6)``: velocity, then angular velocity."""
        s = np.asarray(s, dtype=float)
        velocity = np.broadcast_to(self.p1 - self.p0, s.shape + (3,))
        return np.concatenate([velocity, self.rotation.rate(s)], axis=-1)


class ArcPath:
    """The circle through ``start``'s position, ``via`` and ``end_position``,
    from the start through the via point to the end (less than a full turn).

    The orientation goes from ``start``'s to ``end_rotation``, through
    ``via_rotation`` at the via point if one is given (``Rotation``'s bend).
    """

    def __init__(self, start, via, end_position, end_rotation, via_rotation=None):
        a = position(start)
        b, c = np.asarray(via, dtype=float), np.asarray(end_position, dtype=float)
        for name, (p, q) in (("via and start", (a, b)), ("via and end", (b, c)),
                             ("start and end", (a, c))):
            if np.linalg.norm(p - q) < COINCIDENT:
                raise InputError(f"the {name} positions are the same point: an "
                                 f"arc needs three distinct points")
        u, w = b - a, c - a
        normal = np.cross(u, w)
        area = float(np.linalg.norm(normal))
        if area < COINCIDENT * max(np.linalg.norm(u), np.linalg.norm(w)):
            raise InputError("the via position is on the line through the start "
                             "and the end: no circle passes through all three")
        self.centre = a + (np.dot(u, u) * np.cross(w, normal)
                           + np.dot(w, w) * np.cross(normal, u)) / (2 * area ** 2)
        self.radius = float(np.linalg.norm(a - self.centre))
        self.axis = normal / area
        self.e1 = (a - self.centre) / self.radius
        self.e2 = np.cross(self.axis, self.e1)
        # a, b, c turn positively about ``axis``: b comes before c
        self.via_angle, self.angle = self._angle(b), self._angle(c)
        self.length = self.radius * self.angle
        self.rotation = Rotation(start[:4], end_rotation, via_rotation,
                                 self.via_angle / self.angle)

    def _angle(self, p):
        d = p - self.centre
        angle = math.atan2(float(np.dot(d, self.e2)), float(np.dot(d, self.e1)))
        return angle if angle > 0 else angle + 2 * math.pi

    def pose(self, s):
        """Poses ``(..., 8)`` at ``s`` ``(...)``, 0 to 1."""
        s = np.asarray(s, dtype=float)
        phi = (s * self.angle)[..., None]
        p = self.centre + self.radius * (np.cos(phi) * self.e1 + np.sin(phi) * self.e2)
        return dq_from_rotation_translation(self.rotation.at(s), p)

    def rate(self, s):
        """Twists per unit s ``(..., 6)``: velocity, then angular velocity."""
        s = np.asarray(s, dtype=float)
        phi = (s * self.angle)[..., None]
        velocity = self.radius * self.angle * (-np.sin(phi) * self.e1
                                               + np.cos(phi) * self.e2)
        return np.concatenate([velocity, self.rotation.rate(s)], axis=-1)


def farthest(poses, expected):
    """The largest distance (m or rad) between ``poses (N, 8)`` and
    ``expected``, in position or in rotation."""
    position_error = np.linalg.norm(position(poses) - position(expected), axis=1)
    relative = quat_multiply(quat_conjugate(poses[:, :4]), expected[:, :4])
    rotation_error = 2 * np.arctan2(np.linalg.norm(relative[:, 1:], axis=1),
                                    np.abs(relative[:, 0]))
    return float(max(position_error.max(), rotation_error.max()))
