"""The events of a robot program that take no time: ``Attach`` and ``Detach``.

From an ``Attach`` to the ``Detach`` of the same object the robot carries
it on a link (a part gripped by the tool). ``Carried`` keeps which objects
are carried while a program is sampled and lists the events with their
times, ``(time, "attach" or "detach", object, link, label)``, as the
``attachments`` of the ``SampledTrajectory``; the collision checks move the
object with its link between them (``collision.model.CollisionModel.scenes_along``).
"""

from dataclasses import dataclass

from ..algebra.errors import InputError


@dataclass
class Attach:
    label: str
    object: str
    link: str


@dataclass
class Detach:
    label: str
    object: str


EVENTS = (Attach, Detach)


class Carried:
    """The objects carried so far, and the events that carried them."""

    def __init__(self):
        self.attachments = []
        self._links = {}          # object -> link

    def record(self, event, t):
        """Record ``event`` at time ``t``; ``InputError`` if it makes no sense."""
        if isinstance(event, Attach):
            if event.object in self._links:
                raise InputError(f"{event.object!r} is already attached "
                                 f"(to {self._links[event.object]!r})")
            self._links[event.object] = event.link
            self.attachments.append((t, "attach", event.object, event.link, event.label))
        else:
            if event.object not in self._links:
                raise InputError(f"{event.object!r} is not attached")
            link = self._links.pop(event.object)
            self.attachments.append((t, "detach", event.object, link, event.label))
