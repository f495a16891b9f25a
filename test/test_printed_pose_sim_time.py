"""The printed pose while a bag plays with its clock, and after it ends.

Issue 21, point 20: under ``use_sim_time`` the node starts before the first
/clock (``rosbag play --clock`` after the launch). Its printed pose then
said t = 1797610418.118 (the bag's epoch seconds, which break the fixed
columns), printed its first line twice, and when the bag ended printing
stopped without a word, where the README promises a stale line.

Against a master of its own: the node (DH mode, print_rate 5), then a
stand-in for the bag (a script here) publishing /clock from an epoch stamp
at one simulated second per wall second and the circle's joint states,
for 3 s, then nothing.
"""

import os
import re
import subprocess
import sys
import textwrap

import pytest

from ros_graph import log_text, ros_master, wait_until

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
POSE_LINE = re.compile(r"^\s*-?\d+\.\d{3} \|")
STALE = "stale: last joint state"
BAG = textwrap.dedent("""\
    import time
    import rospy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    rospy.init_node("bag", disable_signals=True)
    clock = rospy.Publisher("/clock", Clock, queue_size=10)
    states = rospy.Publisher("/joint_states", JointState, queue_size=10)
    end = time.monotonic() + 10
    while states.get_num_connections() < 1 and time.monotonic() < end:
        time.sleep(0.05)
    epoch, lead = 1797610418.0, time.monotonic() + {lead}
    while time.monotonic() < lead:   # (the bag's joint states before its first /clock)
        state = JointState(name=[f"joint_{{i}}" for i in range(1, 7)],
                           position=[0.0, 0.7, 0.2, 0, 0.6, 0])
        state.header.stamp = rospy.Time.from_sec(epoch)
        states.publish(state)
        time.sleep(0.01)
    start = time.monotonic()
    while time.monotonic() - start < 3.0:
        now = rospy.Time.from_sec(epoch + time.monotonic() - start)
        clock.publish(Clock(clock=now))
        state = JointState(name=[f"joint_{{i}}" for i in range(1, 7)],
                           position=[0.1 * (time.monotonic() - start), 0.7, 0.2, 0, 0.6, 0])
        state.header.stamp = now
        states.publish(state)
        time.sleep(0.01)
    print("bag ended", flush=True)
    time.sleep(4.0)
    """)


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    with ros_master(tmp_path_factory.mktemp("sim_time")) as graph:
        yield graph


@pytest.mark.parametrize("lead", [0.0, 1.0])
def test_printing_under_a_bag_s_clock_and_after_it_ends(ros, tmp_path, lead):
    """``lead`` s of the bag's joint states before its first /clock (as a
    loaded machine can deliver them): the node printed with the clock at 0,
    then t = 1797610418.118 once the clock came (seen in CI)."""
    env, children = ros
    for name, value in (("/use_sim_time", "true"),):
        subprocess.run(["rosparam", "set", name, value], env=env, check=True, timeout=60)
    subprocess.run(["rosparam", "set", "-t", URDF, "/robot_description"], env=env,
                   check=True, timeout=60)
    node = children.start(f"node{lead}", ["rosrun", "lirl15", "dq_transform_publisher",
                                   f"_dh_file:={DH}", "_print_rate:=5"])
    wait_until(lambda: "6 moving and" in log_text(node.log_path), "the node")
    script = tmp_path / "bag.py"
    script.write_text(BAG.format(lead=lead))
    bag = children.start(f"bag{lead}", [sys.executable, str(script)])
    wait_until(lambda: "bag ended" in log_text(bag.log_path), "the bag to end")
    ended = len(log_text(node.log_path).splitlines())
    wait_until(lambda: bag.poll() is not None, "the bag stand-in to exit", 30)
    lines = log_text(node.log_path).splitlines()
    poses = [line for line in lines if POSE_LINE.match(line)]
    assert poses, lines
    times = [float(line.split("|")[0]) for line in poses]
    # t counts from the first line, in the fixed columns; no line twice
    assert 0.0 <= times[0] < 1.0, poses[:2]
    assert all(len(line.split("|")[0]) == len(poses[0].split("|")[0]) for line in poses), poses
    playing = [float(line.split("|")[0]) for line in lines[:ended] if POSE_LINE.match(line)]
    assert len(playing) >= 8 and len(set(playing)) == len(playing), poses[:12]
    # after the bag: the lines go on, stale, the clock standing still
    after = [line for line in lines[ended:] if POSE_LINE.match(line)]
    assert len(after) >= 10, lines[ended:]   # 5 Hz for the 4 s after
    late = after[8:]
    assert late and all(STALE in line for line in late), late
    assert len({line.split("|")[0] for line in late}) == 1, late


def launched(*args, dump="--nodes"):
    result = subprocess.run(["roslaunch", dump, "lirl15", "display.launch", "rviz:=false",
                             *args], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_display_launch_replays_a_bag_on_its_clock_without_the_player():
    """The recipe for a bag (point 20: there was no use_sim_time argument,
    and the player always ran beside the bag's joint states)."""
    if subprocess.run(["rospack", "find", "lirl15"], capture_output=True).returncode:
        pytest.skip("needs the catkin workspace: run through ./run test")
    # (the collision monitor checks the bag's joint states; it publishes none)
    assert sorted(launched("use_sim_time:=true", "player:=false").split()) == [
        "/collision_monitor", "/dq_transform_publisher"]
    assert "/use_sim_time: true" in launched("use_sim_time:=true", dump="--dump-params")
    assert "use_sim_time" not in launched(dump="--dump-params")
    assert "/trajectory_player" in launched().split()
