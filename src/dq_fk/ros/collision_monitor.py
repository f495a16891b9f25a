"""What the collision monitor reports, without ROS: the newest joint state, checked.

``CollisionMonitor.take`` keeps only the newest joint state (a subscriber
at 1 kHz costs a store per message); ``check``, called at the monitor's own
rate, checks it once: every pair closer than ``warning`` (exact, the
spheres clearing the rest), or else the clearance, and says which links
collide and which are within the warning distance. Joint values not in a
message keep their last value (at first zero, or the limit nearest to it).
``CollisionMonitorNode`` (``collision_node``) puts it on ROS.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..kinematics.trajectory import held_value

DEFAULT_WARNING = 0.05   # m: the closest pair's line turns orange nearer than this


@dataclass
class Report:
    """One check: ``clearance`` (a ``collision.model.Clearance``) and the
    links that collide."""
    clearance: object
    colliding: set = field(default_factory=set)

    @property
    def in_collision(self):
        return bool(self.colliding)


class CollisionMonitor:
    """Checks the newest joint state of ``model`` in ``scene``."""

    def __init__(self, model, scene=None, warning=DEFAULT_WARNING, backend=None):
        self.model, self.scene, self.warning = model, scene, warning
        self.backend = backend
        joints = model.tree.commanded_joints
        self._column = {j.name: i for i, j in enumerate(joints)}
        self.q = np.array([held_value(j) for j in joints])
        self._latest = None
        self.skipped = 0          # joint states replaced before they were checked

    def take(self, names, positions):
        """Keep this joint state, in place of one not yet checked."""
        if self._latest is not None:
            self.skipped += 1
        self._latest = (names, positions)

    def check(self):
        """A ``Report`` of the newest joint state, or None if none came
        since the last check. A value that is not finite leaves its joint
        where it was (the message is the sender's fault, not the arm's)."""
        latest, self._latest = self._latest, None
        if latest is None:
            return None
        for name, value in zip(*latest):
            column = self._column.get(name)
            if column is not None and math.isfinite(value):
                self.q[column] = value
        near = self.model.near_pairs(self.q, self.scene, within=self.warning,
                                     backend=self.backend)
        report = Report(near[0] if near else
                        self.model.clearance(self.q, self.scene, backend=self.backend))
        robot = set(self.model.links)
        for pair in near:
            if pair.distance <= 0.0:
                report.colliding.update(robot.intersection(pair.pair))
        return report
