"""The nodes' configuration: typed parameters, file paths, and what a
configuration error does under roslaunch.

Against a master of its own on loopback:

* a parameter of the wrong type or range: exit status 2 and one line naming
  the parameter (its full name), no traceback;
* file parameters relative to the package (from any working directory, as
  under roslaunch, whose nodes run in ~/.ros), relative to the working
  directory, absolute and package://; a file not found: every place looked
  in is named;
* ``roslaunch lirl15 display.launch`` with a wrong ``dh:=``, a table that
  disagrees with the URDF, ``print_rate:=abc`` or ``mode:=foo``: one error,
  the node started once, and the launch ends by itself; a crash at run time
  (SIGKILL) is survived (a new pid, the launch goes on);
* ``mode:=urdf`` and ``mode:=dh`` from the command line, for display.launch
  and two_arms.launch: the nodes say which mode they run in, and publish.
"""

import glob
import os
import re
import subprocess
import time

import pytest

from ros_graph import DEADLINE, log_text, node_pid, ros_master, wait_until

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
WAVE = "config/trajectories/wave.yaml"


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    """(env, Children) with a master of its own."""
    with ros_master(tmp_path_factory.mktemp("node_configuration")) as graph:
        yield graph


def rosrun(env, node, *params, namespace, cwd=ROOT):
    subprocess.run(["rosparam", "set", "-t", URDF, f"/{namespace}/robot_description"],
                   env=env, check=True, capture_output=True, timeout=DEADLINE)
    return subprocess.run(["rosrun", "lirl15", node, *params, f"__ns:=/{namespace}"],
                          env=env, cwd=cwd, capture_output=True, text=True,
                          timeout=DEADLINE, stdin=subprocess.DEVNULL)


def one_error(result):
    """The one FATAL line of a node that stopped on a configuration error."""
    assert result.returncode == 2, (result.returncode, result.stderr)
    output = result.stdout + result.stderr
    assert "Traceback" not in output, output
    fatal = [line for line in output.splitlines() if "[FATAL]" in line]
    assert len(fatal) == 1, output
    return fatal[0]


@pytest.mark.parametrize("node, params, expected", [
    ("dq_transform_publisher", ["_print_rate:=abc"],
     "parameter /{ns}/dq_transform_publisher/print_rate must be a number >= 0, got 'abc'"),
    ("dq_transform_publisher", ["_print_rate:=-1"], "print_rate must be a number >= 0, got -1"),
    ("dq_transform_publisher", ["_marker_rate:=[1]"], "marker_rate must be a number >= 0"),
    ("dq_transform_publisher", ["_publish_frequency:=fast"],
     "publish_frequency must be a number, got 'fast'"),
    ("dq_transform_publisher", ["_use_tf_static:=3"], "use_tf_static must be true or false, got 3"),
    ("dq_transform_publisher", ["_ignore_timestamp:=maybe"], "ignore_timestamp must be true or"),
    ("dq_transform_publisher", ["_dh_file:=5"], "dh_file must be a string, got 5"),
    ("dq_transform_publisher", ["_mode:=foo"], "mode must be one of 'dh', 'urdf', '', got 'foo'"),
    ("dq_transform_publisher", ["_mode:=dh"], "mode is dh, but /{ns}/dq_transform_publisher/"
                                              "dh_file (the DH table) is not set"),
    ("dq_transform_publisher", ["_print_frame:=nowhere"], "print_frame: "),
    ("trajectory_player", [f"_trajectory:={WAVE}", "_rate:=0"], "rate must be a number > 0"),
    ("trajectory_player", [f"_trajectory:={WAVE}", "_loop:=sometimes"],
     "loop must be true or false, got 'sometimes'"),
    ("trajectory_player", [f"_trajectory:={WAVE}", "_subscribers:=1.5"],
     "subscribers must be an integer >= 0, got 1.5"),
    ("trajectory_player", ["_trajectory:=7"], "trajectory must be a string, got 7"),
    ("trajectory_player", [f"_trajectory:={WAVE}", "_execute:=robot"],
     "execute must be one of 'joint_states', 'action', 'topic', got 'robot'"),
    ("trajectory_player", [f"_trajectory:={WAVE}", "_execute:=action", "_approach_speed:=0"],
     "approach_speed must be a number > 0, got 0"),
    ("trajectory_controller_sim", ["_tracking_lag:=-1"],
     "tracking_lag must be a number >= 0, got -1"),
    ("trajectory_controller_sim", ["_initial_positions:=[0, 0]"],
     "initial_positions: "),
    ("trajectory_controller_sim", ["_constraints/joint_2/goal:=tight"],
     "constraints/joint_2/goal must be a number >= 0, got 'tight'"),
    ("dq_transform_publisher", ["_label_frames:=[base_link, nowhere]"],
     "label_frames: /{ns}/robot_description: no link 'nowhere'"),
    ("dq_transform_publisher", ["_label_frames:=base_link"], "label_frames must be a list"),
    # issue 21, point 16: unbounded, and one target stopped /joint_states
    ("tool_teleop", ["_seeds:=1000000000"],
     "seeds must be an integer >= 1 and <= 200, got 1000000000"),
    ("tool_teleop", ["_initial_positions:=[0, 0, 0, 0, 90, 0]"],
     "initial positions: joint_5 at 90 rad is outside its limits"),
])
def test_a_parameter_of_the_wrong_type_is_one_line_naming_it(ros, node, params, expected):
    env, _ = ros
    namespace = "wrong_" + re.sub(r"\W", "_", params[-1])
    line = one_error(rosrun(env, node, *params, namespace=namespace))
    assert expected.format(ns=namespace) in line, line


def started_with(ros, name, argv, text):
    """Start a node, wait for ``text`` in its output, stop it; its output."""
    _, children = ros
    process = children.start(name, argv)
    try:
        wait_until(lambda: text in log_text(process.log_path) or process.poll() is not None,
                   f"{text!r} from {name}")
        return log_text(process.log_path)
    finally:
        children.stop(process)


@pytest.mark.parametrize("node, param, value, said", [
    ("dq_transform_publisher", "dh_file", "config/lirl15_dh.yaml", "DH mode (config/lirl15_dh"),
    ("trajectory_player", "trajectory", WAVE, f"{WAVE}: 8 waypoints"),
    ("trajectory_player", "trajectory", f"package://lirl15/{WAVE}", "8 waypoints"),
    ("trajectory_player", "trajectory", os.path.join(ROOT, WAVE), "8 waypoints"),
    ("trajectory_player", "trajectory", "mine.yaml", "mine.yaml: 2 waypoints"),
])
def test_file_parameters_found_from_any_working_directory(ros, tmp_path, node, param, value,
                                                          said):
    env, children = ros
    # mine.yaml is only in the working directory; the others only in the package
    (tmp_path / "mine.yaml").write_text(
        "joint_names: [joint_1]\nunits: {angle: deg, length: m}\nwaypoints:\n"
        "  - {time_from_start: 0, positions: [0]}\n  - {time_from_start: 1, positions: [5]}\n")
    namespace = f"found_{node}_{abs(hash(value))}"
    subprocess.run(["rosparam", "set", "-t", URDF, f"/{namespace}/robot_description"],
                   env=env, check=True, capture_output=True, timeout=DEADLINE)
    runner = tmp_path / "run.sh"    # (Children starts in this process's working directory)
    runner.write_text(f"cd {tmp_path} && exec rosrun lirl15 {node} _{param}:={value} "
                      f"_print_rate:=0 __ns:=/{namespace}\n")
    output = started_with(ros, f"found_{abs(hash(value))}", ["sh", str(runner)], said)
    assert said in output and "[FATAL]" not in output, output


def test_a_file_not_found_names_every_place_looked_in(ros, tmp_path):
    env, _ = ros
    line = one_error(rosrun(env, "dq_transform_publisher", "_dh_file:=config/nothere.yaml",
                            namespace="not_found", cwd=tmp_path))
    assert f"looked for {tmp_path}/config/nothere.yaml and " in line, line
    assert re.search(r"and \S*/lirl15/config/nothere\.yaml;", line), line
    assert "parameter /not_found/dq_transform_publisher/dh_file" in line
    line = one_error(rosrun(env, "trajectory_player", "_trajectory:=package://no_such/x.yaml",
                            namespace="no_package"))
    assert "package 'no_such' not found" in line and "/no_package/trajectory_player/trajectory" \
        in line, line


def launch(ros, name, *args, log_dir=None):
    env, children = ros
    env = dict(env, ROS_LOG_DIR=str(log_dir)) if log_dir else env
    return children.start(name, ["roslaunch", "lirl15", *args], env=env)


@pytest.mark.parametrize("arg, expected", [
    ("dh:=/no/such/table.yaml", "/no/such/table.yaml: cannot read"),
    ("dh:={shifted}", "disagree at frame link_3"),
    ("print_rate:=abc", "print_rate must be a number >= 0, got 'abc'"),
    ("mode:=foo", "mode must be one of"),
    # issue 21, point 21: the player printed FATAL and the launch went on
    ("trajectory:=/no/such/trajectory.yaml", "/no/such/trajectory.yaml: cannot read"),
])
def test_a_configuration_error_ends_the_launch_with_one_message(ros, tmp_path, arg, expected):
    shifted = tmp_path / "shifted.yaml"
    shifted.write_text(log_text(DH).replace("a: 0.110", "a: 0.120"))
    _, children = ros
    process = launch(ros, f"config_{abs(hash(arg))}", "display.launch", "rviz:=false",
                     arg.format(shifted=shifted))
    try:
        wait_until(lambda: process.poll() is not None, "the launch to end by itself")
    finally:
        children.stop(process)
    output = log_text(process.log_path)
    fatal = [line for line in output.splitlines() if "[FATAL]" in line]
    assert len(fatal) == 1 and expected in fatal[0], output
    assert "Traceback" not in output and "starting it again" not in output
    assert "restarting process" not in output
    node = "trajectory_player" if arg.startswith("trajectory") else "dq_transform_publisher"
    assert output.count(f"REQUIRED process [{node}") == 1


def test_a_crash_at_run_time_is_survived(ros):
    env, children = ros
    process = launch(ros, "crash", "display.launch", "rviz:=false", "print_rate:=0")
    try:
        before = wait_until(lambda: node_pid(env, "/dq_transform_publisher"), "the node")
        os.kill(before, 9)
        after = wait_until(lambda: (node_pid(env, "/dq_transform_publisher") or before)
                           != before and node_pid(env, "/dq_transform_publisher"),
                           "the node started again")
        assert after != before and process.poll() is None
        echo = subprocess.run(["rostopic", "echo", "-n", "1", "/tf/transforms[0]/child_frame_id"],
                              env=env, capture_output=True, text=True, timeout=DEADLINE)
        assert "link" in echo.stdout
    finally:
        children.stop(process)
    assert "dq_transform_publisher: died (SIGKILL); starting it again" in \
        log_text(process.log_path)


def test_the_player_is_required_but_a_trajectory_played_once_or_a_crash_does_not_end_it(
        ros, tmp_path):
    """Issue 21, point 21: the player is required now (a wrong path ends
    the launch), so played once it stays, and a crash starts it again."""
    env, children = ros
    short = tmp_path / "short.yaml"
    short.write_text("joint_names: [joint_1]\nunits: {angle: deg, length: m}\nwaypoints:\n"
                     "  - {time_from_start: 0, positions: [0]}\n"
                     "  - {time_from_start: 0.5, positions: [5]}\n")
    process = launch(ros, "once", "display.launch", "rviz:=false", "print_rate:=0",
                     "loop:=false", f"trajectory:={short}")
    try:
        wait_until(lambda: "trajectory done" in log_text(process.log_path), "the end")
        before = wait_until(lambda: node_pid(env, "/trajectory_player"), "the player")
        time.sleep(2.0)
        assert process.poll() is None, log_text(process.log_path)
        os.kill(before, 9)
        wait_until(lambda: (node_pid(env, "/trajectory_player") or before) != before,
                   "the player started again")
        assert process.poll() is None
    finally:
        children.stop(process)
    output = log_text(process.log_path)
    assert "trajectory_player: died (SIGKILL); starting it again" in output
    assert "REQUIRED process" not in output


@pytest.mark.parametrize("launch_file, mode, nodes", [
    ("display.launch", "urdf", ["dq_transform_publisher"]),
    ("display.launch", "dh", ["dq_transform_publisher"]),
    ("two_arms.launch", "urdf", ["left-dq_transform_publisher", "right-dq_transform_publisher"]),
    ("two_arms.launch", "dh", ["left-dq_transform_publisher", "right-dq_transform_publisher"]),
])
def test_the_mode_is_chosen_from_the_command_line(ros, tmp_path, launch_file, mode, nodes):
    env, children = ros
    said = {"urdf": "URDF mode", "dh": "DH mode ("}[mode]
    other = {"urdf": "DH mode", "dh": "URDF mode"}[mode]
    process = launch(ros, f"{launch_file}_{mode}", launch_file, "rviz:=false",
                     f"mode:={mode}", log_dir=tmp_path)

    def node_logs():   # rospy's log of each node (not "latest", a link): its start-up line
        paths = [p for p in glob.glob(str(tmp_path / "*" / "*.log"))
                 if os.path.basename(os.path.dirname(p)) != "latest"]
        texts = {n: [log_text(p) for p in paths
                     if re.fullmatch(rf"{n}-\d+\.log", os.path.basename(p))] for n in nodes}
        return {n: found[0] for n, found in texts.items() if found and said in found[0]}
    try:
        logs = wait_until(lambda: len(node_logs()) == len(nodes) and node_logs(),
                          f"{nodes} in {said}")
        topic = "/tf/transforms[0]/child_frame_id"
        echo = subprocess.run(["rostopic", "echo", "-n", "1", topic], env=env,
                              capture_output=True, text=True, timeout=DEADLINE)
        assert "link" in echo.stdout
    finally:
        children.stop(process)
    for name, text in logs.items():
        assert other not in text, name


@pytest.mark.parametrize("given, kind, expected", [
    ("1e3", float, 1000.0), ("1.0e3", float, 1000.0), ("2.5E-1", float, 0.25),
    ("1e1", int, 10), (30, float, 30.0),
])
def test_a_number_with_an_exponent_is_a_number(monkeypatch, given, kind, expected):
    """Issue 21, point 14: ``_rate:=1e3`` comes from ROS as the string '1e3'
    (YAML 1.1), and was refused: "must be a number > 0, got '1e3'"."""
    import rospy
    from dq_fk.ros.parameters import read_parameter
    monkeypatch.setattr(rospy, "get_param", lambda name, default: given)
    monkeypatch.setattr(rospy, "resolve_name", lambda name: "/node/rate")
    value = read_parameter("~rate", 30.0, kind, above=0)
    assert value == expected and type(value) is kind


@pytest.mark.parametrize("given, message", [
    ("1e400", "parameter /node/rate must be a number > 0, got '1e400'"),
    ("-1e3", "parameter /node/rate must be a number > 0, got -1000.0"),
    ("1e3x", "parameter /node/rate must be a number > 0, got '1e3x'"),
])
def test_a_bad_number_with_an_exponent_is_still_refused(monkeypatch, given, message):
    import rospy
    from dq_fk import InputError
    from dq_fk.ros.parameters import read_parameter
    monkeypatch.setattr(rospy, "get_param", lambda name, default: given)
    monkeypatch.setattr(rospy, "resolve_name", lambda name: "/node/rate")
    with pytest.raises(InputError) as caught:
        read_parameter("~rate", 30.0, float, above=0)
    assert str(caught.value) == message


def test_the_player_takes_a_rate_of_1e3(ros):
    env, _ = ros
    subprocess.run(["rosparam", "set", "-t", URDF, "/rate_1e3/robot_description"],
                   env=env, check=True, capture_output=True, timeout=DEADLINE)
    output = started_with(ros, "rate_1e3", ["rosrun", "lirl15", "trajectory_player",
                                            f"_trajectory:={WAVE}", "_rate:=1e3",
                                            "__ns:=/rate_1e3"], "waypoints")
    assert "1000 Hz" in output and "[FATAL]" not in output, output
