"""``display.launch gui:=true``: the sliders come up on Debian 12 and drive /tf.

On a virtual display of its own (Xvfb picks a free display number) and a
ROS master of its own, ``roslaunch lirl15 display.launch gui:=true
rviz:=false``. The sliders start at the configuration of their ``zeros``
parameter (set beforehand), which goes through every slider's
``setValue`` with a float, the call that kills Debian's
joint_state_publisher_gui 1.15.1. Then:

* the slider node publishes joint states for the six joints, at exactly
  those values (issue 21, point 23: a slider has 10,000 steps and they
  came out up to one step off: zeros of 0 started joint_2 at -0.000155);
* the transform publisher turns them into /tf: base_link -> link_6 at the
  stamp of a slider joint state, through /tf_static and /tf, is DH frame 6
  of that joint state's values (test/oracle.py, 4x4 matrices), 1e-9;
* the slider node is still running, and nothing said TypeError.

Run as ``python test_sliders.py observe OUT.json`` this file is the ROS
node that watches (pytest's process stays out of rospy).
"""

import json
import os
import select
import subprocess
import sys
import time

import numpy as np
import pytest

if __name__ == "__main__":   # the observer: the package from the source tree, as conftest.py
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                    "src"))
from oracle import LIRL15_ROWS, chain_matrices, matrix_of_pose  # noqa: E402
from ros_graph import DEADLINE, log_text, node_pid, ros_master, wait_until  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
ZEROS = {"joint_1": 0.3, "joint_2": -0.4, "joint_3": 0.25, "joint_4": 1.0,
         "joint_5": -0.5, "joint_6": 2.0}
TOLERANCE = 1e-9
SLIDERS = "/joint_state_publisher_gui"
NODE = "/dq_transform_publisher"


def start_display(children, log_dir, size="800x600"):
    """Xvfb on the first free display number, a screen of ``size``; ``:N``."""
    read_end, write_end = os.pipe()
    try:
        children.start("xvfb", ["Xvfb", "-displayfd", str(write_end), "-nolisten", "tcp",
                                "-screen", "0", f"{size}x24"], pass_fds=(write_end,))
    finally:
        os.close(write_end)
    answer, end = b"", time.monotonic() + DEADLINE
    while not answer.endswith(b"\n") and time.monotonic() < end:
        if select.select([read_end], [], [], 0.2)[0]:
            chunk = os.read(read_end, 16)
            if not chunk:
                break
            answer += chunk
    os.close(read_end)
    assert answer.strip().isdigit(), f"Xvfb did not start: {log_text(log_dir / 'xvfb.log')}"
    return f":{answer.decode().strip()}"


@pytest.fixture(scope="module")
def sliders(tmp_path_factory):
    """What the observer saw, the launch's output and whether the sliders lived."""
    logs = tmp_path_factory.mktemp("sliders")
    with ros_master(logs, QT_QPA_PLATFORM="xcb", XDG_RUNTIME_DIR=str(logs)) as (env, children):
        env = dict(env, DISPLAY=start_display(children, logs))
        subprocess.run(["rosparam", "set", f"{SLIDERS}/zeros", json.dumps(ZEROS)], env=env,
                       check=True, capture_output=True, timeout=DEADLINE)
        launch = children.start("roslaunch", ["roslaunch", "lirl15", "display.launch",
                                              "gui:=true", "rviz:=false", "print_rate:=0"],
                                env=env)
        out = logs / "seen.json"
        observer = subprocess.run([sys.executable, os.path.abspath(__file__), "observe",
                                   str(out)], env=env, capture_output=True, text=True,
                                  timeout=2 * DEADLINE)
        alive = node_pid(env, SLIDERS) is not None and launch.poll() is None
        seen = json.loads(out.read_text()) if out.exists() else None
        yield seen, observer, log_text(launch.log_path), alive


def test_the_sliders_publish_joint_states_at_their_values(sliders):
    seen, observer, output, _ = sliders
    assert seen, observer.stdout + observer.stderr + output
    from urdf_parser_py.urdf import URDF as Robot
    robot = Robot.from_xml_file(URDF)
    for state in seen["joint_states"]:
        assert sorted(state["name"]) == sorted(ZEROS)
        for name, value in zip(state["name"], state["position"]):
            limit = robot.joint_map[name].limit
            assert limit.lower < value < limit.upper
            assert value == ZEROS[name], (name, value)


def test_the_slider_values_reach_tf_through_the_node(sliders):
    seen, observer, output, _ = sliders
    assert seen, observer.stdout + observer.stderr + output
    state = seen["matched"]
    q = dict(zip(state["name"], state["position"]))
    parent_of = {child: (parent, pose) for parent, child, pose in seen["static"] + seen["tf"]}
    link, m = "link_6", np.eye(4)
    while link != "base_link":
        link, pose = parent_of[link]
        m = matrix_of_pose(pose[:3], pose[3:]) @ m
    expected = chain_matrices(LIRL15_ROWS, [q[f"joint_{i}"] for i in range(1, 7)])[5]
    assert np.abs(m - expected).max() < TOLERANCE


def test_the_sliders_keep_running(sliders):
    _, _, output, alive = sliders
    assert alive and "TypeError" not in output, output


def observe(out):
    """The watching node: slider joint states, and the node's /tf at the
    stamp of one of them, with /tf_static; written to ``out`` as JSON."""
    import rospy
    from sensor_msgs.msg import JointState
    from tf2_msgs.msg import TFMessage

    rospy.init_node("slider_observer")
    states, tf, static = {}, {}, []

    def records(message):
        return [(t.header.frame_id, t.child_frame_id,
                 [t.transform.translation.x, t.transform.translation.y,
                  t.transform.translation.z, t.transform.rotation.x, t.transform.rotation.y,
                  t.transform.rotation.z, t.transform.rotation.w]) for t in message.transforms]

    def on_state(message):
        if message._connection_header["callerid"] == SLIDERS:
            states[message.header.stamp.to_nsec()] = {"name": list(message.name),
                                                      "position": list(message.position)}

    def on_tf(message):
        if message._connection_header["callerid"] == NODE:
            tf.setdefault(message.transforms[0].header.stamp.to_nsec(), []).extend(
                records(message))

    rospy.Subscriber("/joint_states", JointState, on_state, queue_size=100)
    rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=100)
    rospy.Subscriber("/tf_static", TFMessage, lambda m: static.extend(records(m)))
    matched = wait_until(lambda: len(states) >= 5 and static and
                         next((s for s in list(states) if len(tf.get(s, ())) == 6), None),
                         "slider joint states, and /tf at one of their stamps", DEADLINE)
    with open(out, "w") as stream:
        json.dump({"joint_states": list(states.values()), "matched": states[matched],
                   "tf": tf[matched], "static": static}, stream)


if __name__ == "__main__" and sys.argv[1:2] == ["observe"]:
    observe(sys.argv[2])


def test_without_a_display_the_sliders_say_so_and_end_the_launch(tmp_path):
    """Issue 21, point 22: ``./run demo gui:=true`` without a display: Qt
    aborted and the launch hung with nothing printed."""
    with ros_master(tmp_path) as (env, children):
        env = {k: v for k, v in env.items()
               if k not in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
        launch = children.start("nodisplay", ["roslaunch", "lirl15", "display.launch",
                                              "gui:=true", "rviz:=false", "print_rate:=0"],
                                env=env)
        wait_until(lambda: launch.poll() is not None, "the launch to end by itself")
        output = log_text(launch.log_path)
    assert "joint_state_sliders: no display (DISPLAY is not set): the sliders are a window" \
        in output, output
    assert "REQUIRED process [joint_state_publisher_gui" in output
