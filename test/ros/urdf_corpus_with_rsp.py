#!/usr/bin/env python3
"""rostest: every accepted URDF of the corpus, our node beside robot_state_publisher.

urdf_corpus.test starts, for each accepted file of test/urdf/corpus, both
publishers in /corpus/CASE on robot_description as roslaunch's textfile=
loads it (a string, encoding declaration and byte order mark included).
Here, for each robot: the fixed frames on /tf_static and, over seeded random
joint states within the limits, the moving frames on /tf are the same frames
with the same transforms within 1e-9 (m, and quaternion components with q
and -q alike). Where robot_state_publisher leaves a joint out that the URDF
defines (expected.yaml's rsp_unset: a mimic chain it evaluates in name
order), our transform of it is checked against the matrix oracle instead.
Every wait has a deadline.
"""

import math
import os
import sys
import unittest
import xml.etree.ElementTree as ElementTree

import numpy as np
import rospy
import rostest
import yaml
from sensor_msgs.msg import JointState

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from compare_with_rsp import Collector, same_pose  # noqa: E402  (test/ros)
from oracle import matrix_of_pose  # noqa: E402  (test/oracle.py)
from ros_test_tools import wait_for  # noqa: E402
from urdf_oracle import MatrixURDF  # noqa: E402  (test/urdf_oracle.py)

CORPUS = os.path.join(os.path.dirname(HERE), "urdf", "corpus")
with open(os.path.join(CORPUS, "expected.yaml"), encoding="utf-8") as _stream:
    EXPECTED = yaml.safe_load(_stream)
ACCEPTED = sorted(name for name, e in EXPECTED.items() if "refused" not in e)
TOLERANCE = 1e-9
SAMPLES = 15
STARTUP = 90.0      # seconds for all the nodes of all the robots to come up
DEADLINE = 10.0     # seconds to wait for any one answer
MOVABLE = ("revolute", "continuous", "prismatic")


class Robot:
    """One corpus robot: its joints read here with ElementTree, its topics."""

    def __init__(self, case):
        self.case = case
        with open(os.path.join(CORPUS, f"{case}.urdf"), "rb") as stream:
            data = stream.read()
        self.oracle = MatrixURDF(data)
        self.limits = {}
        for joint in ElementTree.fromstring(data).findall("joint"):
            limit = joint.find("limit")
            if joint.get("type") in ("revolute", "prismatic"):
                self.limits[joint.get("name")] = (float(limit.get("lower", 0)),
                                                  float(limit.get("upper", 0)))
            else:
                self.limits[joint.get("name")] = (-math.pi, math.pi)
        joints = self.oracle.joints
        self.independent = [j["name"] for j in joints if j["type"] in MOVABLE and not j["mimic"]]
        self.movable = [j for j in joints if j["type"] in MOVABLE]
        self.fixed = [j for j in joints if j["type"] == "fixed"]
        self.unset = set(EXPECTED[case].get("rsp_unset", []))
        namespace = f"/corpus/{case}"
        self.ours, self.theirs = Collector(f"{namespace}/dq"), Collector(f"{namespace}/rsp")
        self.publisher = rospy.Publisher(f"{namespace}/joint_states", JointState,
                                         queue_size=100)

    def connected(self):
        return (self.publisher.get_num_connections() >= 2 and
                self.ours.subscriber.get_num_connections() > 0 and
                self.theirs.subscriber.get_num_connections() > 0)

    def publish(self, stamp, positions):
        message = JointState(name=list(self.independent), position=list(positions))
        message.header.stamp = stamp
        self.publisher.publish(message)
        return stamp.to_nsec()

    def edges(self, joints):
        return {(j["parent"], j["child"]) for j in joints}


class SameFramesAsRobotStatePublisher(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("urdf_corpus_with_rsp")
        cls.robots = {case: Robot(case) for case in ACCEPTED}
        wait_for(lambda: all(r.connected() for r in cls.robots.values()),
                 "every corpus robot's publishers and tf topics", STARTUP)
        cls.warm_up()

    @classmethod
    def warm_up(cls):
        """Send zero joint states until every publisher of every robot has
        answered one (a first message can be lost while connections settle)."""
        start, k = rospy.Time.now(), 0

        def answered():
            return all(r.ours.by_stamp and r.theirs.by_stamp for r in cls.robots.values())

        end = rospy.get_time() + DEADLINE
        while not answered():
            if rospy.get_time() > end or rospy.is_shutdown():
                raise AssertionError("a corpus robot's publishers answered no joint state")
            k += 1
            for robot in cls.robots.values():
                robot.publish(start + rospy.Duration(0, 1_000_000 * k),
                              [0.0] * len(robot.independent))
            rospy.sleep(0.1)
        rospy.sleep(0.5)   # the answers to the last warm-up messages
        for robot in cls.robots.values():
            robot.ours.by_stamp.clear()
            robot.theirs.by_stamp.clear()

    def test_the_launch_file_runs_every_accepted_corpus_file(self):
        launched = {case for case in EXPECTED if rospy.has_param(f"/corpus/{case}/robot_description")}
        self.assertEqual(launched, set(ACCEPTED))

    def check_robot(self, case):
        robot = self.robots[case]
        fixed = robot.edges(robot.fixed)
        wait_for(lambda: set(robot.theirs.static) == fixed, f"{case}: rsp's /tf_static", DEADLINE)
        wait_for(lambda: set(robot.ours.static) == fixed, f"{case}: our /tf_static", DEADLINE)
        for frames, pose in robot.theirs.static.items():
            self.assertTrue(same_pose(robot.ours.static[frames], pose), (case, frames))
        moving = robot.edges(robot.movable)
        unset = robot.edges([j for j in robot.movable if j["name"] in robot.unset])
        rng = np.random.default_rng(sum(map(ord, case)))
        start = rospy.Time.now()
        for k in range(SAMPLES):
            q = [rng.uniform(*robot.limits[name]) for name in robot.independent]
            stamp = robot.publish(start + rospy.Duration(0, 5_000_000 * (k + 1)), q)
            wait_for(lambda: set(robot.ours.by_stamp.get(stamp, ())) == moving,
                     f"{case}: our transforms of joint state {k}", DEADLINE)
            wait_for(lambda: set(robot.theirs.by_stamp.get(stamp, ())) == moving - unset,
                     f"{case}: rsp's transforms of joint state {k}", DEADLINE)
            ours, theirs = robot.ours.by_stamp[stamp], robot.theirs.by_stamp[stamp]
            for frames, pose in theirs.items():
                self.assertTrue(same_pose(ours[frames], pose),
                                f"{case}, joint state {k}, {frames}: ours {ours[frames]}, "
                                f"rsp {pose}")
            values = robot.oracle.values(dict(zip(robot.independent, q)))
            for joint in robot.movable:
                frames = (joint["parent"], joint["child"])
                if frames in unset:
                    pose = ours[frames]
                    error = matrix_of_pose(pose[:3], pose[3:]) - robot.oracle.joint_matrix(
                        joint, values[joint["name"]])
                    self.assertLess(np.abs(error).max(), TOLERANCE, (case, k, frames))
        # nothing more than the joint states sent, and nothing from another robot
        self.assertEqual(len(robot.ours.by_stamp), SAMPLES, case)
        self.assertEqual(len(robot.theirs.by_stamp), SAMPLES, case)


def _case_test(case):
    return lambda self: self.check_robot(case)


for _case in ACCEPTED:
    setattr(SameFramesAsRobotStatePublisher, f"test_{_case}", _case_test(_case))


if __name__ == "__main__":
    rostest.rosrun("lirl15", "urdf_corpus_same_frames_as_rsp",
                   SameFramesAsRobotStatePublisher, sys.argv)
