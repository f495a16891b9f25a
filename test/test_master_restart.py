"""The demo's graph when the master stops and comes back.

A master of its own on loopback (``roscore``, as a user starts it in a
terminal of its own), ``roslaunch lirl15 display.launch rviz:=false`` on it,
and a subscriber to /tf that is up before the fault (``rostopic hz``, as an
RViz would be). Then the master is stopped (SIGINT), and started again on
the same port two seconds later. A rostest cannot do this: rostest owns its
master.

What holds (docs/reliability.md, "Faults"): roslaunch does not notice; the
connections made before the restart keep working, so the subscriber that was
there keeps getting /tf at the full rate; the nodes keep their pids.

What ROS 1 does not do by itself, and the nodes' MasterWatchdog does:
rospy registers with the master only once, so the new master would know no
node, no topic and no parameter, and a subscriber that starts after the
restart (a new RViz) would find no /tf and no /tf_static. The watchdog
notices the new master's pid, puts back the parameters the node read and
registers its topics again; the last test checks it.
"""

import math
import os
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import yaml

from dq_fk.system.ports import free_port
from dq_fk.system.processes import Children
from oracle import matrix_of_pose
from ros_graph import wait_until
from urdf_oracle import MatrixURDF

URDF = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                    "urdf", "lirl15.urdf")     # display.launch's default model
DEADLINE = 30.0     # seconds to wait for any one thing
DOWN = 2.0          # seconds the master is away
AFTER = 4.0         # seconds watched after it is back


class Lines:
    """A process's stdout, line by line, with the time each line came."""

    def __init__(self, process):
        self.lines = []
        threading.Thread(target=self._read, args=(process.stdout,), daemon=True).start()

    def _read(self, stream):
        for line in stream:
            self.lines.append((time.monotonic(), line.strip()))

    def since(self, t):
        return [line for when, line in list(self.lines) if when >= t]


def run(env, *argv, timeout=DEADLINE):
    try:
        return subprocess.run(argv, env=env, capture_output=True, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return None


def master_pid(env):
    result = run(env, sys.executable, "-c",
                 "import rosgraph; print(rosgraph.Master('/test').getPid())", timeout=10)
    return int(result.stdout) if result and result.returncode == 0 else None


def node_pids(env):
    """{node: pid} of the demo's two nodes, from their own XML-RPC servers."""
    code = ("import rosgraph, xmlrpc.client\n"
            "m = rosgraph.Master('/test')\n"
            "for n in ('/dq_transform_publisher', '/trajectory_player'):\n"
            "    print(n, xmlrpc.client.ServerProxy(m.lookupNode(n)).getPid('/test')[2])\n")
    result = run(env, sys.executable, "-c", code, timeout=10)
    if not result or result.returncode:
        return None
    return dict(line.split() for line in result.stdout.splitlines())


@pytest.fixture(scope="module")
def restarted(tmp_path_factory):
    """Runs the whole scenario once; the tests read what was seen."""
    if shutil.which("roslaunch") is None or subprocess.run(
            ["rospack", "find", "lirl15"], capture_output=True).returncode != 0:
        pytest.skip("needs the catkin workspace: run through ./run test")
    port = free_port()
    logs = tmp_path_factory.mktemp("master_restart")
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_LOG_DIR=str(logs), PYTHONUNBUFFERED="1")
    env.pop("ROS_HOSTNAME", None)
    # Each in a session of its own, stopped with all it started, newest first.
    processes = Children(logs, env=env, grace=10.0)
    seen = {}
    try:
        def roscore(name):
            core = processes.start(name, ["roscore", "-p", str(port)])
            return core, wait_until(lambda: core.poll() is None and master_pid(env),
                                    "the master")
        core, seen["master_before"] = roscore("roscore")
        launch = processes.start("roslaunch", ["roslaunch", "lirl15", "display.launch",
                                               "rviz:=false", "print_rate:=0"])
        seen["pids_before"] = wait_until(lambda: node_pids(env), "the demo's nodes")
        hz = processes.start("rostopic_hz", ["rostopic", "hz", "/tf"], pipe=True)
        hz_lines = Lines(hz)
        wait_until(lambda: any("average rate" in line for line in hz_lines.since(0)),
                   "/tf at the old subscriber")

        processes.stop(core)                      # the master stops ...
        time.sleep(DOWN)
        core, seen["master_after"] = roscore("roscore_again")   # ... and comes back
        back = time.monotonic()
        time.sleep(AFTER)
        seen["old_subscriber"] = hz_lines.since(back + 1.0)
        seen["launch_running"] = launch.poll() is None
        seen["pids_now"] = {name: os.path.exists(f"/proc/{pid}")
                            for name, pid in seen["pids_before"].items()}
        seen["restarted_at"] = time.time()
        for topic in ("/tf", "/tf_static"):      # whole messages, as YAML
            echo = run(env, "rostopic", "echo", "-n", "1", topic, timeout=6)
            seen[topic] = echo.stdout if echo else ""
        description = run(env, "rosparam", "get", "/robot_description", timeout=10)
        seen["robot_description"] = description.stdout if description else ""
        yield seen
    finally:
        processes.close()


def test_roslaunch_and_the_nodes_carry_on(restarted):
    assert restarted["master_after"] != restarted["master_before"]
    assert restarted["launch_running"]
    assert all(restarted["pids_now"].values()), restarted["pids_now"]


def test_a_subscriber_from_before_keeps_getting_tf(restarted):
    lines = restarted["old_subscriber"]
    assert any(line.startswith("average rate") for line in lines), lines
    assert not any("no new messages" in line for line in lines), lines


def echoed(text):
    """The message ``rostopic echo -n 1`` printed: [(stamp s, parent, child, 4x4)]."""
    assert text.strip(), "no message"
    message = yaml.safe_load(text.split("\n---")[0])
    return [(t["header"]["stamp"]["secs"] + 1e-9 * t["header"]["stamp"]["nsecs"],
             t["header"]["frame_id"], t["child_frame_id"],
             matrix_of_pose([t["transform"]["translation"][k] for k in "xyz"],
                            [t["transform"]["rotation"][k] for k in "xyzw"]))
            for t in message["transforms"]]


def test_a_subscriber_from_after_gets_tf_tf_static_and_robot_description(restarted):
    """What a new RViz would get: the demo's frames, right, and its robot_description.

    The demo is display.launch's default: urdf/lirl15.urdf in DH mode. Its
    /tf message holds every revolute joint's frame, a rotation about z of the
    URDF origin (urdf_oracle.MatrixURDF at the angle the transform shows),
    stamped after the restart; /tf_static (latched, so sent again to the new
    subscriber) every fixed joint's origin; robot_description is the file.
    """
    with open(URDF) as stream:
        urdf = stream.read()
    oracle = MatrixURDF(urdf)
    moving = {j["child"]: j for j in oracle.joints if j["type"] != "fixed"}
    fixed = {j["child"]: j for j in oracle.joints if j["type"] == "fixed"}

    transforms = echoed(restarted["/tf"])
    assert sorted(child for _, _, child, _ in transforms) == sorted(moving)
    for stamp, parent, child, matrix in transforms:
        joint = moving[child]
        assert parent == joint["parent"] and list(joint["axis"]) == [0, 0, 1]
        assert stamp > restarted["restarted_at"] - 1.0, "an old /tf message"
        about_z = np.linalg.solve(joint["origin"], matrix)
        angle = math.atan2(about_z[1, 0], about_z[0, 0])
        np.testing.assert_allclose(matrix, oracle.joint_matrix(joint, angle),
                                   rtol=0, atol=1e-9, err_msg=child)

    statics = echoed(restarted["/tf_static"])
    assert sorted(child for _, _, child, _ in statics) == sorted(fixed)
    for _, parent, child, matrix in statics:
        assert parent == fixed[child]["parent"], child
        np.testing.assert_allclose(matrix, fixed[child]["origin"], rtol=0, atol=1e-9,
                                   err_msg=child)

    assert yaml.safe_load(restarted["robot_description"]) == urdf
