#!/usr/bin/env python3
"""rostest: streams of fuzzed joint states never break the running node.

Two nodes run (fuzz_joint_states.test): /arm/dq in DH mode on the LIRL15
(tf_prefix arm) and /branchy/dq in URDF mode on test/urdf/branchy.urdf
(mimic joints, a prismatic lift, a continuous joint). Hypothesis draws
streams of up to 30 joint states with test/test_fuzz_core.py's strategy:
valid ones mixed with partial, oversized (1,000 or 5,000 names), NaN/Inf,
huge (1e300, 1.7e308), unknown, duplicate and unicode names, lengths that
differ, empty messages, and zero, repeated, older and far-future stamps.
The test drives simulated time through /clock: each stream runs at its own
time, later than every stamp before it, and its stamps are shifted there.

After each stream a probe, a valid JointState with a fresh stamp, must come
back on /tf whole and right: the node is alive and has handled everything
before it (one connection keeps the order). Then, over everything /tf
carried: every transform is finite with a unit quaternion (1e-9); no frame
came twice with one stamp; every transform equals the 4x4 matrix oracle
(test/urdf_oracle.py) for a JointState sent with its stamp, 1e-9; and every
valid JointState (names known and distinct, values finite, stamp at least a
publish interval after any before) had all its joints published. Every wait
has a deadline; hypothesis does not shrink a failure here (the first
failing stream is reported as drawn).
"""

import math
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from test_fuzz_core import INTERVAL, expected_values, streams  # noqa: E402
from oracle import matrix_of_pose  # noqa: E402
from ros_test_tools import transform_records, wait_for  # noqa: E402
from urdf_oracle import MatrixURDF  # noqa: E402

DEADLINE = 20.0      # wall seconds to wait for any one thing
TOLERANCE = 1e-9
STREAMS = 40         # per robot
MESSAGES = (15, 30)  # at least, at most, per stream


def ros_seconds(seconds):
    """``seconds`` as the node sees it after a trip through ``rospy.Time``."""
    return rospy.Time.from_sec(seconds).to_sec()


class Robot:
    """One node under test: its topic, frames and oracle (no dq_fk here)."""

    def __init__(self, namespace, prefix):
        self.namespace, self.prefix = namespace, prefix
        self.oracle = MatrixURDF(rospy.get_param(f"/{namespace}/robot_description"))
        moving = [j for j in self.oracle.joints if j["type"] != "fixed"]
        self.movable = [j["name"] for j in moving]
        self.names = [j["name"] for j in moving if j["mimic"] is None]
        self.mimics = {j["name"]: j["mimic"] for j in moving if j["mimic"]}
        self.by_child = {self.frame(j["child"]): j for j in moving}
        self.publisher = rospy.Publisher(f"/{namespace}/joint_states", JointState,
                                         queue_size=1000)

    def frame(self, link):
        return f"{self.prefix}/{link}" if self.prefix else link

    def send(self, names, positions, stamp):
        message = JointState(name=list(names), position=list(positions))
        message.header.stamp = rospy.Time.from_sec(stamp)
        self.publisher.publish(message)


class FuzzJointStates(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("fuzz_joint_states")
        cls.clock = rospy.Publisher("/clock", Clock, queue_size=1000, latch=True)
        cls.now = 100.0
        cls.set_clock(cls.now)
        cls.seen = []        # (stamp ns, parent, child, translation, rotation)
        cls.tf = rospy.Subscriber("/tf", TFMessage, cls.on_tf, queue_size=100_000)
        cls.robots = {"arm": Robot("arm", "arm"), "branchy": Robot("branchy", "")}
        cls.sent = {}        # stamp ns -> [(robot, {joint: value})] of the JointStates
        cls.zero_stamped = []    # [(robot, {joint: value})], this stream
        cls.counts = dict.fromkeys(["streams", "messages", "oversized", "non-ASCII names",
                                    "values beyond 1e300", "zero stamps",
                                    "transforms checked", "longest probe wait (s)"], 0)
        for robot in cls.robots.values():
            cls.wait_for(lambda: robot.publisher.get_num_connections() > 0,
                         f"/{robot.namespace}/dq to subscribe to its joint_states")
        # what the nodes send before these connections are up would be lost
        cls.wait_for(lambda: cls.tf.get_num_connections() >= 2 and
                     cls.clock.get_num_connections() >= 2,
                     "both nodes' /tf and /clock connections")

    @classmethod
    def tearDownClass(cls):
        rospy.loginfo(f"fuzz_joint_states: {cls.counts}")

    @classmethod
    def set_clock(cls, seconds):
        cls.now = seconds
        cls.clock.publish(Clock(clock=rospy.Time.from_sec(seconds)))

    @classmethod
    def on_tf(cls, message):
        cls.seen.extend(transform_records(message))

    @staticmethod
    def wait_for(condition, what):
        wait_for(condition, what, DEADLINE, step=0.005)

    # -- one stream ---------------------------------------------------------------

    def run_stream(self, robot, stream):
        """Send ``stream`` on a stretch of the clock after everything before it."""
        first = len(self.seen)
        before = max(self.now, max(self.sent, default=0) * 1e-9)
        start = before + 10.0
        shift = start - stream[0][3]
        # the stamps of earlier streams count (the probe's above all); the
        # margin covers their trip through nanoseconds
        latest, valid = before + 1e-6, []
        self.zero_stamped.clear()
        # The clock stands still from here until the probe has come back: the
        # node reads /clock and joint_states on two connections, in no fixed
        # order, so a zero stamp would become any time set while on its way.
        self.set_clock(start)
        for names, positions, stamp, _ in stream:
            stamp = ros_seconds(stamp + shift) if stamp else 0.0
            robot.send(names, positions, stamp)
            self.count(names, positions, stamp)
            values = (robot, expected_values(robot, names, positions)[1])
            if stamp == 0.0:
                self.zero_stamped.append(values)
            else:
                self.sent.setdefault(rospy.Time.from_sec(stamp).to_nsec(), []).append(values)
            if len(names) != len(positions) or not names:
                continue
            # a zero stamp becomes the node's time: at most the clock set here
            effective = stamp or self.now
            if (set(names) <= set(robot.movable) and len(set(names)) == len(names)
                    and all(math.isfinite(v) for v in positions)
                    and effective > latest and effective - latest >= INTERVAL and stamp):
                valid.append((stamp, names, positions))
            latest = max(latest, effective)
        sent = time.monotonic()
        self.probe(robot)
        self.counts["longest probe wait (s)"] = max(self.counts["longest probe wait (s)"],
                                                    round(time.monotonic() - sent, 3))
        self.counts["streams"] += 1
        self.check_everything_since(first)
        by_key = {(s[2], s[0]) for s in self.seen[first:]}
        for stamp, names, positions in valid:
            _, values = expected_values(robot, names, positions)
            ns = rospy.Time.from_sec(stamp).to_nsec()
            for name in values:
                if abs(values[name]) > 1e307:
                    continue      # may overflow: refused, rightly
                child = robot.frame(next(j["child"] for j in robot.oracle.joints
                                         if j["name"] == name))
                self.assertIn((child, ns), by_key, f"valid JointState at {stamp}: "
                                                    f"{name} not published")

    def count(self, names, positions, stamp):
        self.counts["messages"] += 1
        self.counts["oversized"] += len(names) >= 1000
        self.counts["non-ASCII names"] += any(not n.isascii() for n in names)
        self.counts["values beyond 1e300"] += any(abs(v) >= 1e300 for v in positions)
        self.counts["zero stamps"] += stamp == 0.0

    def probe(self, robot):
        """A valid JointState with a fresh stamp: its transforms, whole and right.

        The clock stays: the node may still be working through the stream.
        """
        stamp = ros_seconds(max(self.now, max(self.sent, default=0) * 1e-9) + 1.0)
        positions = [0.1 * (i + 1) for i in range(len(robot.names))]
        robot.send(robot.names, positions, stamp)
        ns = rospy.Time.from_sec(stamp).to_nsec()
        _, values = expected_values(robot, robot.names, positions)
        self.sent.setdefault(ns, []).append((robot, values))
        frames = {robot.frame(j["child"]) for j in robot.oracle.joints if j["name"] in values}
        self.wait_for(lambda: frames <= {s[2] for s in self.seen if s[0] == ns},
                      f"/{robot.namespace}/dq to publish the probe at {stamp} "
                      f"(is it alive?)")

    # -- the invariants ---------------------------------------------------------

    def check_everything_since(self, first):
        for stamp, parent, child, translation, rotation in self.seen[first:]:
            self.assertTrue(all(math.isfinite(v) for v in translation + rotation),
                            (child, translation, rotation))
            self.assertAlmostEqual(math.sqrt(sum(v * v for v in rotation)), 1.0,
                                   delta=TOLERANCE, msg=child)
            robot = next(r for r in self.robots.values() if child in r.by_child)
            joint = robot.by_child[child]
            self.assertEqual(parent, robot.frame(joint["parent"]))
            matrix = matrix_of_pose(translation, rotation)
            candidates = [m for m in self.sent.get(stamp, []) if m[0] is robot] + \
                [m for m in self.zero_stamped if m[0] is robot]
            errors = []
            for _, values in candidates:
                value = values.get(joint["name"])
                if value is not None:
                    tolerance = TOLERANCE + 4e-16 * abs(value) * max(1.0, abs(value))
                    errors.append(np.abs(matrix - robot.oracle.joint_matrix(joint, value)).max()
                                  / tolerance)
            self.assertTrue(errors and min(errors) <= 1.0,
                            f"{child} at {stamp} ns is none of the JointStates sent "
                            f"with that stamp (worst-fit ratio {min(errors, default=None)})")
            self.counts["transforms checked"] += 1
        keys = [(s[2], s[0]) for s in self.seen]
        self.assertEqual(len(keys), len(set(keys)), "a frame was published twice with one stamp")

    # -- the streams --------------------------------------------------------------

    FUZZ = settings(max_examples=STREAMS, derandomize=True, database=None, deadline=None,
                    phases=[Phase.explicit, Phase.generate],
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

    @FUZZ
    @given(data=st.data())
    def test_arm_in_dh_mode(self, data):
        robot = self.robots["arm"]
        self.run_stream(robot, data.draw(streams(robot, min_size=MESSAGES[0], max_size=MESSAGES[1])))

    @FUZZ
    @given(data=st.data())
    def test_branchy_in_urdf_mode(self, data):
        robot = self.robots["branchy"]
        self.run_stream(robot, data.draw(streams(robot, min_size=MESSAGES[0], max_size=MESSAGES[1])))


if __name__ == "__main__":
    rostest.rosrun("lirl15", "fuzz_joint_states", FuzzJointStates, sys.argv)
