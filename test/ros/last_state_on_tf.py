#!/usr/bin/env python3
"""rostest: the last joint state of a motion reaches /tf (the throttle's trailing edge).

The transform publisher (publish_frequency 50: 20 ms) drops a joint state
within 20 ms of the last it published; it used to drop it for good, so
that when a motion stopped on such a state, /tf stopped short of it
(circle_program.yaml played once ended with joint_1 at -0.00146 rad, the
tool 1.5 mm from its end). Now the newest state held back is published,
with its own stamp, an interval after it falls due.

* /sent: this test sends a state, then another 5 ms (stamps) later, and
  stops; both reach /sent/tf, the second with its stamp and values.
* /played: the player plays circle_program.yaml once at 100 Hz; when it
  has stopped, the latest transform of each joint on /played/tf carries the
  player's last joint state: its stamp, and its value by the matrix oracle.
"""

import math
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
from oracle import matrix_of_transform, rot_z  # noqa: E402
from ros_test_tools import wait_for  # noqa: E402

JOINTS = [f"joint_{i}" for i in range(1, 7)]
# URDF mode and DH mode alike: joint_i turns link_i_hz about its parent's z
# axis, so the rotation of that transform is Rz(theta_offset_i + q_i)
THETA_OFFSETS = [0.0, -math.pi / 2, 0.0, 0.0, 0.0, 0.0]
DEADLINE = 30.0
QUIET = 1.0          # s without joint states: the player has stopped
TOLERANCE = 1e-9


class Latest:
    """The latest transform of each joint's moving frame on a tf topic."""

    def __init__(self, topic):
        self.by_child = {}
        rospy.Subscriber(topic, TFMessage, self._on_tf, queue_size=1000)

    def _on_tf(self, message):
        for t in message.transforms:
            if t.child_frame_id.endswith("_hz"):
                self.by_child[t.child_frame_id] = t

    def check(self, test, stamp, positions):
        """Every joint's latest transform: ``stamp``, turned by ``positions``."""
        for i, (q, offset) in enumerate(zip(positions, THETA_OFFSETS)):
            t = self.by_child.get(f"link_{i + 1}_hz")
            test.assertIsNotNone(t, f"joint_{i + 1} on /tf")
            test.assertEqual(t.header.stamp, stamp, f"joint_{i + 1}'s latest stamp")
            rotation = matrix_of_transform(t.transform)[:3, :3]
            np.testing.assert_allclose(rotation, rot_z(offset + q)[:3, :3], rtol=0,
                                       atol=TOLERANCE, err_msg=f"joint_{i + 1}")


class LastStateOnTf(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("last_state_on_tf")

    def test_a_state_held_back_by_the_throttle_is_published_when_nothing_follows(self):
        latest = Latest("/sent/tf")
        publisher = rospy.Publisher("/sent/joint_states", JointState, queue_size=10)
        wait_for(lambda: publisher.get_num_connections() > 0, "the node to subscribe",
                 DEADLINE)
        base = rospy.Time.now()
        for k in range(50):   # until the first is on /tf (the connection's first may be lost)
            first = JointState(name=JOINTS, position=[0.1] * 6)
            first.header.stamp = base + rospy.Duration(0, k * 100_000_000)
            publisher.publish(first)
            time.sleep(0.1)
            if latest.by_child:
                break
        wait_for(lambda: "link_6_hz" in latest.by_child, "the first state on /tf", DEADLINE)
        last = JointState(name=JOINTS, position=[0.2, 0.3, -0.4, 0.5, 0.6, -0.7])
        last.header.stamp = latest.by_child["link_6_hz"].header.stamp + rospy.Duration(0, 5_000_000)
        publisher.publish(last)
        wait_for(lambda: latest.by_child["link_6_hz"].header.stamp == last.header.stamp,
                 "the state held back, on /tf", DEADLINE)
        latest.check(self, last.header.stamp, last.position)

    def test_a_program_played_once_ends_on_tf_where_the_player_ended(self):
        latest = Latest("/played/tf")
        states = []
        rospy.Subscriber("/played/joint_states", JointState,
                         lambda m: states.append((time.monotonic(), m)), queue_size=2000)
        wait_for(lambda: states, "the player to start", DEADLINE)
        wait_for(lambda: time.monotonic() - states[-1][0] > QUIET, "the player to stop",
                 DEADLINE + 10)
        _, last = states[-1]
        self.assertGreater(len(states), 700, "the program's joint states (8 s at 100 Hz)")
        self.assertLess(abs(last.position[0]), 1e-9, "the circle ends at joint_1 = 0")
        latest.check(self, last.header.stamp, last.position)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "last_state_on_tf", LastStateOnTf, sys.argv)
