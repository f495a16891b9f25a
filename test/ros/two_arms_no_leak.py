#!/usr/bin/env python3
"""rostest: two arms in one graph (launch/two_arms.launch); no frame leaks.

Both arms run, each with its node, player and base placement. For a few
seconds this test takes everything on /tf and /tf_static with the callerid
of the node that sent it (the connection header), then checks that

* the only publishers are the two nodes and the two base placements, and
  each names only frames with its own prefix (a placement's parent: world);
* each prefix's frames are exactly the URDF's links with that prefix, and
  every one of them leads up to its arm's base_link, and that to world;
* tf2 resolves world -> left/tool0 and world -> right/tool0, and at the
  stamp of a joint state of each arm, world -> <arm>/link_6 is that arm's
  base placement times the DH frame 6 of the joint values in that message,
  written out as 4x4 matrices (test/oracle.py), 1e-9.

Every wait has a deadline.
"""

import collections
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage
from urdf_parser_py.urdf import URDF

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from oracle import (LIRL15_ROWS, chain_matrices, matrix_of_transform,  # noqa: E402
                    rot_x, rot_y, rot_z, trans)

ARMS = ("left", "right")
TOLERANCE = 1e-9
DEADLINE = 30.0      # seconds to wait for any one thing
COLLECT = 3.0        # seconds of /tf collected once every publisher was heard
SAMPLES = 20         # joint states of each arm checked against the oracle


def placement(args):
    """static_transform_publisher's ``x y z yaw pitch roll`` as a 4x4 matrix."""
    x, y, z, yaw, pitch, roll = (float(v) for v in args.split())
    return trans(x, y, z) @ rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def wait_for(condition, what, deadline=DEADLINE):
    end = time.monotonic() + deadline
    while not condition():
        if time.monotonic() > end or rospy.is_shutdown():
            raise AssertionError(f"timed out after {deadline:g} s waiting for {what}")
        time.sleep(0.02)


class TwoArmsNoLeak(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("two_arms_no_leak")
        cls.edges = collections.defaultdict(set)   # callerid -> {(parent, child)}
        cls.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(60))
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        cls.joint_states = {arm: collections.deque(maxlen=1000) for arm in ARMS}
        cls.subscribers = [
            rospy.Subscriber("/tf", TFMessage, cls._on_tf, queue_size=1000),
            rospy.Subscriber("/tf_static", TFMessage, cls._on_tf, queue_size=100)]
        for arm in ARMS:
            rospy.Subscriber(f"/{arm}/joint_states", JointState,
                             cls.joint_states[arm].append, queue_size=1000)
        cls.nodes = {f"/{arm}/dq_transform_publisher": arm for arm in ARMS}
        cls.placements = {f"/{arm}/base_placement": arm for arm in ARMS}
        wait_for(lambda: set(cls.nodes) | set(cls.placements) <= set(cls.edges),
                 "transforms from both nodes and both base placements")
        time.sleep(COLLECT)
        cls.edges = {caller: set(edges) for caller, edges in list(cls.edges.items())}
        cls.links = [link.name for link in URDF.from_xml_string(
            rospy.get_param("/left/robot_description")).links]

    @classmethod
    def _on_tf(cls, message):
        caller = message._connection_header["callerid"]
        cls.edges[caller].update((t.header.frame_id, t.child_frame_id)
                                 for t in message.transforms)

    def test_only_the_two_arms_publish(self):
        self.assertEqual(set(self.edges), set(self.nodes) | set(self.placements))

    def test_each_publisher_names_only_its_own_frames(self):
        for caller, edges in self.edges.items():
            arm = self.nodes.get(caller) or self.placements[caller]
            for parent, child in edges:
                self.assertTrue(child.startswith(f"{arm}/"), f"{caller}: {parent} -> {child}")
                if caller in self.placements:
                    self.assertEqual((parent, child), ("world", f"{arm}/base_link"))
                else:
                    self.assertTrue(parent.startswith(f"{arm}/"),
                                    f"{caller}: {parent} -> {child}")

    def test_each_arm_is_one_tree_under_world(self):
        parent_of = {}
        for edges in self.edges.values():
            for parent, child in edges:
                self.assertNotIn(child, parent_of, f"{child} has two parents")
                parent_of[child] = parent
        for arm in ARMS:
            frames = {f for f in set(parent_of) | set(parent_of.values())
                      if f.startswith(f"{arm}/")}
            self.assertEqual(frames, {f"{arm}/{link}" for link in self.links})
            for frame in frames:
                path, f = [frame], frame
                while f in parent_of:
                    f = parent_of[f]
                    path.append(f)
                    self.assertLess(len(path), 100, f"a loop above {frame}")
                self.assertEqual(path[-1], "world", f"{frame} does not reach world")
                self.assertIn(f"{arm}/base_link", path, f"{frame}: {path}")
                self.assertTrue(all(p.startswith(f"{arm}/") for p in path[:-1]), path)

    def test_both_trees_resolve_from_world_at_their_base_placement(self):
        for arm in ARMS:
            tool = self.buffer.lookup_transform("world", f"{arm}/tool0", rospy.Time(0),
                                                rospy.Duration(DEADLINE))
            self.assertEqual(tool.header.frame_id, "world")
            base = self.buffer.lookup_transform("world", f"{arm}/base_link", rospy.Time(0),
                                                rospy.Duration(DEADLINE))
            expected_base = placement(rospy.get_param(f"~{arm}_base"))
            self.assertLess(np.abs(matrix_of_transform(base.transform) - expected_base).max(), TOLERANCE)
            messages = list(self.joint_states[arm])[-SAMPLES - 20:-20]   # not the newest
            self.assertEqual(len(messages), SAMPLES, f"{arm}: joint states")
            for message in messages:
                q = dict(zip(message.name, message.position))
                expected = expected_base @ chain_matrices(
                    LIRL15_ROWS, [q[f"joint_{i}"] for i in range(1, 7)])[5]
                got = self.buffer.lookup_transform("world", f"{arm}/link_6",
                                                   message.header.stamp,
                                                   rospy.Duration(DEADLINE))
                self.assertLess(np.abs(matrix_of_transform(got.transform) - expected).max(), TOLERANCE,
                                f"{arm} at {message.header.stamp.to_sec():.6f}")
        # the two placements differ, so the two arms' bases do
        left, right = (placement(rospy.get_param(f"~{arm}_base")) for arm in ARMS)
        self.assertGreater(np.linalg.norm(left[:3, 3] - right[:3, 3]), 0.1)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "two_arms_no_leak", TwoArmsNoLeak, sys.argv)
