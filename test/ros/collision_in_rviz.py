#!/usr/bin/env python3
"""rostest: the collision monitor's markers and topics, and the teleop's refusal.

The scene arrives as a latched MarkerArray, one marker per object of the
cell file (read here with PyYAML) with its shape and size. Joint states at
1 kHz: the monitor checks the newest at its own rate (~30 Hz, not 1 kHz),
and ~clearance is what FCL, asked by the test with its own meshes and DH
matrices, gives. A configuration through the table sets ~in_collision and
turns exactly the links FCL finds colliding red. A reachable tool target
inside the table is refused by the teleop (status, red marker, arm held),
a clear one is taken. Every wait has a deadline.
"""

import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, String
from visualization_msgs.msg import InteractiveMarkerUpdate, Marker, MarkerArray

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
from collision_oracle import LINKS, ROOT, CellOracle, cell_objects, link_frames, link_meshes  # noqa: E402
from ros_test_tools import wait_for  # noqa: E402

DEADLINE = 20.0
# s: the monitor subscribes after its first check, which on a fresh clone
# compiles the collision kernels (12 to 17 s on the 2-core machine, more
# while the teleop compiles beside it; the numba cache makes it ~1 s after)
STARTUP = 90.0
NAMES = [f"joint_{i}" for i in range(1, 7)]
HOME = [0.0, 0.0, 0.0, 0.0, 1.5707963, 0.0]
THROUGH_TABLE = list(np.radians([0, 80, 30, 0, 0, 0]))
FIXTURE = os.path.join(ROOT, "meshes", "scene", "fixture.stl")
RED = (1.0, 0.0, 0.0)
SHAPES = {"box": Marker.CUBE, "cylinder": Marker.CYLINDER, "sphere": Marker.SPHERE,
          "mesh": Marker.MESH_RESOURCE, "half_space": Marker.CUBE}


class CollisionMonitorTest(unittest.TestCase):

    def setUp(self):
        rospy.init_node("collision_monitor_test")
        self.scene, self.links = [], {}
        self.clearances, self.collisions, self.lines = [], [], []
        self.status, self.colours, self.teleop_states = [], [], []
        rospy.Subscriber("/collision_monitor/scene_markers", MarkerArray,
                         lambda m: self.scene.append(m))
        rospy.Subscriber("/collision_monitor/link_markers", MarkerArray, self._links)
        rospy.Subscriber("/collision_monitor/clearance", Float64,
                         lambda m: self.clearances.append((time.monotonic(), m.data)))
        rospy.Subscriber("/collision_monitor/in_collision", Bool,
                         lambda m: self.collisions.append((time.monotonic(), m.data)))
        rospy.Subscriber("/collision_monitor/closest_pair", Marker, lambda m: self.lines.append(m))
        rospy.Subscriber("/tool_teleop/status", String, lambda m: self.status.append(m.data))
        rospy.Subscriber("/tool_teleop/update", InteractiveMarkerUpdate, self._update)
        rospy.Subscriber("/teleop_joint_states", JointState,
                         lambda m: self.teleop_states.append(list(m.position)))
        self.joints = rospy.Publisher("/joint_states", JointState, queue_size=10)
        self.targets = rospy.Publisher("/tool_teleop/target_pose", PoseStamped, queue_size=10)
        wait_for(lambda: self.joints.get_num_connections() > 0, "the monitor to subscribe",
                 STARTUP)
        self.oracle = CellOracle(link_meshes(), FIXTURE)

    def _links(self, message):
        for marker in message.markers:
            link = marker.ns[len("link "):]
            if marker.action == Marker.DELETE:
                self.links.pop(link, None)
            else:
                self.links[link] = (marker.color.r, marker.color.g, marker.color.b)

    def _update(self, message):
        for marker in message.markers:
            c = marker.controls[0].markers[0].color
            self.colours.append((c.r, c.g, c.b))

    def _stream(self, q, seconds, rate=1000.0):
        """Joint states at ``rate`` for ``seconds``, stamped now."""
        message = JointState(name=NAMES, position=list(q))
        period, end = 1.0 / rate, time.monotonic() + seconds
        while time.monotonic() < end:
            message.header.stamp = rospy.Time.now()
            self.joints.publish(message)
            time.sleep(period)

    def test_markers_topics_and_the_teleop(self):
        # the scene, latched
        wait_for(lambda: self.scene, "the scene markers", DEADLINE)
        markers = {m.ns: m for m in self.scene[-1].markers if m.action == Marker.ADD}
        for name, kind, sizes, pose, _ in cell_objects():
            self.assertIn(name, markers)
            self.assertEqual(markers[name].type, SHAPES[kind])
            self.assertEqual(markers[name].header.frame_id, "base_link")
            if kind == "box":
                scale = markers[name].scale
                np.testing.assert_allclose([scale.x, scale.y, scale.z], sizes["size"])
                p = markers[name].pose.position
                np.testing.assert_allclose([p.x, p.y, p.z], pose[:3, 3], atol=1e-12)
        self.assertEqual(markers["fixture"].mesh_resource,
                         "package://lirl15/meshes/scene/fixture.stl")

        # clear, at 1 kHz: checked at the monitor's rate, the clearance FCL gives
        start = time.monotonic()
        self._stream(HOME, 2.0)
        recent = [d for t, d in self.clearances if t > start + 1.0]
        self.assertTrue(recent, "no clearance while joint states came at 1 kHz")
        self.assertLess(len(recent), 60, "the monitor checked more often than its rate")
        self.oracle.place(link_frames(np.array(HOME))[0])
        self.assertAlmostEqual(recent[-1], self.oracle.clearance(), delta=5e-6)
        self.assertFalse(self.collisions[-1][1])
        self.assertFalse(any(c == RED for c in self.links.values()))
        wait_for(lambda: self.lines, "the closest-pair line", DEADLINE)
        self.assertEqual(len(self.lines[-1].points), 2)

        # through the table: in collision, exactly FCL's colliding links red
        switched = time.monotonic()
        self._stream(THROUGH_TABLE, 1.0)
        self.assertTrue(self.collisions[-1][1])
        self.assertLess(min(t for t, hit in self.collisions if hit and t > switched) - switched,
                        0.5, "in_collision came late: not the newest state checked")
        self.oracle.place(link_frames(np.array(THROUGH_TABLE))[0])
        expected = {name for pair in self.oracle.colliding() for name in pair} & set(LINKS)
        self.assertTrue(expected, "the configuration must collide")
        wait_for(lambda: {l for l, c in self.links.items() if c == RED} == expected,
                 f"links {sorted(expected)} red", DEADLINE)
        self.assertLess(self.clearances[-1][1], 0.0)

        # the teleop refuses a target inside the table, and takes a clear one
        wait_for(lambda: self.targets.get_num_connections() > 0 and self.teleop_states,
                 "the teleop", DEADLINE)
        held = self.teleop_states[-1]
        self.targets.publish(self._target((0.8, 0.0, 0.0)))
        wait_for(lambda: self.status and self.status[-1].startswith("in collision"),
                 "the teleop to refuse the target in the table", DEADLINE)
        self.assertIn("table", self.status[-1])
        wait_for(lambda: self.colours and self.colours[-1] == RED, "the marker red", DEADLINE)
        time.sleep(0.3)
        np.testing.assert_allclose(self.teleop_states[-1], held, atol=1e-12)
        self.targets.publish(self._target((0.8, 0.0, 0.5)))
        wait_for(lambda: self.status[-1] == "ok", "the teleop to take the clear target", DEADLINE)

    @staticmethod
    def _target(position):
        message = PoseStamped()
        message.header.frame_id = "base_link"
        message.header.stamp = rospy.Time.now()
        p, r = message.pose.position, message.pose.orientation
        p.x, p.y, p.z = position
        r.w, r.x, r.y, r.z = 0.0, 1.0, 0.0, 0.0     # tool pointing down
        return message


if __name__ == "__main__":
    rostest.rosrun("lirl15", "collision_in_rviz", CollisionMonitorTest)
