#!/usr/bin/env python3
"""rostest: which joint states reach /tf, ours beside robot_state_publisher.

Both publishers run on the LIRL15 URDF, ours on ``/<case>/dq/tf``,
robot_state_publisher's on ``/<case>/rsp/tf``, with the ``publish_frequency``
and ``ignore_timestamp`` of the case. This test sends joint states one at a
time (robot_state_publisher subscribes with a queue of one), with stamps a
chosen number of nanoseconds after a base stamp, and records which stamps
each publisher put on /tf.

* ``throttle`` (50 Hz, 20 ms): a stamp 20 ms or more after the last
  published one is published at once, by both alike; one inside 20 ms is
  dropped by robot_state_publisher for good, while ours holds the newest
  such state back and publishes it at the trailing edge, an interval after
  it falls due, when nothing later came (issue 21, point 18): sent one at a
  time with pauses, as here, every one of them; sent in a burst, only the
  last. A stream exactly 20 ms apart is published whole by both.
  (Ours takes stamps within half a microsecond of the interval as on it:
  the node reads stamps as float seconds, which hold them to 0.24 us.)
* ``ignore_timestamp``: every later stamp is published by both; a repeated
  or older stamp is published by robot_state_publisher (its "no matter their
  timestamp") and not by ours (it would be TF_REPEATED_DATA for tf2): the
  difference docs/node.md states.
"""

import collections
import sys
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from ros_test_tools import wait_for

JOINTS = [f"joint_{i}" for i in range(1, 7)]
DEADLINE = 10.0     # seconds to wait for a transform that must come
QUIET = 0.4         # seconds of silence after which a stamp counts as dropped
MS = 1_000_000     # ns
US = 1_000

# case -> [(offsets in ns after a base stamp, published by rsp, published by ours)]
CASES = {
    "throttle": [       # publish_frequency 50 Hz: 20 ms
        # (ours: each dropped one at the trailing edge, as the newest held
        # back, 20 ms after it falls due: within the pause after it)
        ([0, 1 * MS, 10 * MS, 20 * MS - US, 20 * MS, 39 * MS, 40 * MS + 1, 60 * MS + 1],
         [True, False, False, False, True, False, True, True],
         [True, True, True, True, True, True, True, True]),
        ([k * 20 * MS for k in range(25)], [True] * 25, [True] * 25),
    ],
    "ignore_timestamp": [
        ([0, US, MS, MS, MS // 2, 2 * MS],
         [True, True, True, True, True, True],
         [True, True, True, False, False, True]),
    ],
}


class Stamps:
    """How many times a tf topic carried joint_1's frame, by stamp (ns)."""

    def __init__(self, topic):
        self.count = collections.Counter()
        self.subscriber = rospy.Subscriber(topic, TFMessage, self._on_tf, queue_size=1000)

    def _on_tf(self, message):
        for t in message.transforms:
            if t.child_frame_id == "link_1_hz":     # joint_1's moving frame
                self.count[t.header.stamp.to_nsec()] += 1

    def total(self):
        return sum(self.count.values())


class PublishTimingLikeRobotStatePublisher(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("publish_timing_like_rsp")
        cls.case = rospy.get_param("~case")
        cls.ours = Stamps(f"/{cls.case}/dq/tf")
        cls.theirs = Stamps(f"/{cls.case}/rsp/tf")
        cls.publisher = rospy.Publisher(f"/{cls.case}/joint_states", JointState,
                                        queue_size=10)
        wait_for(lambda: cls.publisher.get_num_connections() >= 2,
                 "both publishers to subscribe", DEADLINE)
        wait_for(lambda: cls.ours.subscriber.get_num_connections() > 0 and
                 cls.theirs.subscriber.get_num_connections() > 0,
                 "both tf topics", DEADLINE)
        # In the past: robot_state_publisher throttles on min(now, the last
        # stamp published) + interval, so stamps ahead of its clock are never
        # throttled. (Ours does not look at the clock for this.)
        cls.base = rospy.Time.now() - rospy.Duration(1000)
        cls.warm_up()

    @classmethod
    def warm_up(cls):
        """Until both answer: the first messages after connecting may be lost."""
        end = time.monotonic() + DEADLINE
        k = 0
        while not (cls.ours.total() and cls.theirs.total()):
            assert time.monotonic() < end, "no publisher answered a joint state"
            k += 1
            cls.send(cls.base + rospy.Duration(0, 100 * MS * k))
            time.sleep(0.2)
        time.sleep(QUIET)

    @classmethod
    def send(cls, stamp):
        message = JointState(name=JOINTS, position=[0.1] * len(JOINTS))
        message.header.stamp = stamp
        cls.publisher.publish(message)

    def play(self, offsets, expected_rsp, expected_ours):
        """Send the stamps one by one; for each, whether either published it."""
        self.base += rospy.Duration(60)       # a fresh start for both throttles
        got_rsp, got_ours = [], []
        for offset, rsp, ours in zip(offsets, expected_rsp, expected_ours):
            before = self.theirs.total(), self.ours.total()
            self.send(self.base + rospy.Duration(0, offset))
            for collector, expected, was, who in (
                    (self.theirs, rsp, before[0], "robot_state_publisher"),
                    (self.ours, ours, before[1], "ours")):
                if expected:
                    wait_for(lambda: collector.total() > was,
                             f"{who} to publish the joint state {offset} ns after "
                             f"the base ({self.case})", DEADLINE)
            time.sleep(0.02 if rsp and ours else QUIET)
            got_rsp.append(self.theirs.total() > before[0])
            got_ours.append(self.ours.total() > before[1])
        return got_rsp, got_ours

    def burst(self):
        """Ours alone (robot_state_publisher's queue of one may drop any of a
        burst): 0, 1, 10 and 19.999 ms back to back; 0 at once, 19.999 ms at
        the trailing edge, 1 and 10 ms never."""
        self.base += rospy.Duration(60)
        offsets = [0, 1 * MS, 10 * MS, 20 * MS - US]
        for offset in offsets:
            self.send(self.base + rospy.Duration(0, offset))
        wait_for(lambda: self.ours.count[(self.base + rospy.Duration(0, offsets[-1])).to_nsec()],
                 "the newest of the burst on our /tf", DEADLINE)
        time.sleep(QUIET)
        got = [self.ours.count[(self.base + rospy.Duration(0, o)).to_nsec()] for o in offsets]
        self.assertEqual(got, [1, 0, 0, 1], offsets)

    def test_which_joint_states_reach_tf(self):
        for offsets, expected_rsp, expected_ours in CASES[self.case]:
            rsp, ours = self.play(offsets, expected_rsp, expected_ours)
            self.assertEqual(rsp, expected_rsp, f"robot_state_publisher, {self.case}: {offsets}")
            self.assertEqual(ours, expected_ours, f"ours, {self.case}: {offsets}")
        if self.case == "throttle":
            self.burst()


if __name__ == "__main__":
    rostest.rosrun("lirl15", "publish_timing_like_rsp",
                   PublishTimingLikeRobotStatePublisher, sys.argv)
