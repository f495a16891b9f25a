"""The world around the robot: named obstacles, and the objects it carries.

A ``Scene`` is a tuple of ``Obstacle``s, each a shape (``geometry.Part``:
the shape at its pose) in a ``frame``, a link of the robot (None: the
robot's root link, where a scene file puts it by default). An obstacle in
a moving link's frame moves with that link. ``touch_links`` are the links
or other objects it may touch (a pedestal the base stands on, the table a
part is picked from), as MoveIt's allowed-collision matrix allows them.

Like MoveIt's attached objects, an obstacle can be attached to a link
while the robot carries it (``attach``): from then on it keeps its pose in
that link, moves with it, may touch it (and the links fixed to it), and is
checked against everything else; ``detach`` leaves it where it is. A scene
never changes: both return a new one.

Names are unique; every problem is one ``InputError`` naming the object.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from ..algebra.dual_quaternion import dq_inverse, dq_multiply
from ..algebra.errors import InputError
from ..kinematics import file_readers
from .geometry import HalfSpace, Part


@dataclass(frozen=True, eq=False)
class Obstacle:
    name: str
    part: Part                        # the shape at its pose in ``frame``
    frame: str = None                 # a link of the robot; None: its root
    touch_links: tuple = ()
    attached_to: str = None           # the link that carries it, while it does
    source: str = field(default="scene", compare=False)

    @property
    def shape(self):
        return self.part.shape


class Scene:
    """Named obstacles (``obstacles``, in the file's order), some attached."""

    def __init__(self, obstacles=(), source="scene"):
        self.source = str(source)
        self.obstacles = tuple(obstacles)
        names = [o.name for o in self.obstacles]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise InputError(f"{self.source}: objects: names repeat: {', '.join(repeated)}")
        self.by_name = {o.name: o for o in self.obstacles}

    @classmethod
    def from_file(cls, path):
        """The scene of a YAML scene file (read by ``dq_fk.description``)."""
        return file_readers.read("scene", path)

    def __len__(self):
        return len(self.obstacles)

    def __iter__(self):
        return iter(self.obstacles)

    def obstacle(self, name):
        try:
            return self.by_name[name]
        except KeyError:
            known = ", ".join(self.by_name) or "none"
            raise InputError(f"{self.source}: no object {name!r} (the scene has: "
                             f"{known})") from None

    def attached(self):
        return [o for o in self.obstacles if o.attached_to is not None]

    def attach(self, name, link, dq_link_object):
        """The scene with ``name`` carried by ``link`` at ``dq_link_object``
        (its pose in the link's frame). See ``CollisionModel.attach`` for
        the pose an object has where it stands."""
        obstacle = self.obstacle(name)
        if isinstance(obstacle.shape, HalfSpace):
            raise InputError(f"{self.source}: object {name!r}: a half-space cannot "
                             f"be carried")
        if obstacle.attached_to is not None:
            raise InputError(f"{self.source}: object {name!r} is already attached "
                             f"to {obstacle.attached_to!r}")
        moved = replace(obstacle, part=Part(obstacle.shape, dq_link_object),
                        frame=link, attached_to=link)
        return self._with(moved)

    def detach(self, name, dq_frame_object, frame=None):
        """The scene with ``name`` left at ``dq_frame_object`` in ``frame``
        (None: the root), no longer carried."""
        obstacle = self.obstacle(name)
        if obstacle.attached_to is None:
            raise InputError(f"{self.source}: object {name!r} is not attached")
        moved = replace(obstacle, part=Part(obstacle.shape, dq_frame_object),
                        frame=frame, attached_to=None)
        return self._with(moved)

    def _with(self, moved):
        return Scene([moved if o.name == moved.name else o for o in self.obstacles],
                     self.source)


def relative_pose(dq_root_link, dq_root_object):
    """``dq_link_object``: an object's pose in a link, from both in the root."""
    return dq_multiply(dq_inverse(np.asarray(dq_root_link)), np.asarray(dq_root_object))
