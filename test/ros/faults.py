#!/usr/bin/env python3
"""rostest: the demo's graph (launch/display.launch) survives its faults.

Against launch/display.launch without RViz (the node runs with
``--respawn`` there: src/dq_fk/ros/respawn.py starts it again after a crash),
one fault after another, each started from a graph that works:

1. the node is killed (SIGKILL): it is started again (a new pid), it
   sends /tf_static again (latched: this test, already subscribed, gets
   it) and /tf resumes for the joint states that keep coming;
2. the joint-state source goes silent (the player is stopped with SIGSTOP
   for a few seconds, its connection left open): no /tf meanwhile, and /tf
   resumes as soon as it sends again (SIGCONT);
3. the player is restarted mid-trajectory (SIGINT, then a new one under the
   same name, as a user would): the node connects to it by itself and keeps
   publishing, with stamps later than any before.

Throughout, no stamp is ever sent twice on /tf, and every /tf checked
after a fault is right: base_link -> link_6 at that stamp (tf2, /tf and
/tf_static composed) is DH frame 6 of the joint values of the JointState
with that stamp, written out as 4x4 matrices (test/oracle.py), 1e-9. How long each recovery took is logged, not judged.
Every wait has a deadline.
"""

import os
import signal
import subprocess
import sys
import threading
import time
import unittest
import xmlrpc.client

import numpy as np
import rosgraph
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage
from urdf_parser_py.urdf import URDF

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_transform  # noqa: E402  (test/oracle.py)

NODE = "/dq_transform_publisher"
PLAYER = "/trajectory_player"
TOLERANCE = 1e-9
DEADLINE = 30.0      # seconds to wait for any one thing
SILENCE = 3.0        # seconds the joint-state source is stopped
CHECKED = 10         # /tf messages checked against the oracle after each fault


def wait_for(condition, what, deadline=DEADLINE):
    end = time.monotonic() + deadline
    while True:
        result = condition()
        if result:
            return result
        if time.monotonic() > end or rospy.is_shutdown():
            raise AssertionError(f"timed out after {deadline:g} s waiting for {what}")
        time.sleep(0.02)


class Graph:
    """What this test sees: /tf, /tf_static and /joint_states, with receipt
    times (time.monotonic) and the callerid of the sender."""

    def __init__(self):
        self.lock = threading.Lock()
        self.tf = []            # (receipt, callerid, stamp ns)
        self.tf_static = []     # (receipt, callerid, number of transforms)
        self.joint_states = {}  # stamp ns -> {joint: position}
        self.master = rosgraph.Master(rospy.get_name())
        self.subscribers = [
            rospy.Subscriber("/tf", TFMessage, self._on_tf, queue_size=1000),
            rospy.Subscriber("/tf_static", TFMessage, self._on_static, queue_size=100),
            rospy.Subscriber("/joint_states", JointState, self._on_joint_state,
                             queue_size=1000)]

    def _on_tf(self, message):
        with self.lock:
            self.tf.append((time.monotonic(), message._connection_header["callerid"],
                            message.transforms[0].header.stamp.to_nsec()))

    def _on_static(self, message):
        with self.lock:
            self.tf_static.append((time.monotonic(), message._connection_header["callerid"],
                                   len(message.transforms)))

    def _on_joint_state(self, message):
        with self.lock:
            self.joint_states[message.header.stamp.to_nsec()] = dict(
                zip(message.name, message.position))

    def tf_since(self, t):
        """(receipt, stamp ns) of the node's /tf received after ``t``."""
        with self.lock:
            return [(r, s) for r, c, s in self.tf if c == NODE and r > t]

    def pid(self, name):
        """The pid the node ``name`` reports, or None while it is not there."""
        try:
            uri = self.master.lookupNode(name)
            code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())
        except (OSError, rosgraph.MasterError):
            return None
        return pid if code == 1 else None


class Faults(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("faults")
        robot = URDF.from_xml_string(rospy.get_param("/robot_description"))
        cls.fixed = len([j for j in robot.joints if j.type == "fixed"])
        cls.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(120))
        cls.listener = tf2_ros.TransformListener(cls.buffer)
        cls.graph = Graph()
        wait_for(lambda: all(s.get_num_connections() for s in cls.graph.subscribers),
                 "the connections of /tf, /tf_static and /joint_states")

    def setUp(self):
        wait_for(lambda: len(self.graph.tf_since(time.monotonic() - 1.0)) >= 10,
                 "/tf from the node before the fault")

    def tearDown(self):
        # Never a stamp sent twice on /tf, whatever restarted.
        with self.graph.lock:
            stamps = [s for _, c, s in self.graph.tf if c == NODE]
        self.assertEqual(len(stamps), len(set(stamps)), "a /tf stamp sent twice")

    def check_values(self, since, what):
        """The first CHECKED /tf stamps after ``since`` are the oracle's FK."""
        stamps = wait_for(lambda: [s for _, s in self.graph.tf_since(since)][:CHECKED]
                          if len(self.graph.tf_since(since)) >= CHECKED else None,
                          f"{CHECKED} /tf messages {what}")
        for stamp in stamps:
            q = wait_for(lambda: self.graph.joint_states.get(stamp),
                         f"the JointState of a /tf stamp {what}")
            expected = chain_matrices(LIRL15_ROWS, [q[f"joint_{i}"] for i in range(1, 7)])[5]
            got = self.buffer.lookup_transform("base_link", "link_6", rospy.Time(0, stamp),
                                               rospy.Duration(DEADLINE))
            self.assertLess(np.abs(matrix_of_transform(got.transform) - expected).max(), TOLERANCE,
                            f"base_link -> link_6 at {stamp} {what}")
        return stamps

    def test_1_node_killed_is_respawned_and_resumes(self):
        old = self.graph.pid(NODE)
        self.assertIsNotNone(old)
        killed = time.monotonic()
        with self.graph.lock:
            last_stamp = max(s for _, c, s in self.graph.tf if c == NODE)
        os.kill(old, signal.SIGKILL)
        new = wait_for(lambda: (self.graph.pid(NODE) or old) != old and self.graph.pid(NODE),
                       "roslaunch to start the node again")
        static = wait_for(lambda: [n for r, c, n in self.graph.tf_static
                                   if c == NODE and r > killed],
                          "/tf_static from the new node")
        self.assertEqual(static[0], self.fixed, "fixed transforms on the new /tf_static")
        stamps = self.check_values(killed, "after the respawn")
        self.assertGreater(min(stamps), last_stamp)
        resumed = self.graph.tf_since(killed)[0][0]
        rospy.loginfo(f"faults: node killed (pid {old}), respawned as pid {new}; /tf "
                      f"again after {resumed - killed:.2f} s")

    def test_2_silent_source_resumes_at_once(self):
        player = self.graph.pid(PLAYER)
        self.assertIsNotNone(player)
        os.kill(player, signal.SIGSTOP)
        stopped = time.monotonic()
        self.addCleanup(os.kill, player, signal.SIGCONT)   # even when the test fails
        time.sleep(SILENCE)
        os.kill(player, signal.SIGCONT)
        resumed_at = time.monotonic()
        silent = [r for r, _ in self.graph.tf_since(stopped + 0.5) if r < resumed_at]
        self.assertEqual(silent, [], "/tf while the source was silent")
        self.check_values(resumed_at, "after the source resumed")
        first = self.graph.tf_since(resumed_at)[0][0]
        rospy.loginfo(f"faults: source silent for {SILENCE:g} s; /tf again "
                      f"{1000 * (first - resumed_at):.0f} ms after it resumed")

    def test_3_player_restarted_mid_trajectory(self):
        old = self.graph.pid(PLAYER)
        self.assertIsNotNone(old)
        os.kill(old, signal.SIGINT)
        wait_for(lambda: self.graph.pid(PLAYER) is None, "the player to end")
        stopped = time.monotonic()
        with self.graph.lock:
            last_stamp = max(s for _, c, s in self.graph.tf if c == NODE)
        # A new player under the same name; its parameters are still set. It
        # waits for both subscribers, the node and this test: with one, its
        # first joint states could reach the node alone (it connected a few
        # ms before this test, twice in twenty runs), and this test would
        # wait for ever for the joint state of a /tf stamp.
        player = subprocess.Popen(["rosrun", "lirl15", "trajectory_player",
                                   f"__name:={PLAYER[1:]}", "_subscribers:=2"],
                                  stdin=subprocess.DEVNULL, start_new_session=True)
        self.addCleanup(self._stop, player)
        stamps = self.check_values(stopped, "after the player restarted")
        self.assertGreater(min(stamps), last_stamp)
        first = self.graph.tf_since(stopped)[0][0]
        rospy.loginfo(f"faults: player restarted; /tf again {first - stopped:.2f} s after "
                      f"the old one ended (the new one's start-up included)")

    @staticmethod
    def _stop(process):
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
            try:
                process.wait(DEADLINE)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(DEADLINE)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "faults", Faults, sys.argv)
