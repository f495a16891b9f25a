"""The nodes refuse bad start-up input: a clear message and a non-zero exit.

Runs the installed nodes (rosrun) against a master of its own on loopback.
"""

import os
import shutil
import socket
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
DEADLINE = 60


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def master():
    if shutil.which("rosrun") is None or subprocess.run(
            ["rospack", "find", "lirl15"], capture_output=True).returncode != 0:
        pytest.skip("needs the catkin workspace: run through ./run test")
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1")
    core = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + DEADLINE
    while subprocess.run(["rosparam", "list"], env=env, capture_output=True).returncode:
        assert time.monotonic() < deadline, "the master did not start"
        time.sleep(0.2)
    yield env
    core.terminate()
    core.wait(timeout=DEADLINE)


def run(env, *command, namespace):
    return subprocess.run(["rosrun", "lirl15", *command, f"__ns:=/{namespace}"], env=env,
                          capture_output=True, text=True, timeout=DEADLINE,
                          stdin=subprocess.DEVNULL)


def set_description(env, namespace, path=URDF):
    subprocess.run(["rosparam", "set", "-t", path, f"/{namespace}/robot_description"],
                   env=env, check=True, capture_output=True, timeout=DEADLINE)


def test_node_without_robot_description(master):
    result = run(master, "dq_transform_publisher", namespace="no_description")
    assert result.returncode != 0
    assert "robot_description is not set" in result.stderr


@pytest.mark.parametrize("dh_file, expected", [
    ("/no/such/table.yaml", "/no/such/table.yaml: cannot read"),
    (os.path.join(ROOT, "config", "ur5_dh.yaml"),
     "the DH table's joints shoulder_pan_joint"),
])
def test_node_with_a_bad_dh_file(master, dh_file, expected):
    namespace = f"bad_dh_{abs(hash(dh_file))}"
    set_description(master, namespace)
    result = run(master, "dq_transform_publisher", f"_dh_file:={dh_file}", namespace=namespace)
    assert result.returncode != 0
    assert expected in result.stderr


def test_node_refuses_a_dh_table_that_disagrees_naming_the_frame(master, tmp_path):
    table = tmp_path / "shifted.yaml"
    table.write_text(open(DH).read().replace("a: 0.110", "a: 0.120"))
    set_description(master, "disagrees")
    result = run(master, "dq_transform_publisher", f"_dh_file:={table}", namespace="disagrees")
    assert result.returncode != 0
    assert "disagree at frame link_3" in result.stderr


def test_node_refuses_an_invalid_urdf(master, tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/><link name='b'/></robot>")
    set_description(master, "broken", str(broken))
    result = run(master, "dq_transform_publisher", namespace="broken")
    assert result.returncode != 0
    assert "more than one root link: a, b" in result.stderr


@pytest.mark.parametrize("body, expected", [
    ("joint_names: [joint_1, wrist]\nunits: {angle: deg, length: m}\n"
     "waypoints:\n  - {time_from_start: 0, positions: [0, 0]}\n", "wrist"),
    ("joint_names: [joint_1]\nunits: {angle: deg, length: m}\nwaypoints:\n"
     "  - {time_from_start: 1, positions: [0]}\n  - {time_from_start: 1, positions: [5]}\n",
     "waypoints[1]"),
    ("joint_names: [joint_1]\nunits: {angle: deg, length: m}\nwaypoints:\n"
     "  - {time_from_start: 0, positions: [400]}\n", "joint_1"),
])
def test_player_refuses_a_bad_trajectory_and_publishes_nothing(master, tmp_path, body, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(body)
    namespace = f"player_{abs(hash(body))}"
    set_description(master, namespace)
    result = run(master, "trajectory_player", f"_trajectory:={path}", namespace=namespace)
    assert result.returncode != 0
    assert str(path) in result.stderr and expected in result.stderr
    topics = subprocess.run(["rostopic", "list"], env=master, capture_output=True,
                            text=True, timeout=DEADLINE).stdout.split()
    assert f"/{namespace}/joint_states" not in topics


def test_player_without_a_trajectory(master):
    set_description(master, "no_trajectory")
    result = run(master, "trajectory_player", namespace="no_trajectory")
    assert result.returncode != 0
    assert "~trajectory" in result.stderr
