#!/usr/bin/env python3
"""rostest: a retimed program, as played on /joint_states, keeps its joint limits.

The player plays config/trajectories/pick_and_place_optimal.yaml once
(``timing: optimal``: as fast as config/lirl15_joint_limits.yaml allows).
The limits are read again here from the file (yaml, not the library), and
checked on what the player sent, by finite differences of the positions at
their stamps: a difference quotient is the mean of the velocity between
two samples, twice a second divided difference a weighted mean of the
acceleration over three, so neither can pass a limit the motion keeps.
Each must stay within its limit to 1e-6 relative, and so must the velocity
each message carries; and the motion must use its limits (no joint at 90 %
of one would be no test of optimal timing).
"""

import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import yaml
from sensor_msgs.msg import JointState

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from ros_test_tools import wait_for  # noqa: E402

LIMITS_FILE = os.path.join(os.path.dirname(os.path.dirname(HERE)), "config",
                           "lirl15_joint_limits.yaml")
NAMES = [f"joint_{i}" for i in range(1, 7)]
# s: the program's cycle (5.88 s, docs/timing.md), a little less: what must
# have been played; then the player is silent (played once)
AT_LEAST = 5.8
QUIET = 1.0           # s without a message: the program has been played
SLACK = 1e-6          # relative


class RetimedProgramLimits(unittest.TestCase):

    def test_the_played_joint_states_keep_the_limits(self):
        rospy.init_node("retimed_program_limits")
        with open(LIMITS_FILE, encoding="utf-8") as stream:
            table = yaml.safe_load(stream)["joint_limits"]
        velocity = np.array([table[n]["max_velocity"] for n in NAMES])
        acceleration = np.array([table[n]["max_acceleration"] for n in NAMES])
        messages = []
        rospy.Subscriber("/joint_states", JointState, messages.append, queue_size=2000)
        # (the player starts when this node subscribes, and stops at the end)
        heard = []
        rospy.Subscriber("/joint_states", JointState,
                         lambda _: heard.append(time.monotonic()), queue_size=2000)
        wait_for(lambda: len(heard) > 2 and time.monotonic() - heard[-1] > QUIET,
                 "the whole program on /joint_states", 90)
        self.assertGreaterEqual((messages[-1].header.stamp
                                 - messages[0].header.stamp).to_sec(), AT_LEAST)
        order = [list(messages[0].name).index(n) for n in NAMES]
        # (from the first stamp, in exact nanoseconds: epoch seconds as floats
        # are 2e-7 s apart, 2e-5 of a 10 ms step)
        t = np.array([(m.header.stamp - messages[0].header.stamp).to_sec() for m in messages])
        q = np.array([m.position for m in messages])[:, order]
        sent = np.array([m.velocity for m in messages])[:, order]
        self.assertTrue(np.all(np.diff(t) > 0), "stamps one after another")
        dt = np.diff(t)[:, None]
        mean_velocity = np.diff(q, axis=0) / dt
        mean_acceleration = 2 * np.diff(mean_velocity, axis=0) / (dt[:-1] + dt[1:])
        for name, values, limit in (("sent velocity", sent, velocity),
                                    ("velocity", mean_velocity, velocity),
                                    ("acceleration", mean_acceleration, acceleration)):
            used = np.abs(values) / limit
            k, i = np.unravel_index(np.argmax(used), used.shape)
            self.assertLessEqual(used[k, i], 1 + SLACK,
                                 f"{name} of {NAMES[i]} at {t[k] - t[0]:.3f} s")
        self.assertGreater(np.max(np.abs(mean_acceleration) / acceleration), 0.9,
                           "the motion uses its acceleration limits")


if __name__ == "__main__":
    rostest.rosrun("lirl15", "retimed_program_limits", RetimedProgramLimits, sys.argv)
