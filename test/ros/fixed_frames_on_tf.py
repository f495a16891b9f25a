#!/usr/bin/env python3
"""rostest: with use_tf_static:=false the fixed frames go on /tf, as robot_state_publisher's do.

robot_state_publisher 1.15 with ``use_tf_static`` false publishes every fixed
joint's transform on /tf from a timer at ``publish_frequency``, stamped half
a second ahead of its clock (so a listener can use it until the next one),
and nothing on /tf_static. Both publishers run side by side with no joint
states, ours on ``/<case>/dq/tf*``, robot_state_publisher's on
``/<case>/rsp/tf*``. Over a few seconds, for each:

* nothing on /tf_static;
* on /tf exactly the fixed joints of the URDF (parent, child), each equal
  within 1e-9 to the origin that the matrix oracle (test/urdf_oracle.py)
  reads from the URDF;
* each frame republished at the publish frequency (within 25 %), ours
  within 25 % of robot_state_publisher's count;
* stamps half a second ahead of the clock when received (0.4 s to 0.6 s,
  median), ours within 50 ms of robot_state_publisher's.
"""

import collections
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from tf2_msgs.msg import TFMessage

from ros_test_tools import transform_records, wait_for

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from oracle import matrix_of_pose  # noqa: E402  (test/oracle.py)
from urdf_oracle import MatrixURDF  # noqa: E402

TOLERANCE = 1e-9
DEADLINE = 10.0     # seconds to wait for the first fixed frames
WATCH = 3.0         # seconds of /tf counted


class Frames:
    """What one publisher put on /tf and /tf_static: (parent, child) -> [(stamp s, received s, matrix)]."""

    def __init__(self, prefix):
        self.tf = collections.defaultdict(list)
        self.static = []
        self.subscriber = rospy.Subscriber(f"{prefix}/tf", TFMessage, self._on_tf,
                                           queue_size=1000)
        rospy.Subscriber(f"{prefix}/tf_static", TFMessage, self.static.append,
                         queue_size=10)

    def _on_tf(self, message):
        received = rospy.get_time()
        for stamp, parent, child, xyz, xyzw in transform_records(message):
            self.tf[(parent, child)].append((stamp * 1e-9, received,
                                             matrix_of_pose(xyz, xyzw)))


class FixedFramesOnTf(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("fixed_frames_on_tf")
        case = rospy.get_param("~case")
        cls.frequency = float(rospy.get_param("~publish_frequency"))
        oracle = MatrixURDF(rospy.get_param("robot_description"))
        cls.expected = {(j["parent"], j["child"]): j["origin"]
                        for j in oracle.joints if j["type"] == "fixed"}
        assert cls.expected, "a robot without fixed joints tests nothing here"
        cls.ours, cls.theirs = Frames(f"/{case}/dq"), Frames(f"/{case}/rsp")
        wait_for(lambda: cls.ours.tf and cls.theirs.tf, "fixed frames on both /tf", DEADLINE)
        time.sleep(WATCH)

    def check(self, frames, who):
        self.assertEqual(frames.static, [], f"{who}: something on /tf_static")
        self.assertEqual(set(frames.tf), set(self.expected), f"{who}: the frames on /tf")
        for pair, seen in frames.tf.items():
            for _, _, matrix in seen:
                self.assertLess(np.abs(matrix - self.expected[pair]).max(), TOLERANCE,
                                f"{who}: {pair}")

    def rate(self, seen):
        """Messages per second between the first and the last received."""
        received = [r for _, r, _ in seen]
        return (len(received) - 1) / (received[-1] - received[0])

    def lead(self, seen):
        return float(np.median([stamp - received for stamp, received, _ in seen]))

    def test_the_fixed_frames_are_the_urdfs_on_tf_only(self):
        self.check(self.theirs, "robot_state_publisher")
        self.check(self.ours, "ours")

    def test_republished_at_the_publish_frequency(self):
        for pair in self.expected:
            theirs, ours = self.rate(self.theirs.tf[pair]), self.rate(self.ours.tf[pair])
            self.assertLess(abs(theirs / self.frequency - 1), 0.25, f"rsp {pair}: {theirs} Hz")
            self.assertLess(abs(ours / self.frequency - 1), 0.25, f"ours {pair}: {ours} Hz")
            self.assertLess(abs(ours / theirs - 1), 0.25, f"{pair}: {ours} against {theirs} Hz")

    def test_stamped_half_a_second_ahead(self):
        for pair in self.expected:
            theirs, ours = self.lead(self.theirs.tf[pair]), self.lead(self.ours.tf[pair])
            self.assertTrue(0.4 <= theirs <= 0.6, f"rsp {pair}: {theirs} s ahead")
            self.assertTrue(0.4 <= ours <= 0.6, f"ours {pair}: {ours} s ahead")
            self.assertLess(abs(ours - theirs), 0.05, f"{pair}: {ours} against {theirs} s")


if __name__ == "__main__":
    rostest.rosrun("lirl15", "fixed_frames_on_tf", FixedFramesOnTf, sys.argv)
