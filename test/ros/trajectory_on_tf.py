#!/usr/bin/env python3
"""rostest: the tool pose on /tf during a trajectory is the FK of the trajectory.

The trajectory player's first JointState is time 0 of the trajectory. For
every later stamp, the pose of tool0 in base_link that tf2 composes from
what our node published must equal, within 1e-9, the forward kinematics of
the trajectory sampled at that time, computed by the matrix oracle
(test/oracle.py: the LIRL15 DH table written out, 4x4 DH matrices; tool0
is DH frame 6), not by the library under test.
"""

import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState

import dq_fk

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_transform  # noqa: E402  (test/oracle.py)
from ros_test_tools import PublishedStamps  # noqa: E402

TOLERANCE = 1e-9
DEADLINE = 30.0
SAMPLES = 200


class TrajectoryOnTf(unittest.TestCase):

    def test_tool_pose_on_tf_is_batch_fk_of_the_trajectory(self):
        rospy.init_node("trajectory_on_tf")
        chain = dq_fk.DHChain.from_yaml(rospy.get_param("~dh"))
        trajectory = dq_fk.JointTrajectory.from_file(rospy.get_param("~trajectory"),
                                                     chain.joints)
        buffer = tf2_ros.Buffer(cache_time=rospy.Duration(60))
        tf2_ros.TransformListener(buffer)
        stamps = []
        rospy.Subscriber("/joint_states", JointState,
                         lambda m: stamps.append(m.header.stamp), queue_size=1000)
        published = PublishedStamps()   # (only whole joint states are compared)
        deadline = time.monotonic() + DEADLINE
        while len(stamps) < SAMPLES:
            self.assertLess(time.monotonic(), deadline, f"only {len(stamps)} joint states")
            time.sleep(0.05)
        time.sleep(0.5)   # let the last transforms arrive
        start = stamps[0]
        times = np.array([(s - start).to_sec() for s in stamps[:SAMPLES]])
        positions, _ = trajectory.sample(times, loop=True)
        expected = [chain_matrices(LIRL15_ROWS, q)[-1] for q in positions]
        compared = 0
        moving = len(chain.joints)
        for stamp, m in zip(stamps[:SAMPLES], expected):
            if not published.whole(stamp, moving):
                continue
            try:
                t = buffer.lookup_transform("base_link", "tool0", stamp).transform
            except tf2_ros.TransformException:
                continue   # (the listener may have joined after the first stamps)
            np.testing.assert_allclose(matrix_of_transform(t), m, rtol=0, atol=TOLERANCE)
            compared += 1
        self.assertGreater(compared, SAMPLES * 0.9, f"compared {compared} of {SAMPLES}")
        self.assertGreater(np.ptp([m[:3, :3] for m in expected], axis=0).max(), 0.1,
                           "the arm turned")


if __name__ == "__main__":
    rostest.rosrun("lirl15", "trajectory_on_tf", TrajectoryOnTf, sys.argv)
