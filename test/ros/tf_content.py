#!/usr/bin/env python3
"""rostest: what /tf carries while the player drives the node at 100 Hz.

hztest (beside this test in tf_rate.test) checks the rate; this checks the
content of the same stream. For each of ``MESSAGES`` /tf messages:

* it holds every moving frame of the URDF once (the children of its
  revolute joints), each with a parent as in the URDF;
* its stamp is the stamp of a JointState the player sent, and no stamp
  comes twice;
* each transform equals, within 1e-9, the URDF joint's origin times its
  motion at the value that JointState gave (test/urdf_oracle.py: the URDF
  read with ElementTree and evaluated with 4x4 matrices);

and /tf_static holds every fixed joint's origin, as the oracle reads it.
"""

import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from ros_test_tools import transform_records, wait_for

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from oracle import matrix_of_pose  # noqa: E402  (test/oracle.py)
from urdf_oracle import MatrixURDF  # noqa: E402

TOLERANCE = 1e-9
MESSAGES = 300
DEADLINE = 30.0


class TfContent(unittest.TestCase):

    def test_every_tf_message_is_the_oracles_transforms_of_a_joint_state(self):
        rospy.init_node("tf_content")
        oracle = MatrixURDF(rospy.get_param("robot_description"))
        moving = {j["child"]: j for j in oracle.joints if j["type"] != "fixed"}
        fixed = {j["child"]: j for j in oracle.joints if j["type"] == "fixed"}
        joint_states, tf, static = {}, [], []
        rospy.Subscriber("/joint_states", JointState, lambda m: joint_states.__setitem__(
            m.header.stamp.to_nsec(), dict(zip(m.name, m.position))), queue_size=1000)
        rospy.Subscriber("/tf", TFMessage, lambda m: tf.append(transform_records(m)),
                         queue_size=1000)
        rospy.Subscriber("/tf_static", TFMessage,
                         lambda m: static.extend(transform_records(m)), queue_size=10)
        wait_for(lambda: len(tf) >= MESSAGES, f"{MESSAGES} /tf messages", DEADLINE)
        time.sleep(0.2)   # the joint states of the last ones are in

        stamps = set()
        checked = 0
        for records in tf[1:MESSAGES]:   # (the first may predate our joint_states link)
            stamp = records[0][0]
            self.assertTrue(all(r[0] == stamp for r in records), "one stamp per message")
            self.assertNotIn(stamp, stamps, "a stamp published twice")
            stamps.add(stamp)
            self.assertEqual(sorted(r[2] for r in records), sorted(moving), "the moving frames")
            values = joint_states.get(stamp)
            if values is None:
                continue    # a joint state this test's queue missed; never more than a few
            for _, parent, child, xyz, xyzw in records:
                joint = moving[child]
                self.assertEqual(parent, joint["parent"], child)
                expected = oracle.joint_matrix(joint, values[joint["name"]])
                np.testing.assert_allclose(matrix_of_pose(xyz, xyzw), expected, rtol=0,
                                           atol=TOLERANCE, err_msg=child)
            checked += 1
        self.assertGreater(checked, 0.95 * (MESSAGES - 1), f"checked {checked}")
        self.assertGreater(np.ptp([list(v.values()) for v in joint_states.values()]), 0.1,
                           "the joints moved")

        wait_for(lambda: len(static) >= len(fixed), "/tf_static", DEADLINE)
        self.assertEqual(sorted(r[2] for r in static), sorted(fixed))
        for _, parent, child, xyz, xyzw in static:
            self.assertEqual(parent, fixed[child]["parent"], child)
            np.testing.assert_allclose(matrix_of_pose(xyz, xyzw), fixed[child]["origin"],
                                       rtol=0, atol=TOLERANCE, err_msg=child)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "tf_content", TfContent, sys.argv)
