#!/usr/bin/env python3
"""rostest: the player plays a task-space program, and /tf keeps the tool on its lines.

config/trajectories/pick_and_place_program.yaml moves the tool in straight
lines between points it states (written again here, with the segments'
times). For every joint state the player sends during those segments, the
pose of tool0 in base_link that tf2 composes from the transform publisher's
/tf must lie on its line, where the quintic time law puts it, within 1e-9 m,
pointing straight down within 1e-9 rad. The player's first message is time
0 of the program.
"""

import math
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import JointState

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
from oracle import matrix_of_transform  # noqa: E402
from ros_test_tools import PublishedStamps, wait_for  # noqa: E402

TOLERANCE = 1e-9
DURATION = 12.5
HOME = (0.81, 0.0, 1.07)       # tool0 at joints (0, 0, 0, 0, 90 deg, 0): 0.15 + 0.66, 0.45 + 0.61 + 0.11 - 0.1
PICK_HIGH, PICK_LOW = (0.9, -0.3, 0.35), (0.9, -0.3, 0.10)
PLACE_HIGH, PLACE_LOW = (0.3, 0.8, 0.35), (0.3, 0.8, 0.10)
LINES = [   # (start s, end s, from, to): the file's move_linear segments
    (0.0, 2.5, HOME, PICK_HIGH), (2.5, 3.5, PICK_HIGH, PICK_LOW),
    (4.0, 5.0, PICK_LOW, PICK_HIGH), (5.0, 7.5, PICK_HIGH, PLACE_HIGH),
    (7.5, 8.5, PLACE_HIGH, PLACE_LOW), (9.0, 10.0, PLACE_LOW, PLACE_HIGH)]
DOWN = np.diag([1.0, -1.0, -1.0])
MOVING_FRAMES = 6    # LIRL15's joints: a joint state whole on /tf


class ProgramOnTf(unittest.TestCase):

    def test_tool_stays_on_the_lines_of_the_program(self):
        rospy.init_node("program_on_tf")
        buffer = tf2_ros.Buffer(cache_time=rospy.Duration(60))
        tf2_ros.TransformListener(buffer)
        stamps = []
        rospy.Subscriber("/joint_states", JointState,
                         lambda m: stamps.append(m.header.stamp), queue_size=2000)
        published = PublishedStamps()   # (only whole joint states are compared)
        wait_for(lambda: stamps and (stamps[-1] - stamps[0]).to_sec() > DURATION + 0.5,
                 "a whole program of joint states", DURATION + 30)
        time.sleep(0.5)   # let the last transforms arrive
        compared = 0
        for stamp in stamps:
            if not published.whole(stamp, MOVING_FRAMES):
                continue
            t = (stamp - stamps[0]).to_sec() % DURATION
            for start, end, a, b in LINES:
                if not start < t < end:
                    continue
                try:
                    m = matrix_of_transform(
                        buffer.lookup_transform("base_link", "tool0", stamp).transform)
                except tf2_ros.TransformException:
                    break   # (the listener may have joined after the first stamps)
                u = (t - start) / (end - start)
                s = u ** 3 * (10 - 15 * u + 6 * u * u)
                expected = np.array(a) + s * (np.array(b) - np.array(a))
                self.assertLessEqual(np.linalg.norm(m[:3, 3] - expected), TOLERANCE, t)
                chord = np.linalg.norm(m[:3, :3] - DOWN) / (2 * math.sqrt(2))
                self.assertLessEqual(2 * math.asin(min(1.0, chord)), TOLERANCE, t)
                compared += 1
        self.assertGreater(compared, 700, "poses compared on the lines (of about 900)")


if __name__ == "__main__":
    rostest.rosrun("lirl15", "program_on_tf", ProgramOnTf, sys.argv)
