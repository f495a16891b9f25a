"""dq-fk plot --bag: the trajectory a controller was sent against the joint
states it reported, from a bag written here with rosbag (no master): a
goal from rest to rest, and joint states that follow the quintic law
written out here with a known bump added to one joint. The errors the
command prints are checked against that bump, and the tool's deviations
against the matrix oracle's forward kinematics and a brute-force search
of the planned path."""

import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from dq_fk.ros.follow_joint_trajectory import declared_types, goal_message, joint_trajectory
from oracle import LIRL15_ROWS, chain_matrices

rosbag = pytest.importorskip("rosbag")
rospy = pytest.importorskip("rospy")
from sensor_msgs.msg import JointState  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAMES = [f"joint_{i}" for i in range(1, 7)]
START = np.array([0.0, 0.0, 0.0, 0.0, math.pi / 2, 0.0])
END = np.array([0.6, 0.3, -0.4, 0.2, 1.0, -0.5])
DURATION = 2.0
BUMP = 0.01          # rad on joint_3, sin^2 over [0.5, 1.5] s: largest at 1.0 s
T0 = rospy.Time(1000, 0)
RATE = 100


def planned(t):
    u = np.clip(t / DURATION, 0.0, 1.0)[:, None]
    return START + (END - START) * u ** 3 * (10 - 15 * u + 6 * u * u)


def bump(t):
    inside = (t >= 0.5) & (t <= 1.5)
    return np.where(inside, BUMP * np.sin(math.pi * (t - 0.5)) ** 2, 0.0)


def tool(q):
    return np.array([chain_matrices(LIRL15_ROWS, row)[-1][:3, 3] for row in q])


def write_bag(path, feedback=True, goals=((0.03, None),), states=True):
    """``goals``: (recorded at, stamp) s from T0 each, stamp None for zero
    ("start on arrival"); the feedback names the first goal."""
    kinds = declared_types()
    with rosbag.Bag(str(path), "w") as bag:
        for g, (recorded, stamp) in enumerate(goals):
            trajectory = joint_trajectory(
                NAMES, [0.0, DURATION], [START, END], np.zeros((2, 6)), np.zeros((2, 6)),
                stamp=None if stamp is None else T0 + rospy.Duration.from_sec(stamp))
            message = kinds.action_goal()
            message.goal_id.id = f"goal-{g}"
            message.goal = goal_message(trajectory)
            bag.write("/arm_controller/follow_joint_trajectory/goal", message,
                      T0 + rospy.Duration.from_sec(recorded))
        for k in range(-3, int(2.5 * RATE)):     # at rest before the start too
            t = k / RATE
            stamp_k = T0 + rospy.Duration.from_sec(t)
            if feedback and k == 50:
                message = kinds.action_feedback()
                message.status.goal_id.id = "goal-0"
                message.feedback.header.stamp = stamp_k
                message.feedback.actual.time_from_start = rospy.Duration.from_sec(t)
                bag.write("/arm_controller/follow_joint_trajectory/feedback", message, stamp_k)
            if states:
                q = planned(np.array([max(t, 0.0)]))[0]
                q[2] += bump(np.array([t]))[0]
                state = JointState(name=NAMES[::-1], position=q[::-1].tolist())
                state.header.stamp = stamp_k
                bag.write("/joint_states", state, stamp_k)


def plot(bag, output, *extra):
    return subprocess.run([sys.executable, "-m", "dq_fk", "plot", "--dh",
                           os.path.join(ROOT, "config", "lirl15_dh.yaml"), "--bag", str(bag),
                           "-o", str(output), *extra],
                          capture_output=True, text=True, timeout=300, cwd=ROOT,
                          env=dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src")))


def numbers(line):
    return [float(x) for x in re.findall(r"[-+]?\d+\.\d+", line)]


def test_the_errors_printed_are_the_bump_and_the_tools_distance_from_its_path(tmp_path):
    bag = tmp_path / "run.bag"
    write_bag(bag)
    result = plot(bag, tmp_path / "run.png")
    assert result.returncode == 0, result.stderr
    line = result.stdout.strip()
    assert line.startswith(f"wrote {tmp_path / 'run.png'}: trajectory 1 of 1, 2 points over "
                           f"2 s, 250 joint states; largest joint error +0.010000 rad "
                           f"(joint_3, at 1.000 s); tool off its path by at most "), line
    off_path, lag = numbers(line.split("tool off its path")[1])
    t = np.arange(0, 250) / RATE
    executed = planned(t)
    executed[:, 2] += bump(t)
    at = tool(executed)
    path = tool(planned(np.linspace(0, DURATION, 20001)))
    nearest = np.min(np.linalg.norm(at[:, None, :] - path[None, :, :], axis=2), axis=1)
    assert off_path == pytest.approx(1000 * nearest.max(), abs=2e-6)       # mm
    assert lag == pytest.approx(1000 * np.linalg.norm(at - tool(planned(t)), axis=1).max(),
                                abs=2e-6)
    assert 0 < off_path < lag
    assert (tmp_path / "run.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_without_feedback_the_start_is_when_the_bag_recorded_the_goal(tmp_path):
    bag = tmp_path / "late.bag"
    write_bag(bag, feedback=False)
    result = plot(bag, tmp_path / "late.png")
    assert result.returncode == 0, result.stderr
    # the plan starts 30 ms after the arm did, from where the arm was then
    t = np.arange(3, 250) / RATE
    executed = planned(t)
    executed[:, 2] += bump(t)
    there = planned(np.array([0.03]))[0]
    u = np.clip((t - 0.03) / DURATION, 0, 1)[:, None]
    error = executed - (there + (END - there) * u ** 3 * (10 - 15 * u + 6 * u * u))
    k, joint = np.unravel_index(np.argmax(np.abs(error)), error.shape)
    assert (f"largest joint error {error[k, joint]:+.6f} rad ({NAMES[joint]}, "
            f"at {t[k] - 0.03:.3f} s)") in result.stdout, result.stdout


def test_a_stamped_trajectory_starts_at_its_stamp_and_the_goal_is_chosen(tmp_path):
    bag = tmp_path / "stamped.bag"
    write_bag(bag, feedback=False, goals=((0.03, 0.0), (0.5, 2.2)))
    result = plot(bag, tmp_path / "one.png")
    assert result.returncode == 0, result.stderr
    assert ("trajectory 1 of 2, 2 points over 2 s, 220 joint states; largest joint error "
            "+0.010000 rad (joint_3, at 1.000 s)") in result.stdout
    second = plot(bag, tmp_path / "two.png", "--goal", "2")
    assert second.returncode == 0, second.stderr
    assert "trajectory 2 of 2, 2 points over 2 s, 30 joint states" in second.stdout


@pytest.mark.parametrize("setup, extra, message", [
    (dict(goals=()), (), "no trajectory sent in it"),
    (dict(states=False), (), "no sensor_msgs/JointState of the joints"),
    (dict(), ("--goal", "3"), "--goal 3: the bag holds 1 trajectories"),
])
def test_a_bag_without_what_is_needed_is_one_line_and_exit_2(tmp_path, setup, extra, message):
    bag = tmp_path / "bad.bag"
    write_bag(bag, **setup)
    result = plot(bag, tmp_path / "bad.png", *extra)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and message in result.stderr, result.stderr
    assert not (tmp_path / "bad.png").exists()


def test_a_missing_bag_is_named(tmp_path):
    result = plot(tmp_path / "none.bag", tmp_path / "none.png")
    assert result.returncode == 2 and "none.bag: cannot read: no such file" in result.stderr
