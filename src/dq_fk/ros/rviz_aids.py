"""What the transform publisher draws in RViz beside /tf, without ROS: frame
labels that stay readable, and the tool's trail.

RViz's TF display writes each frame's name at its origin, so the names of
frames closer than a name is wide lie on each other: LIRL15's spherical
wrist puts link_4 and link_5 on one point and link_6 0.1 m from it, link_3
0.11 m from link_2; and link_6's name covered the tool, where the teleop's
marker is to be grabbed. ``frame_labels`` gives one label to frames within
``GROUP_DISTANCE`` of the first of them ("link_4, link_5, link_6"), at
that frame, lifted ``LABEL_LIFT`` above it.

RViz's trail of a link starts where the link is drawn before its first
transform, the base's origin, so a segment ran from the base to the tool
at start-up. ``Trail`` keeps the tool's path from its first real pose on,
its last ``length`` metres, as RViz keeps a link's.
"""

import math

GROUP_DISTANCE = 0.15   # m: about a label's width (messages.frame_markers' text)
LABEL_LIFT = 0.06       # m, along the root's z axis
TRAIL_STEP = 0.002      # m the tool moves before the trail takes a point


def frame_labels(origins, group_distance=GROUP_DISTANCE, lift=LABEL_LIFT):
    """``[(text, (x, y, z))]`` of ``origins`` (``[(frame, (x, y, z))]``, in
    the root): frames within ``group_distance`` of a group's first share
    its label, named in the order given."""
    groups = []
    for name, point in origins:
        for group in groups:
            if math.dist(group[1], point) <= group_distance:
                group[0].append(name)
                break
        else:
            groups.append(([name], tuple(point)))
    return [(", ".join(names), (x, y, z + lift)) for names, (x, y, z) in groups]


class Trail:
    """The last ``length`` metres of a path, a point each ``step`` metres."""

    def __init__(self, length, step=TRAIL_STEP):
        self.length, self.step = length, step
        self.points = []
        self._lengths = []     # of the segments between the points
        self._total = 0.0

    def add(self, point):
        """Take ``point`` if the path moved ``step`` since the last; True if taken."""
        point = tuple(float(v) for v in point)
        if self.points:
            segment = math.dist(self.points[-1], point)
            if segment < self.step:
                return False
            self._lengths.append(segment)
            self._total += segment
        self.points.append(point)
        while self._total > self.length and self._lengths:
            self._total -= self._lengths.pop(0)
            self.points.pop(0)
        return True
