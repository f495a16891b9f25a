#!/usr/bin/env python3
"""rostest: bad joint states never put invalid data on /tf nor stop the node.

Runs on simulated time that this test drives through /clock, so stamps and
the clock jumping backwards are under its control. Each step sends one kind
of bad JointState, then checks what reached /tf and what the node said on
/rosout; the invariants (finite values, unit quaternions, no frame published
twice with one stamp) are checked over everything at the end.
"""

import math
import sys
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock, Log
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

from ros_test_tools import transform_records, wait_for

NODE = "/dq"
JOINTS = [f"joint_{i}" for i in range(1, 7)]
DEADLINE = 10.0     # wall seconds to wait for anything
QUIET = 0.3         # wall seconds of silence that count as "nothing published"


class BadJointStates(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("bad_joint_states")
        cls.clock = rospy.Publisher("/clock", Clock, queue_size=10, latch=True)
        cls.set_clock(100.0)
        cls.seen = []       # (stamp ns, parent, child, translation, rotation)
        cls.log = []
        tf = rospy.Subscriber("/tf", TFMessage, cls.on_tf, queue_size=1000)
        rosout = rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=1000)
        cls.publisher = rospy.Publisher("/joint_states", JointState, queue_size=100)
        cls.wait_for(lambda: cls.publisher.get_num_connections() > 0,
                     "the node to subscribe to /joint_states")
        # what the node sends before these connections are up would be lost
        cls.wait_for(lambda: tf.get_num_connections() > 0 and rosout.get_num_connections() > 0,
                     "the node's /tf and /rosout connections")
        # and a subscriber counts its connection a moment before the node's
        # publisher does: until a state (stamped before the test's) is seen
        end, stamp = time.monotonic() + DEADLINE, 90.0
        while not cls.seen:
            assert time.monotonic() < end, "no /tf from the node"
            message = JointState(name=JOINTS, position=[0.0] * 6)
            message.header.stamp = rospy.Time.from_sec(stamp)
            cls.publisher.publish(message)
            stamp += 0.1
            time.sleep(0.1)
        time.sleep(QUIET)
        del cls.seen[:]

    @classmethod
    def set_clock(cls, seconds):
        cls.clock.publish(Clock(clock=rospy.Time.from_sec(seconds)))
        time.sleep(0.1)

    @classmethod
    def on_tf(cls, message):
        cls.seen.extend(transform_records(message))

    @classmethod
    def on_log(cls, message):
        if message.name == NODE:
            cls.log.append(message.msg)

    @staticmethod
    def wait_for(condition, what):
        wait_for(condition, what, DEADLINE, step=0.01)

    def send(self, names, positions, stamp):
        """Publish one JointState; return the transforms it caused."""
        before = len(self.seen)
        message = JointState(name=names, position=positions)
        message.header.stamp = rospy.Time.from_sec(stamp)
        self.publisher.publish(message)
        time.sleep(QUIET)
        return self.seen[before:]

    def said(self, *words):
        self.wait_for(lambda: any(all(w in line for w in words) for line in self.log),
                      f"a warning with {words}")

    def test_bad_joint_states_in_order(self):
        ok = self.send(JOINTS, [0.1] * 6, 100.0)
        self.assertEqual(len(ok), 6)
        self.assertTrue(all(s[0] == 100_000_000_000 for s in ok))

        self.assertEqual(self.send(JOINTS, [0.1] * 5, 100.1), [])
        self.said("6 names and 5 positions")

        self.assertEqual(self.send(JOINTS, [], 100.2), [])
        self.said("without positions")

        self.assertEqual(self.send([], [], 100.3), [])
        self.said("empty JointState")

        # (warnings are rate-limited per joint and kind: one joint each)
        for joint, value, stamp in ((3, math.nan, 100.4), (4, -math.inf, 100.5)):
            positions = [0.2] * 6
            positions[joint - 1] = value
            sent = self.send(JOINTS, positions, stamp)
            self.assertEqual(sorted(s[2] for s in sent),
                             sorted(f"link_{i}_hz" for i in range(1, 7) if i != joint))
            self.said(f"'joint_{joint}'", str(value), "not finite")

        sent = self.send(JOINTS + ["elbow"], [0.3] * 7, 100.6)
        self.assertEqual(len(sent), 6)
        self.said("'elbow'", "not a movable joint")

        sent = self.send(JOINTS + ["joint_2"], [0.3] * 7, 100.7)
        self.assertEqual(sorted(s[2] for s in sent),
                         sorted(f"link_{i}_hz" for i in (1, 3, 4, 5, 6)))
        self.said("'joint_2'", "named 2 times")

        self.set_clock(100.8)
        sent = self.send(JOINTS, [0.4] * 6, 0.0)
        self.assertEqual(len(sent), 6)
        self.assertEqual({s[0] for s in sent}, {rospy.Time.from_sec(100.8).to_nsec()},
                         "stamped with the time")
        self.said("stamp 0")
        self.set_clock(101.0)

        self.assertEqual(len(self.send(JOINTS, [0.5] * 6, 100.9)), 6)
        self.assertEqual(self.send(JOINTS, [0.6] * 6, 100.9), [], "a repeated stamp")
        self.assertEqual(self.send(JOINTS, [0.6] * 6, 100.8), [], "an older stamp")

        sent = self.send(JOINTS, [10.0, 0, 0, 0, 0, 0], 101.0)
        self.assertEqual(len(sent), 6)
        self.said("'joint_1'", "outside its limits")

        self.set_clock(50.0)
        sent = self.send(JOINTS, [0.7] * 6, 50.0)
        self.assertEqual(len(sent), 6, "after the clock jumped backwards")
        self.said("clock moved backwards")

        # alive, and right: joint_1's transform is Rz(q) Tz(0.45) (eq. 10)
        q = 0.8
        sent = {s[2]: s for s in self.send(JOINTS, [q] * 6, 50.5)}
        translation, rotation = sent["link_1_hz"][3], sent["link_1_hz"][4]
        self.assertAlmostEqual(translation[2], 0.45, delta=1e-12)
        for got, expected in zip(rotation, (0, 0, math.sin(q / 2), math.cos(q / 2))):
            self.assertAlmostEqual(got, expected, delta=1e-12)

        # invariants over everything published
        stamps_per_frame = {}
        for stamp, parent, child, translation, rotation in self.seen:
            self.assertTrue(all(math.isfinite(v) for v in translation + rotation))
            self.assertAlmostEqual(sum(v * v for v in rotation), 1.0, delta=1e-9)
            stamps_per_frame.setdefault(child, []).append(stamp)
        before_jump = {c: [s for s in v if s >= 100_000_000_000] for c, v in stamps_per_frame.items()}
        for child, stamps in before_jump.items():
            self.assertEqual(len(stamps), len(set(stamps)), f"{child} published twice with one stamp")


if __name__ == "__main__":
    rostest.rosrun("lirl15", "bad_joint_states", BadJointStates, sys.argv)
