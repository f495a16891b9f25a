#!/usr/bin/env python3
"""rostest: a program from the player through the FollowJointTrajectory
action to the simulated controller, its joint_states, the transform
publisher's /tf.

1. pick_and_place_program.yaml: the player reports SUCCESSFUL and exits 0;
   for every joint state the controller published, tool0 in base_link as
   tf2 composes it from /tf lies where the program puts it
   (test/pick_and_place_oracle.py) within 1e-8 m, pointing down within
   1e-8 rad, counting time from where the controller's feedback says the
   goal started; dq-fk plot of the bag recorded meanwhile finds the tool
   that close to its path.
2. The same program, replaced 2 s in by the same program from another
   player, which the first reports (preempted, exit 1); the new goal
   cancelled 3 s in (SIGINT to its player): the player reports the cancel
   and exits 1; every joint state stamped a controller period after the
   cancel's result holds the same positions at rest.
3. Bad goals sent here: wrong joint names, times that go back, NaN, a
   position past a limit: each refused with its error code; then a good
   goal succeeds, and the arm ends where it says.
4. _execute:=topic: the trajectory on joint_path_command moves the arm to
   its last waypoint, and the player exits 0 without sending a stop.
"""

import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
from oracle import matrix_of_transform  # noqa: E402
from pick_and_place_oracle import DOWN, DURATION, program_tool  # noqa: E402
from ros_test_tools import PublishedStamps, wait_for  # noqa: E402

from dq_fk.ros.follow_joint_trajectory import goal_message, joint_trajectory, types  # noqa: E402

ACTION = "/arm_controller/follow_joint_trajectory"
NAMES = [f"joint_{i}" for i in range(1, 7)]
TOLERANCE = 1e-8          # m and rad, the tool against the program
PERIOD = 0.01             # s, the controller's (rate 100)
MOVING_FRAMES = 6
DEADLINE = 60.0


def player(*parameters):
    return subprocess.Popen(
        ["rosrun", "lirl15", "trajectory_player", *parameters,
         f"_action_ns:={ACTION}"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL, text=True)


class ProgramThroughController(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        rospy.init_node("program_through_controller")
        cls.lock = threading.Lock()
        cls.states, cls.feedback, cls.results = [], [], []
        cls.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(120))
        tf2_ros.TransformListener(cls.buffer)
        cls.published = PublishedStamps(queue_size=5000)
        kinds = types()
        rospy.Subscriber("/joint_states", JointState, cls._keep(cls.states), queue_size=5000)
        rospy.Subscriber(ACTION + "/feedback", kinds.action_feedback, cls._keep(cls.feedback),
                         queue_size=100)
        rospy.Subscriber(ACTION + "/result", kinds.action_result, cls._keep(cls.results),
                         queue_size=100)
        wait_for(lambda: cls.states, "the controller's joint states", DEADLINE)
        cls.folder = tempfile.mkdtemp(prefix="program_through_controller-")

    @classmethod
    def _keep(cls, into):
        def keep(message):
            with cls.lock:
                into.append(message)
        return keep

    def run_player(self, process, timeout=DEADLINE):
        output, _ = process.communicate(timeout=timeout)
        rospy.loginfo(f"program_through_controller: the player said:\n{output}")
        return process.returncode, output

    def started(self, since, other_than=None):
        """The start of the first goal (but ``other_than``) with feedback
        after ``since`` (a rospy.Time), as its feedback says, and its goal id."""
        with self.lock:
            first = next(f for f in self.feedback if f.header.stamp > since
                         and f.status.goal_id.id != other_than)
        return (first.feedback.header.stamp - first.feedback.actual.time_from_start,
                first.status.goal_id.id)

    def test_1_the_program_runs_on_its_path_and_succeeds(self):
        bag = os.path.join(self.folder, "run.bag")
        recorder = subprocess.Popen(
            ["rosbag", "record", "-O", bag, "/joint_states", ACTION + "/goal",
             ACTION + "/feedback", "__name:=recorder"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        master = rospy.get_master()
        wait_for(lambda: any(topic == ACTION + "/goal" and "/recorder" in nodes
                             for topic, nodes in master.getSystemState()[2][1]),
                 "the recorder to subscribe", DEADLINE, step=0.1)
        since = rospy.Time.now()
        status, output = self.run_player(player(
            "__name:=player", "_execute:=action",
            "_trajectory:=config/trajectories/pick_and_place_program.yaml",
            "_path_tolerance:=0.01", "_goal_tolerance:=0.001"))
        self.assertEqual(status, 0, output)
        self.assertIn("trajectory_player: SUCCESSFUL: pick_and_place_program.yaml", output)
        os.killpg(recorder.pid, signal.SIGINT)
        recorder.wait(DEADLINE)
        start, _ = self.started(since)
        rospy.sleep(0.5)                        # the last transforms
        with self.lock:
            stamps = [s.header.stamp for s in self.states if s.header.stamp >= start]
        compared = 0
        for stamp in stamps:
            t = (stamp - start).to_sec()
            want = program_tool(t)
            if want is None or t > DURATION + 0.5 or not self.published.whole(stamp,
                                                                              MOVING_FRAMES):
                continue
            m = matrix_of_transform(self.buffer.lookup_transform("base_link", "tool0",
                                                                 stamp).transform)
            self.assertLessEqual(np.linalg.norm(m[:3, 3] - want), TOLERANCE, t)
            chord = np.linalg.norm(m[:3, :3] - DOWN) / (2 * math.sqrt(2))
            self.assertLessEqual(2 * math.asin(min(1.0, chord)), TOLERANCE, t)
            compared += 1
        self.assertGreater(compared, 900, "joint states compared (of about 1050)")
        plotted = subprocess.run(
            ["dq-fk", "plot", "--dh", "config/lirl15_dh.yaml",
             "--bag", bag, "-o", os.path.join(self.folder, "run.png")],
            capture_output=True, text=True, timeout=DEADLINE,
            cwd=os.path.dirname(os.path.dirname(HERE)))
        self.assertEqual(plotted.returncode, 0, plotted.stderr)
        rospy.loginfo(f"program_through_controller: {plotted.stdout.strip()}")
        off_path = float(plotted.stdout.split("off its path by at most ")[1].split()[0])
        self.assertLessEqual(off_path, 1000 * TOLERANCE, plotted.stdout)   # mm

    def test_2_a_new_program_replaces_the_goal_and_a_cancel_stops_the_arm(self):
        since = rospy.Time.now()
        program = "_trajectory:=config/trajectories/pick_and_place_program.yaml"
        first = player("__name:=player", "_execute:=action", program)
        wait_for(lambda: any(f.header.stamp > since and
                             f.feedback.actual.time_from_start.to_sec() > 2.0
                             for f in list(self.feedback)), "2 s of the program", DEADLINE)
        _, first_goal = self.started(since)
        replaced = rospy.Time.now()
        second = player("__name:=other_player", "_execute:=action", program)
        status, output = self.run_player(first)
        self.assertEqual(status, 1, output)
        self.assertIn("trajectory_player: preempted: a new goal replaced it", output)
        wait_for(lambda: any(f.header.stamp > replaced and f.status.goal_id.id != first_goal
                             and f.feedback.actual.time_from_start.to_sec() > 3.0
                             for f in list(self.feedback)), "3 s of the new goal", DEADLINE)
        second.send_signal(signal.SIGINT)
        status, output = self.run_player(second)
        self.assertEqual(status, 1, output)
        self.assertIn("trajectory_player: cancelled: the controller stopped the arm", output)
        _, goal_id = self.started(replaced, other_than=first_goal)
        with self.lock:
            outcomes = {r.status.goal_id.id: r for r in self.results}
        self.assertEqual(outcomes[first_goal].status.status, GoalStatus.PREEMPTED)
        result = outcomes[goal_id]
        self.assertEqual(result.status.status, GoalStatus.PREEMPTED)
        stopped = result.header.stamp
        rospy.sleep(0.5)
        with self.lock:
            after = [s for s in self.states if s.header.stamp > stopped + rospy.Duration(PERIOD)]
            before = [s for s in self.states if replaced < s.header.stamp < stopped]
        self.assertGreater(len(after), 20)
        self.assertTrue(any(any(s.velocity) for s in before[-10:]), "moving before the cancel")
        for state in after:
            self.assertEqual(list(state.position), list(after[0].position))
            self.assertFalse(any(state.velocity))
        # where it was when cancelled: within two periods' motion of the last
        # state before it (not at the goal's end, nor back at its start; the
        # approach to the start takes as long as the first program ran, so
        # where the arm is at 3 s of the goal is not a fixed place)
        last = before[-1]
        reach = 2 * PERIOD * np.max(np.abs(last.velocity)) + 1e-9
        self.assertLessEqual(np.max(np.abs(np.array(after[0].position) -
                                           np.array(last.position))), reach)

    def test_3_bad_goals_are_refused_with_their_codes_and_a_good_one_runs(self):
        client = actionlib.SimpleActionClient(ACTION, types().action)
        self.assertTrue(client.wait_for_server(rospy.Duration(DEADLINE)))
        with self.lock:
            here = list(self.states[-1].position)
        target = [here[0] + 0.2] + here[1:]
        result_type = types().result
        bad = [
            ("wrong joint names", NAMES[:5] + ["wrist"], [0.5], [here],
             result_type.INVALID_JOINTS),
            ("too few joints", NAMES[:5], [0.5], [here[:5]], result_type.INVALID_JOINTS),
            ("times that go back", NAMES, [1.0, 0.5], [here, target], result_type.INVALID_GOAL),
            ("NaN", NAMES, [0.5], [[math.nan] + here[1:]], result_type.INVALID_GOAL),
            ("past a limit", NAMES, [0.5], [[here[0], here[1], 3.0] + here[3:]],
             result_type.INVALID_GOAL),
        ]
        for what, names, times, positions, code in bad:
            client.send_goal(goal_message(joint_trajectory(names, times, positions)))
            self.assertTrue(client.wait_for_result(rospy.Duration(10)), what)
            self.assertEqual(client.get_state(), GoalStatus.REJECTED, what)
            self.assertEqual(client.get_result().error_code, code, what)
            self.assertTrue(client.get_result().error_string, what)
        client.send_goal(goal_message(joint_trajectory(NAMES, [1.0], [target]),
                                      goal_tolerance={name: 1e-9 for name in NAMES}))
        self.assertTrue(client.wait_for_result(rospy.Duration(10)))
        self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED)
        self.assertEqual(client.get_result().error_code, result_type.SUCCESSFUL)
        rospy.sleep(0.2)
        with self.lock:
            np.testing.assert_allclose(self.states[-1].position, target, rtol=0, atol=1e-12)

    def test_4_the_topic_interface_moves_the_arm_too(self):
        path = os.path.join(self.folder, "short.yaml")
        with open(path, "w", encoding="utf-8") as stream:
            stream.write("joint_names: [joint_1, joint_5]\nunits: {angle: deg, length: m}\n"
                         "waypoints:\n  - {time_from_start: 0.0, positions: [0, 90]}\n"
                         "  - {time_from_start: 1.0, positions: [-20, 60]}\n")
        sent = []
        rospy.Subscriber("/joint_path_command", JointTrajectory, sent.append)
        status, output = self.run_player(player("__name:=topic_player", "_execute:=topic",
                                                f"_trajectory:={path}"))
        self.assertEqual(status, 0, output)
        self.assertIn("on /joint_path_command", output)
        rospy.sleep(0.3)
        # one trajectory, and no empty one (a stop) when the player ended
        self.assertEqual([len(t.points) for t in sent], [2])
        with self.lock:
            np.testing.assert_allclose(self.states[-1].position,
                                       [math.radians(-20), 0, 0, 0, math.radians(60), 0],
                                       rtol=0, atol=1e-12)


if __name__ == "__main__":
    rostest.rosrun("lirl15", "program_through_controller", ProgramThroughController, sys.argv)
