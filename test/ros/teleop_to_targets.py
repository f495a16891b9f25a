#!/usr/bin/env python3
"""rostest: the tool teleop brings the tool to a target pose on /tf.

A target pose (the matrix oracle's tool pose at chosen joint values) sent
to /tool_teleop/target_pose must appear as base_link -> tool0 on /tf,
computed by the transform publisher from the teleop's joint states, within
1e-8; an unreachable target leaves the tool where it was, says why on
/tool_teleop/status and turns the marker's sphere red; a stream of targets
(a drag) gives joint velocities, and /tool_teleop/tool_twist is the twist
that the oracle's matrices give for them; a target that only another
configuration reaches holds the arm and the status says so. Every wait
has a deadline.
"""

import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped, TwistStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import InteractiveMarkerUpdate

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
from oracle import (LIRL15_ROWS, chain_matrices, matrix_of_transform,  # noqa: E402
                    quaternion_of_matrix)
from ros_test_tools import wait_for  # noqa: E402

INITIAL = [0.0, 0.3, -0.5, 0.0, 0.8, 0.0]
TARGET_Q = [0.25, 0.45, -0.35, 0.3, 0.9, -0.2]
TOLERANCE = 1e-8          # IK to 1e-9, then /tf's floats composed by tf2
DEADLINE = 15.0
STARTUP = 90.0
"""Seconds for the teleops to come up: with numba's cache cold a node compiles
its closed form first (~20 s of CPU on a loaded machine; it once took 19 s)."""
RED = (1.0, 0.0, 0.0)


def tool(q):
    return chain_matrices(LIRL15_ROWS, q)[-1]


def pose_stamped(m, frame="base_link"):
    message = PoseStamped()
    message.header.frame_id = frame
    message.header.stamp = rospy.Time.now()
    p, r = message.pose.position, message.pose.orientation
    p.x, p.y, p.z = m[:3, 3]
    r.w, r.x, r.y, r.z = quaternion_of_matrix(m[:3, :3])
    return message


class ToolTeleopTest(unittest.TestCase):

    def setUp(self):
        rospy.init_node("tool_teleop_test")
        self.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(60))
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.status = []
        self.colours = []
        self.joint_states, self.twists = {}, {}
        rospy.Subscriber("/tool_teleop/status", String, lambda m: self.status.append(m.data))
        rospy.Subscriber("/tool_teleop/update", InteractiveMarkerUpdate, self._update)
        rospy.Subscriber("/joint_states", JointState,
                         lambda m: self.joint_states.__setitem__(m.header.stamp.to_nsec(), m))
        rospy.Subscriber("/tool_teleop/tool_twist", TwistStamped,
                         lambda m: self.twists.__setitem__(m.header.stamp.to_nsec(), m))
        self.targets = rospy.Publisher("/tool_teleop/target_pose", PoseStamped,
                                       queue_size=100)
        wait_for(lambda: self.targets.get_num_connections() > 0, "the teleop to subscribe",
                 STARTUP)

    def _update(self, message):
        for marker in message.markers:
            c = marker.controls[0].markers[0].color
            self.colours.append((c.r, c.g, c.b))

    def tool_on_tf(self):
        try:
            t = self.buffer.lookup_transform("base_link", "tool0", rospy.Time(0))
        except tf2_ros.TransformException:
            return None
        return matrix_of_transform(t.transform)

    def wait_for_tool(self, expected, what):
        wait_for(lambda: self.tool_on_tf() is not None and
                 np.abs(self.tool_on_tf() - expected).max() <= TOLERANCE, what, DEADLINE)

    def test_targets_on_a_topic_move_the_tool_on_tf(self):
        self.wait_for_tool(tool(INITIAL), "tool0 at the initial positions on /tf")
        target = tool(TARGET_Q)
        self.targets.publish(pose_stamped(target))
        self.wait_for_tool(target, "tool0 at the target on /tf")
        wait_for(lambda: self.status and self.status[-1] == "ok", "status ok", DEADLINE)

        # out of reach: the arm holds still, the status says why, the sphere turns red
        far = target.copy()
        far[:3, 3] = [3.0, 0.0, 0.5]
        self.targets.publish(pose_stamped(far))
        wait_for(lambda: self.status and self.status[-1].startswith("unreachable"),
                 "status unreachable", DEADLINE)
        wait_for(lambda: RED in self.colours, "a red marker", DEADLINE)
        for _ in range(10):
            np.testing.assert_allclose(self.tool_on_tf(), target, rtol=0, atol=TOLERANCE)
            time.sleep(0.1)
        # a target in another frame, or with a NaN, is refused, and the
        # status says why (issue 21, point 15: it stayed at the reason before)
        self.targets.publish(pose_stamped(target))
        wait_for(lambda: self.status and self.status[-1] == "ok", "status ok", DEADLINE)
        self.targets.publish(pose_stamped(tool(INITIAL), frame="tool0"))
        wait_for(lambda: self.status and self.status[-1].startswith(
            "target in frame 'tool0' ignored"), "status: another frame", DEADLINE)
        bad = pose_stamped(target)
        bad.pose.position.x = float("nan")
        self.targets.publish(bad)
        wait_for(lambda: self.status and self.status[-1].startswith(
            "target refused: target position: contains NaN"), "status: NaN", DEADLINE)
        time.sleep(0.2)
        np.testing.assert_allclose(self.tool_on_tf(), target, rtol=0, atol=TOLERANCE)

        # a drag: 1 cm steps at 20 Hz; the sphere is yellow again
        self.colours.clear()
        for k in range(1, 21):
            step = target.copy()
            step[:3, 3] += [0.0, 0.01 * k, 0.0]
            self.targets.publish(pose_stamped(step))
            time.sleep(0.05)
        self.wait_for_tool(step, "tool0 at the end of the drag")
        wait_for(lambda: self.colours and self.colours[-1] != RED, "the marker not red",
                 DEADLINE)
        self.check_twists()

        # behind joint 1's axis, reached by the back shoulder only: the arm
        # keeps its configuration and holds, the status names both (issue 19)
        behind = tool(INITIAL)
        behind[:3, 3] = [-0.1, 0.0, 1.5]
        self.targets.publish(pose_stamped(behind))
        wait_for(lambda: self.status and self.status[-1].startswith(
            "needs another configuration: the arm is front up noflip; the target is "
            "reached back down"), "status: another configuration", DEADLINE)
        wait_for(lambda: self.colours and self.colours[-1] == RED, "a red marker", DEADLINE)
        for _ in range(5):
            np.testing.assert_allclose(self.tool_on_tf(), step, rtol=0, atol=TOLERANCE)
            time.sleep(0.1)

    def test_joint_states_go_on_while_a_slow_target_is_solved(self):
        """Issue 21, point 16: with many ~seeds one unreachable target
        stopped /joint_states while it was solved (the loop solved, then
        published). The teleop in /slow tries 200 seeds, for seconds."""
        arrivals, status = [], []
        rospy.Subscriber("/slow/joint_states", JointState,
                         lambda m: arrivals.append(time.monotonic()))
        rospy.Subscriber("/slow/tool_teleop/status", String,
                         lambda m: status.append((time.monotonic(), m.data)))
        targets = rospy.Publisher("/slow/tool_teleop/target_pose", PoseStamped,
                                  queue_size=1)
        wait_for(lambda: targets.get_num_connections() > 0 and arrivals and status,
                 "the slow teleop", STARTUP)
        far = tool(INITIAL)
        far[:3, 3] = [3.0, 0.0, 0.5]
        sent = time.monotonic()
        targets.publish(pose_stamped(far))
        wait_for(lambda: status[-1][1].startswith("unreachable"), "status unreachable",
                 DEADLINE * 4)
        answered = status[-1][0]
        during = [t for t in arrivals if sent < t < answered]
        self.assertGreater(answered - sent, 0.5, "a solve of 200 seeds this fast?")
        self.assertGreaterEqual(len(during), 5, f"joint states while solving for "
                                f"{answered - sent:.1f} s")

    def check_twists(self):
        """Each twist is the oracle's for its joint state's velocities."""
        h = 1e-6
        compared = 0
        for stamp, twist in sorted(self.twists.items()):
            state = self.joint_states.get(stamp)
            if state is None or not any(state.velocity):
                continue
            q, qdot = np.array(state.position), np.array(state.velocity)
            ahead, behind = tool(q + h * qdot), tool(q - h * qdot)
            linear = (ahead[:3, 3] - behind[:3, 3]) / (2 * h)
            spin = (ahead[:3, :3] - behind[:3, :3]) / (2 * h) @ tool(q)[:3, :3].T
            angular = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
            got = twist.twist
            np.testing.assert_allclose([got.linear.x, got.linear.y, got.linear.z], linear,
                                       rtol=0, atol=1e-6 * (1 + np.abs(qdot).sum()))
            np.testing.assert_allclose([got.angular.x, got.angular.y, got.angular.z],
                                       angular, rtol=0, atol=1e-6 * (1 + np.abs(qdot).sum()))
            compared += 1
        self.assertGreaterEqual(compared, 5, "joint states with velocities and their twists")


if __name__ == "__main__":
    rostest.rosrun("lirl15", "teleop_on_tf", ToolTeleopTest, sys.argv)
