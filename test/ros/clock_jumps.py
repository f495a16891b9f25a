#!/usr/bin/env python3
"""rostest: the node and the player go on when the clock jumps, back and forward.

This test drives /clock (simulated time, a simulated second each wall
second, in steps of 10 ms): phase A from 1000 s, then a jump back to 500 s
(B, as ``rosbag play --loop --clock`` or a simulation reset), then a jump
forward to 3000 s (C); then the player is stopped while the clock runs on
(D). In each of A, B and C, once ``SETTLE`` wall seconds have passed:

* /tf from our node carries the moving frames at the player's stamps of
  that phase, equal within 1e-9 to robot_state_publisher's at the same
  stamps, and the fixed frames (``use_tf_static`` false) stamped half a
  second ahead of that phase's clock;
* the node prints the pose (read from its stdout log), not marked stale;
* the node publishes the end-effector marker;
* the player publishes joint states stamped on that phase's clock, and
  after the jump back it starts the trajectory again (its first message
  there is the one it started with).

In D the printed lines say the pose is stale, with an age within
``AGE_TOLERANCE`` of the wall time since the last joint state. Then /clock
stops too (E: a bag ended): the node goes on printing, stale, every line
at the same t (issue 21, point 20: a ROS timer stopped with the clock, and
printing stopped without a word). The t column counts from the first line
(it printed the clock's 1000 s, a bag's epoch seconds), and the first line
is not printed twice. The node
keeps one pid throughout (it never crashed and was started again) and
logs no error (rospy's log of the node). Every wait has a deadline.
"""

import glob
import math
import os
import re
import sys
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospkg
import rospy
import rostest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage
from urdf_parser_py.urdf import URDF
from visualization_msgs.msg import Marker

from compare_with_rsp import same_pose, vector   # (1e-9, q and -q alike)
from ros_test_tools import wait_for

NODE = "/dq_transform_publisher"
PLAYER = "/trajectory_player"
DEADLINE = 60.0     # wall seconds to wait for anything
PHASE = 5.0         # wall seconds of each phase
SETTLE = 1.5        # wall seconds after a jump before a phase is judged
AGE_TOLERANCE = 0.5  # s: the printed age against the wall time measured here
PHASES = (("A", 1000.0), ("B", 500.0), ("C", 3000.0))
POSE_LINE = re.compile(r"^\s*-?\d+\.\d{3} \|")
STALE = re.compile(r"stale: last joint state (\d+\.\d) s ago")


class DrivenClock:
    """/clock from a thread of its own, every 10 ms of wall time."""

    def __init__(self, start):
        self.publisher = rospy.Publisher("/clock", Clock, queue_size=10)
        self.lock = threading.Lock()
        self.now = start
        threading.Thread(target=self._run, daemon=True).start()

    stopped = False

    def _run(self):
        while not rospy.is_shutdown() and not self.stopped:
            with self.lock:
                self.now += 0.01
                now = self.now
            self.publisher.publish(Clock(clock=rospy.Time.from_sec(now)))
            time.sleep(0.01)

    def jump(self, to):
        with self.lock:
            self.now = to

    def stop(self):
        self.stopped = True


class Seen:
    """Everything received, each with its wall receipt time (time.monotonic)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.ours, self.rsp = [], []   # (receipt, stamp s, parent, child, pose vector)
        self.joint_states = []         # (receipt, stamp s, positions)
        self.markers = []              # (receipt, (x, y, z))
        self.lines = []                # (receipt, line of the node's stdout)
        self.subscribers = [
            rospy.Subscriber("/tf", TFMessage, self._tf, (self.ours, NODE), queue_size=1000),
            rospy.Subscriber("/rsp/tf", TFMessage, self._tf, (self.rsp, "/rsp"),
                             queue_size=1000),
            rospy.Subscriber("/joint_states", JointState, self._joint_state, queue_size=1000),
            rospy.Subscriber(f"{NODE}/end_effector_marker", Marker, self._marker,
                             queue_size=100)]

    def _tf(self, message, args):
        into, sender = args
        if message._connection_header["callerid"] != sender:
            return
        now = time.monotonic()
        with self.lock:
            into.extend((now, t.header.stamp.to_sec(), t.header.frame_id, t.child_frame_id,
                         vector(t.transform)) for t in message.transforms)

    def _joint_state(self, message):
        if message._connection_header["callerid"] == PLAYER:
            with self.lock:
                self.joint_states.append((time.monotonic(), message.header.stamp.to_sec(),
                                          tuple(message.position)))

    def _marker(self, message):
        p = message.pose.position
        with self.lock:
            self.markers.append((time.monotonic(), (p.x, p.y, p.z)))

    def follow(self, path):
        """Read the lines that ``path`` gets, in a thread, as they come."""
        def run():
            with open(path, encoding="utf-8", errors="replace") as stream:
                pending = ""
                while not rospy.is_shutdown():
                    chunk = stream.read()
                    if not chunk:
                        time.sleep(0.05)
                        continue
                    pending += chunk
                    *complete, pending = pending.split("\n")
                    now = time.monotonic()
                    with self.lock:
                        self.lines.extend((now, line) for line in complete)
        threading.Thread(target=run, daemon=True).start()

    def between(self, records, start, end):
        with self.lock:
            return [r for r in records if start <= r[0] < end]


def node_pid(name):
    """The pid of node ``name``, or None when it is not there."""
    try:
        uri = rosgraph.Master("/clock_jumps").lookupNode(name)
        return xmlrpc.client.ServerProxy(uri).getPid("/clock_jumps")[2]
    except (OSError, rosgraph.MasterError):
        return None


def node_log(pattern):
    """The path of one of the node's log files in this run's log folder:
    ``-stdout`` (its output, roslaunch's output="log") or ``""`` (rospy's log)."""
    folder = os.path.join(rospkg.get_log_dir(), rospy.get_param("/run_id"))
    name = re.compile(rf"dq_transform_publisher-\d+{pattern}\.log$")
    found = [p for p in glob.glob(os.path.join(folder, "*.log"))
             if name.match(os.path.basename(p))]
    return found[0] if found else None


class ClockJumps(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("clock_jumps")
        robot = URDF.from_xml_string(rospy.get_param("/robot_description"))
        cls.fixed_children = {j.child for j in robot.joints if j.type == "fixed"}
        cls.seen = Seen()
        cls.clock = DrivenClock(PHASES[0][1])
        wait_for(lambda: node_log("-stdout"), "the node's stdout log", DEADLINE)
        cls.seen.follow(node_log("-stdout"))
        seen = cls.seen
        wait_for(lambda: seen.ours and seen.rsp and seen.joint_states and seen.markers and
                 any(POSE_LINE.match(line) for _, line in seen.lines),
                 "/tf of both publishers, joint states, the marker and a printed pose",
                 DEADLINE)
        cls.pid_before = node_pid(NODE)
        cls.starts = {}   # phase -> (wall start, clock at the start)
        for name, clock in PHASES:
            if name == PHASES[0][0]:   # (running since the start)
                with cls.clock.lock:
                    clock = cls.clock.now
            else:
                cls.clock.jump(clock)
            cls.starts[name] = (time.monotonic(), clock)
            time.sleep(PHASE)
        with seen.lock:
            cls.last_joint_state = seen.joint_states[-1][0]
        try:
            master = rosgraph.Master("/clock_jumps")
            xmlrpc.client.ServerProxy(master.lookupNode(PLAYER)).shutdown(
                "/clock_jumps", "the test stops the joint states")
        except (OSError, rosgraph.MasterError):   # the player is gone: the checks say so
            pass
        cls.stopped = time.monotonic()
        time.sleep(PHASE)
        cls.end = time.monotonic()
        cls.clock.stop()          # E: the clock stops too
        time.sleep(PHASE)
        cls.clock_end = time.monotonic()
        cls.pid_after = node_pid(NODE)

    def window(self, name):
        """(wall start, wall end, clock start, clock end) of a phase, settled."""
        names = [n for n, _ in PHASES]
        start, clock = self.starts[name]
        k = names.index(name)
        end = self.starts[names[k + 1]][0] if k + 1 < len(names) else self.stopped
        # A began before the timers were judged (at start-up): no settling.
        settle = 0.0 if k == 0 else SETTLE
        return start + settle, end, clock, clock + (end - start) + 1.0

    def test_moving_frames_on_tf_in_every_phase_as_robot_state_publisher(self):
        for name, _ in PHASES:
            start, end, clock, clock_end = self.window(name)
            ours = [r for r in self.seen.between(self.seen.ours, start, end)
                    if r[3] not in self.fixed_children and clock <= r[1] < clock_end]
            theirs = {(r[1], r[2], r[3]): r[4]
                      for r in self.seen.between(self.seen.rsp, start - 1.0, end + 1.0)
                      if r[3] not in self.fixed_children}
            self.assertGreater(len(ours), 50, f"phase {name}: our moving frames")
            common = [r for r in ours if (r[1], r[2], r[3]) in theirs]
            self.assertGreater(len(common), 50, f"phase {name}: stamps both published")
            for r in common:
                self.assertTrue(same_pose(r[4], theirs[(r[1], r[2], r[3])]),
                                f"phase {name}, {r[2]} -> {r[3]} at {r[1]}")
            rospy.loginfo(f"phase {name}: {len(ours)} moving transforms, {len(common)} "
                          f"compared with robot_state_publisher's")

    def test_fixed_frames_on_tf_in_every_phase(self):
        for name, _ in PHASES:
            start, end, clock, clock_end = self.window(name)
            for records, who in ((self.seen.ours, "ours"), (self.seen.rsp, "rsp")):
                fixed = [r for r in self.seen.between(records, start, end)
                         if r[3] in self.fixed_children and
                         clock + 0.5 <= r[1] < clock_end + 0.5]
                children = {r[3] for r in fixed}
                self.assertEqual(children, self.fixed_children, f"phase {name}, {who}")
                self.assertGreater(len(fixed), 10 * len(children), f"phase {name}, {who}")
            theirs = {r[3]: r[4] for r in self.seen.rsp if r[3] in self.fixed_children}
            for r in self.seen.between(self.seen.ours, start, end):
                if r[3] in self.fixed_children:
                    self.assertTrue(same_pose(r[4], theirs[r[3]]), f"phase {name}, {r[3]}")

    def test_the_pose_is_printed_in_every_phase(self):
        for name, _ in PHASES:
            start, end, _, _ = self.window(name)
            lines = [line for _, line in self.seen.between(self.seen.lines, start, end)
                     if POSE_LINE.match(line)]
            # 5 Hz for at least 3.5 s
            self.assertGreaterEqual(len(lines), 10, f"phase {name}: {lines}")
            self.assertFalse([line for line in lines if "stale" in line], f"phase {name}")

    def test_the_marker_is_published_in_every_phase(self):
        for name, _ in PHASES:
            start, end, _, _ = self.window(name)
            markers = self.seen.between(self.seen.markers, start, end)
            self.assertGreaterEqual(len(markers), 10, f"phase {name}")
            self.assertTrue(all(math.isfinite(v) for _, p in markers for v in p))

    def test_the_player_goes_on_and_starts_again_after_the_jump_back(self):
        for name, _ in PHASES:
            start, end, clock, clock_end = self.window(name)
            states = [r for r in self.seen.between(self.seen.joint_states, start, end)
                      if clock <= r[1] < clock_end]
            self.assertGreater(len(states), 50, f"phase {name}: joint states")
        with self.seen.lock:
            first = self.seen.joint_states[0]
            back = next(r for r in self.seen.joint_states if 500.0 <= r[1] < 1000.0)
        self.assertEqual(back[2], first[2])

    def test_the_printed_pose_says_stale_when_joint_states_stop(self):
        lines = self.seen.between(self.seen.lines, self.stopped, self.end)
        stale = [(when, STALE.search(line)) for when, line in lines
                 if POSE_LINE.match(line) and STALE.search(line)]
        self.assertGreaterEqual(len(stale), 10, lines)
        for when, match in stale:
            self.assertLess(abs(float(match.group(1)) - (when - self.last_joint_state)),
                            AGE_TOLERANCE, match.group(0))
        late = [line for when, line in lines
                if when > self.last_joint_state + 1.0 + AGE_TOLERANCE and POSE_LINE.match(line)]
        self.assertTrue(late and all(STALE.search(line) for line in late), late)

    def test_the_pose_is_printed_stale_when_the_clock_stops_too(self):
        lines = [line for _, line in self.seen.between(self.seen.lines, self.end + SETTLE,
                                                       self.clock_end)
                 if POSE_LINE.match(line)]
        self.assertGreaterEqual(len(lines), 10, lines)   # 5 Hz for 3.5 s
        self.assertTrue(all(STALE.search(line) for line in lines), lines)
        self.assertEqual(len({line.split("|")[0] for line in lines}), 1, lines)

    def test_t_counts_from_the_first_line_which_is_printed_once(self):
        with self.seen.lock:
            lines = [line for _, line in self.seen.lines if POSE_LINE.match(line)]
        times = [float(line.split("|")[0]) for line in lines[:10]]
        self.assertLess(times[0], 1.0, lines[:2])   # not the clock's 1000 s
        self.assertEqual(len(set(times)), len(times), lines[:10])

    def test_the_node_never_restarted_and_logged_no_error(self):
        self.assertEqual(self.pid_before, self.pid_after)
        with open(node_log(""), encoding="utf-8", errors="replace") as stream:
            errors = [line for line in stream if "[ERROR]" in line or "Traceback" in line]
        self.assertFalse(errors)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "clock_jumps", ClockJumps, sys.argv)
