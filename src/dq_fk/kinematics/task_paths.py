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

from ..algebra.dual_quaternion import (dq_from_rotation_translation, dq_log,
                                       position, sclerp)
from ..algebra.errors import InputError
from ..algebra.quaternion import quat_conjugate, quat_multiply, rotate_vectors

# Points closer than this (m) are one point; an arc whose three points are
# this close to a line has no circle.
COINCIDENT = 1e-9


class Rotation:
    """ScLERP from rotation ``r0`` to ``r1`` (unit quaternions, w first)."""

    def __init__(self, r0, r1):
        self.start = _pure_rotation(r0)
        self.end = _pure_rotation(r1)
        # the shorter way's angular velocity per unit s: constant, and the
        # same in the base frame all the way (the axis does not turn)
        body = 2.0 * dq_log(np.concatenate([quat_multiply(quat_conjugate(r0), r1),
                                            np.zeros(4)]))[1:4]
        self.angular = rotate_vectors(r0, body)

    def at(self, s):
        """The rotations ``(..., 4)`` at ``s`` ``(...)``."""
        return sclerp(self.start, self.end, s)[..., :4]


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
        twist = np.concatenate([self.p1 - self.p0, self.rotation.angular])
        return np.broadcast_to(twist, s.shape + (6,)).copy()


class ArcPath:
    """The circle through ``start``'s position, ``via`` and ``end_position``,
    from the start through the via point to the end (less than a full turn).

    The orientation goes from ``start``'s to ``end_rotation``, through
    ``via_rotation`` at the via point if one is given.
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
        if via_rotation is None:
            self.rotations = [(0.0, 1.0, Rotation(start[:4], end_rotation))]
        else:
            split = self.via_angle / self.angle
            self.rotations = [(0.0, split, Rotation(start[:4], via_rotation)),
                              (split, 1.0, Rotation(via_rotation, end_rotation))]

    def _angle(self, p):
        d = p - self.centre
        angle = math.atan2(float(np.dot(d, self.e2)), float(np.dot(d, self.e1)))
        return angle if angle > 0 else angle + 2 * math.pi

    def _pieces(self, s):
        """Per value of ``s``: the piece of the orientation, and ``s`` within it."""
        index = np.zeros(s.shape, dtype=int)
        if len(self.rotations) == 2:
            index = (s > self.rotations[0][1]).astype(int)
        low = np.array([r[0] for r in self.rotations])[index]
        high = np.array([r[1] for r in self.rotations])[index]
        return index, (s - low) / (high - low), high - low

    def pose(self, s):
        """Poses ``(..., 8)`` at ``s`` ``(...)``, 0 to 1."""
        s = np.asarray(s, dtype=float)
        phi = (s * self.angle)[..., None]
        p = self.centre + self.radius * (np.cos(phi) * self.e1 + np.sin(phi) * self.e2)
        index, local, _ = self._pieces(s)
        rotation = np.where(index[..., None] == 0, self.rotations[0][2].at(local),
                            self.rotations[-1][2].at(local))
        return dq_from_rotation_translation(rotation, p)

    def rate(self, s):
        """Twists per unit s ``(..., 6)``: velocity, then angular velocity."""
        s = np.asarray(s, dtype=float)
        phi = (s * self.angle)[..., None]
        velocity = self.radius * self.angle * (-np.sin(phi) * self.e1
                                               + np.cos(phi) * self.e2)
        index, _, width = self._pieces(s)
        angular = np.array([r[2].angular for r in self.rotations])[index]
        return np.concatenate([velocity, angular / width[..., None]], axis=-1)
