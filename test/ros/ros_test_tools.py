"""What the ROS test nodes share: /tf messages as plain records, the stamps
/tf carried, and a wait with a deadline."""

import collections
import time

import rospy
from tf2_msgs.msg import TFMessage


def transform_records(message):
    """``[(stamp ns, parent, child, (x, y, z), (qx, qy, qz, qw))]`` of a TFMessage."""
    records = []
    for t in message.transforms:
        tr, r = t.transform.translation, t.transform.rotation
        records.append((t.header.stamp.to_nsec(), t.header.frame_id, t.child_frame_id,
                        (tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w)))
    return records


def wait_for(condition, what, deadline, step=0.01):
    """Poll ``condition`` until it holds; AssertionError after ``deadline`` s."""
    end = time.monotonic() + deadline
    while not condition():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {deadline:g} s waiting for {what}")
        time.sleep(step)


class PublishedStamps:
    """How many transforms /tf carried at each stamp, from the moment it is made.

    A joint state the node throttled (sent just after a late one) is not on
    /tf, and tf2 would interpolate a pose at its stamp: compare only stamps
    for which ``whole(stamp, frames)`` holds.
    """

    def __init__(self, queue_size=2000):
        self.counts = collections.Counter()
        rospy.Subscriber("/tf", TFMessage, self._on_tf, queue_size=queue_size)

    def _on_tf(self, message):
        self.counts.update(t.header.stamp.to_nsec() for t in message.transforms)

    def whole(self, stamp, frames):
        """Did /tf carry at least ``frames`` transforms stamped ``stamp``?"""
        return self.counts[stamp.to_nsec()] >= frames
