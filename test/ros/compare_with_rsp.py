#!/usr/bin/env python3
"""rostest: our node and robot_state_publisher publish the same frames.

Both run on the same robot_description and joint states, ours on /dq/tf*,
robot_state_publisher's on /rsp/tf*. Random joint states within the limits,
each with its own stamp, go to both; every transform of every stamp must
match within 1e-9 (m, and quaternion components with q and -q alike), and
the two frame sets must be equal. Every wait has a deadline.
"""

import math
import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage
from urdf_parser_py.urdf import URDF

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from oracle import (LIRL15_ROWS, PANDA_MDH_ROWS, chain_matrices,  # noqa: E402  (test/oracle.py)
                    matrix_of_pose)

TOLERANCE = 1e-9
# ~dh_oracle: the DH table (rows, convention) whose frames link_i must be
DH_ORACLES = {"": ([], "standard"), "lirl15": (LIRL15_ROWS, "standard"),
              "panda_mdh": (PANDA_MDH_ROWS, "modified")}
DEADLINE = 10.0     # seconds to wait for any one thing


def vector(transform):
    t, r = transform.translation, transform.rotation
    return np.array([t.x, t.y, t.z, r.x, r.y, r.z, r.w])


def same_pose(a, b):
    if np.abs(a[:3] - b[:3]).max() > TOLERANCE:
        return False
    return min(np.abs(a[3:] - b[3:]).max(), np.abs(a[3:] + b[3:]).max()) <= TOLERANCE


class Collector:
    """Transforms seen on one tf topic: stamp (ns) -> {(parent, child): pose}."""

    def __init__(self, topic):
        self.by_stamp = {}
        self.static = {}
        self.subscriber = rospy.Subscriber(f"{topic}/tf", TFMessage, self._on_tf,
                                           queue_size=1000)
        rospy.Subscriber(f"{topic}/tf_static", TFMessage, self._on_static, queue_size=10)

    def _on_tf(self, message):
        for t in message.transforms:
            frames = self.by_stamp.setdefault(t.header.stamp.to_nsec(), {})
            frames[(t.header.frame_id, t.child_frame_id)] = vector(t.transform)

    def _on_static(self, message):
        for t in message.transforms:
            self.static[(t.header.frame_id, t.child_frame_id)] = vector(t.transform)


def wait_for(condition, what):
    deadline = rospy.get_time() + DEADLINE
    while not condition():
        if rospy.get_time() > deadline or rospy.is_shutdown():
            raise AssertionError(f"timed out after {DEADLINE} s waiting for {what}")
        rospy.sleep(0.005)


class SameFramesAsRobotStatePublisher(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("compare_with_rsp")
        cls.robot = URDF.from_xml_string(rospy.get_param("robot_description"))
        cls.prefix = rospy.get_param("~expected_prefix", "")
        cls.ours, cls.theirs = Collector("/dq"), Collector("/rsp")
        cls.dh_rows, cls.dh_convention = DH_ORACLES[rospy.get_param("~dh_oracle", "")]
        cls.publisher = rospy.Publisher("joint_states", JointState, queue_size=100)
        wait_for(lambda: cls.publisher.get_num_connections() >= 2,
                 "both publishers to subscribe to /joint_states")
        # A transform sent before its topic's connection is up would be lost.
        wait_for(lambda: cls.ours.subscriber.get_num_connections() > 0 and
                 cls.theirs.subscriber.get_num_connections() > 0,
                 "the connections of both tf topics")
        cls.warm_up()

    @classmethod
    def warm_up(cls):
        """Send joint states until both publishers have answered one.

        Seen on a loaded machine: the first message after the connections
        came up was lost on the way. The comparison starts once both data
        paths are known to carry messages, with stamps after these.
        """
        joints = [j for j in cls.robot.joints
                  if j.type in ("revolute", "continuous", "prismatic") and j.mimic is None]
        start = rospy.Time.now()
        deadline = rospy.get_time() + DEADLINE
        k = 0
        while not (cls.ours.by_stamp and cls.theirs.by_stamp):
            if rospy.get_time() > deadline or rospy.is_shutdown():
                raise AssertionError("no publisher answered a joint state")
            k += 1
            message = JointState(name=[j.name for j in joints], position=[0.0] * len(joints))
            message.header.stamp = start + rospy.Duration(0, 1_000_000 * k)
            cls.publisher.publish(message)
            rospy.sleep(0.1)
        rospy.sleep(0.5)   # the answers to the last warm-up messages
        cls.ours.by_stamp.clear()
        cls.theirs.by_stamp.clear()

    def frame(self, link):
        return f"{self.prefix}/{link}" if self.prefix else link

    def check_dh_frames(self, q, moving, k):
        """robot_state_publisher's frames link_i are the DH frames (eq. 9)."""
        edges = dict(self.theirs.static)
        edges.update(moving)
        parent_of = {child: (parent, pose) for (parent, child), pose in edges.items()}
        for i, expected in enumerate(chain_matrices(self.dh_rows, q, self.dh_convention),
                                     start=1):
            link, m = self.frame(f"link_{i}"), np.eye(4)
            while link != self.frame("base_link"):
                link, pose = parent_of[link]
                m = matrix_of_pose(pose[:3], pose[3:]) @ m
            self.assertLess(np.abs(m - expected).max(), TOLERANCE, f"joint state {k}, link_{i}")

    def test_static_frames_match(self):
        fixed = [j for j in self.robot.joints if j.type == "fixed"]
        wait_for(lambda: len(self.theirs.static) == len(fixed), "rsp's /tf_static")
        wait_for(lambda: len(self.ours.static) == len(fixed), "our /tf_static")
        self.assertEqual(set(self.ours.static), set(self.theirs.static))
        if self.prefix:
            for parent, child in self.ours.static:
                self.assertTrue(parent.startswith(self.prefix + "/"), parent)
                self.assertTrue(child.startswith(self.prefix + "/"), child)
        for frames, pose in self.theirs.static.items():
            self.assertTrue(same_pose(self.ours.static[frames], pose), frames)

    def test_moving_frames_match_over_random_joint_states(self):
        samples = int(rospy.get_param("~samples", 300))
        rng = np.random.default_rng(20261212)
        joints = [j for j in self.robot.joints
                  if j.type in ("revolute", "continuous", "prismatic") and j.mimic is None]
        self.assertTrue(joints)
        start = rospy.Time.now()
        worst = 0.0
        for k in range(samples):
            message = JointState()
            message.header.stamp = start + rospy.Duration(0, 5_000_000 * (k + 1))
            message.name = [j.name for j in joints]
            message.position = [rng.uniform(j.limit.lower, j.limit.upper)
                                if j.type != "continuous" else rng.uniform(-math.pi, math.pi)
                                for j in joints]
            self.publisher.publish(message)
            stamp = message.header.stamp.to_nsec()
            moving = len([j for j in self.robot.joints if j.type != "fixed"])
            wait_for(lambda: len(self.theirs.by_stamp.get(stamp, ())) == moving,
                     f"rsp's transforms of joint state {k}")
            wait_for(lambda: len(self.ours.by_stamp.get(stamp, ())) == moving,
                     f"our transforms of joint state {k}")
            ours, theirs = self.ours.by_stamp[stamp], self.theirs.by_stamp[stamp]
            self.assertEqual(set(ours), set(theirs), f"joint state {k}")
            if self.dh_rows:
                wait_for(lambda: self.theirs.static, "rsp's /tf_static")
                self.check_dh_frames(message.position, theirs, k)
            for frames, pose in theirs.items():
                worst = max(worst, np.abs(ours[frames][:3] - pose[:3]).max(),
                            min(np.abs(ours[frames][3:] - pose[3:]).max(),
                                np.abs(ours[frames][3:] + pose[3:]).max()))
                self.assertTrue(same_pose(ours[frames], pose),
                                f"joint state {k}, {frames}: ours {ours[frames]}, rsp {pose}")
        rospy.loginfo(f"compare_with_rsp: {samples} joint states, worst difference {worst:.2e}")
        self.assertEqual(len(self.ours.by_stamp), samples)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "same_frames_as_robot_state_publisher",
                   SameFramesAsRobotStatePublisher, sys.argv)
