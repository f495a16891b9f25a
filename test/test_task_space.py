"""Programs of joint and task-space moves, judged by the matrix oracle.

The example programs in config/trajectories/ are loaded (inverse kinematics
at load time) and played back as the player does (``sample``,
``sample_joints``); every tool pose is computed again by test/oracle.py's
4x4 matrices from the played joint values, and the paths are the ones the
files state, written again here.
"""

import math
import os
import textwrap

import numpy as np
import pytest

from dq_fk import DHChain, InputError, JointTrajectory, KinematicTree
from oracle import LIRL15_ROWS, chain_matrices, rot_x, rot_y, rot_z

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")
LINE_TOLERANCE = 1e-9        # m and rad: the bound
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
HEADER = ("joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]\n"
          "units: {angle: deg, length: m}\n")
HOME = "- move_joint: {positions: [0, 0, 0, 0, 90, 0]}\n"


@pytest.fixture(scope="module")
def chain():
    return DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))


def oracle_tool(q):
    return chain_matrices(LIRL15_ROWS, q)[-1]


def rotation_distance(a, b):
    return 2 * math.asin(min(1.0, np.linalg.norm(a - b) / (2 * math.sqrt(2))))


def quintic(u):
    return u ** 3 * (10 - 15 * u + 6 * u ** 2)


def load(chain, name):
    return JointTrajectory.from_file(os.path.join(TRAJECTORIES, name), chain.joints,
                                     model=chain)


# pick_and_place_program.yaml's lines: (start, end) of the tool point (m), as
# the file states them; the first starts at home, where the oracle puts it.
PICK_AND_PLACE_LINES = {
    "segments[2] (move_linear)": ((0.9, -0.3, 0.35), (0.9, -0.3, 0.10)),
    "segments[5] (move_linear)": ((0.9, -0.3, 0.10), (0.9, -0.3, 0.35)),
    "segments[6] (move_linear)": ((0.9, -0.3, 0.35), (0.3, 0.8, 0.35)),
    "segments[7] (move_linear)": ((0.3, 0.8, 0.35), (0.3, 0.8, 0.10)),
    "segments[10] (move_linear)": ((0.3, 0.8, 0.10), (0.3, 0.8, 0.35)),
}


def test_the_pick_and_place_program_keeps_the_tool_on_its_lines(chain):
    trajectory = load(chain, "pick_and_place_program.yaml")
    assert [label for label, _, _ in trajectory.segments] == [
        f"segments[{k}] ({kind})" for k, kind in
        [(1, "move_linear"), (2, "move_linear"), (3, "wait"), (5, "move_linear"),
         (6, "move_linear"), (7, "move_linear"), (8, "wait"), (10, "move_linear"),
         (11, "move_joint")]]
    # the part is carried from the end of the grip to the end of the release
    assert [a[1:] for a in trajectory.attachments] == [
        ("attach", "part", "tool0", "segments[4] (attach)"),
        ("detach", "part", "tool0", "segments[9] (detach)")]
    assert [a[0] for a in trajectory.attachments] == pytest.approx([4.0, 9.0], abs=1e-12)
    home = oracle_tool(np.radians([0, 0, 0, 0, 90, 0]))[:3, 3]
    lines = dict(PICK_AND_PLACE_LINES)
    lines["segments[1] (move_linear)"] = (tuple(home), (0.9, -0.3, 0.35))
    rng = np.random.default_rng(12)
    checked = 0
    for label, start, end in trajectory.segments:
        if label not in lines:
            continue
        p0, p1 = (np.array(p) for p in lines[label])
        # the times the player samples (100 Hz from 0) and random ones
        times = np.concatenate([np.arange(math.ceil(start * 100), end * 100) / 100,
                                rng.uniform(start, end, 2000)])
        positions, _ = trajectory.sample_joints(chain.joints, times)
        for t, q in zip(times, positions):
            m = oracle_tool(q)
            along = p0 + quintic((t - start) / (end - start)) * (p1 - p0)
            assert np.linalg.norm(m[:3, 3] - along) <= LINE_TOLERANCE, (label, t)
            assert rotation_distance(m[:3, :3], TOOL_DOWN) <= LINE_TOLERANCE, (label, t)
            checked += 1
    assert checked > 6000
    # at the ends of the segments it stands still, and it ends at home
    _, velocities = trajectory.sample([s for _, s, _ in trajectory.segments])
    assert np.abs(velocities).max() < 1e-9
    np.testing.assert_allclose(trajectory.sample(trajectory.duration)[0],
                               np.radians([0, 0, 0, 0, 90, 0]), atol=1e-12)
    assert math.isclose(trajectory.duration, 12.5, abs_tol=1e-9)


def test_the_circle_program_draws_circle_yaml_s_circle_at_constant_speed(chain):
    trajectory = load(chain, "circle_program.yaml")
    times = np.concatenate([np.arange(0, 800) / 100,
                            np.random.default_rng(3).uniform(0, 8, 3000)])
    positions, velocities = trajectory.sample(times)
    for t, q, qdot in zip(times, positions, velocities):
        m = oracle_tool(q)
        angle = 2 * math.pi * t / 8.0
        on_circle = np.array([0.85 + 0.2 * math.cos(angle), 0.2 * math.sin(angle), 0.35])
        assert np.linalg.norm(m[:3, 3] - on_circle) <= LINE_TOLERANCE, t
        assert rotation_distance(m[:3, :3], TOOL_DOWN) <= LINE_TOLERANCE, t
    # the joint velocities move the tool at the circle's speed, by the oracle
    h = 1e-6
    for t in (0.5, 3.99, 4.01, 6.3):
        q, qdot = trajectory.sample(t)
        ahead, behind = oracle_tool(q + h * qdot), oracle_tool(q - h * qdot)
        speed = np.linalg.norm(ahead[:3, 3] - behind[:3, 3]) / (2 * h)
        assert math.isclose(speed, 2 * math.pi * 0.2 / 8.0, rel_tol=1e-6), t
    # it matches circle.yaml (joint values rounded to 1e-4 deg)
    old = JointTrajectory.from_file(os.path.join(TRAJECTORIES, "circle.yaml"),
                                    chain.joints)
    np.testing.assert_allclose(trajectory.sample(old.times)[0], old.positions,
                               atol=math.radians(1e-4))
    # looping: the end joins the start
    np.testing.assert_allclose(trajectory.sample(8.0 + 1e-9, loop=True)[0],
                               trajectory.sample(0.0)[0], atol=1e-7)


def test_a_program_plays_on_the_urdf_tree_like_on_the_dh_table(chain):
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    joints = tree.commanded_joints
    on_tree = JointTrajectory.from_file(os.path.join(TRAJECTORIES, "circle_program.yaml"),
                                        joints, model=tree)
    on_chain = load(chain, "circle_program.yaml")
    times = np.linspace(0, 8, 97)
    np.testing.assert_allclose(on_tree.sample(times)[0], on_chain.sample(times)[0],
                               atol=1e-9)


def program(tmp_path, *parts, name="program.yaml"):
    """A program file of segments, each part a run of lines (any indent)."""
    path = tmp_path / name
    body = "".join(textwrap.indent(textwrap.dedent(part), "  ") for part in parts)
    path.write_text(HEADER + "segments:\n" + body)
    return str(path)


def refused(chain, path, model=True):
    with pytest.raises(InputError) as caught:
        JointTrajectory.from_file(path, chain.joints, model=chain if model else None)
    return str(caught.value)


def segment_time(message):
    return float(message.split(" at t = ")[1].split(" s:")[0])


def test_segments_that_leave_the_workspace_a_limit_or_cross_a_singularity_are_refused(
        chain, tmp_path):
    out_of_reach = refused(chain, program(tmp_path, HOME, """\
        - move_linear: {position: [1.8, 0, 0.5], duration: 2}
        """))
    assert "segments[1] (move_linear) at t = " in out_of_reach
    assert "the pose is out of reach" in out_of_reach
    assert 0.0 < segment_time(out_of_reach) < 2.0
    # round the base behind it: joint_1 would have to pass 180 deg (limit 170)
    past_limit = refused(chain, program(tmp_path, """\
        - move_joint: {positions: [150, 0, 0, 0, 90, 0]}
        - move_circular: {via: {position: [-0.81, 0, 1.07]},
                          position: [-0.7015, -0.405, 1.07], duration: 4}
        """))
    assert "segments[1] (move_circular) at t = " in past_limit
    assert "joint_1 reaches its upper limit (2.967 rad)" in past_limit
    # 170 deg of the 300 deg arc: 150 + 170 * 360/300 ... by time, near the middle
    assert 1.0 < segment_time(past_limit) < 3.0
    # a straight line through the axis of joint_1: the shoulder singularity
    singular = refused(chain, program(tmp_path, """\
        - move_joint: {positions: [45, -30, -20, 0, 50, 0]}
        - wait: {duration: 1}
        - move_linear: {position: [-0.3, -0.3, 1.0], duration: 3}
        """))
    assert "segments[2] (move_linear) at t = " in singular
    assert "singularity" in singular
    assert 1.0 < segment_time(singular) < 4.0


@pytest.mark.parametrize("body, expected", [
    (("- move_linear: {position: [0.9, 0, 0.5], duration: 1}\n",),
     "segments[0]: expected the start: a move_joint without a duration"),
    ((HOME, "- move_joint: {positions: [0, 0, 0, 0, 0, 0]}\n"),
     "segments[1] (move_joint): duration: missing"),
    ((HOME, "- move_linear: {position: [0.9, 0, 0.5], duration: 1, speed: 0.1}\n"),
     "segments[1].move_linear: give a duration (s) or a speed, one of them"),
    ((HOME, "- move_linear: {position: [0.9, 0, 0.5]}\n"),
     "segments[1].move_linear: give a duration (s) or a speed, one of them"),
    ((HOME, "- move_linear: {position: [0.9, 0, 0.5], duration: -1}\n"),
     "segments[1].move_linear.duration: -1 is not positive"),
    ((HOME, "- jump: {duration: 1}\n"),
     "segments[1]: 'jump' is not one of move_joint, move_linear, move_circular, wait, "
     "attach, detach"),
    ((HOME, "- move_linear: {position: [0.9, 0], duration: 1}\n"),
     "segments[1].move_linear.position: expected a list of 3 numbers"),
    ((HOME, "- move_linear: {position: [0.9, 0, 0.5], rpy: [0, 0, 0],"
            " quaternion_wxyz: [1, 0, 0, 0], duration: 1}\n"),
     "segments[1].move_linear: give rpy or quaternion_wxyz, not both"),
    ((HOME, "- move_linear: {position: [0.9, 0, 0.5], quaternion_wxyz: [1, 1, 0, 0],"
            " duration: 1}\n"),
     "segments[1].move_linear.quaternion_wxyz: not a unit quaternion (norm 1.41421)"),
    ((HOME, "- move_circular: {via: {position: [0.9, 0, 0.8]}, position: [1.0, 0, 0.5],"
            " duration: 2}\n"),
     "segments[1] (move_circular) at t = 0.000 s: the via position is on the line"),
    ((HOME, "- move_circular: {position: [1.0, 0, 0.5], duration: 2}\n"),
     "segments[1].move_circular.via: expected a mapping, got nothing"),
    ((HOME, "- move_linear: {position: [0.81, 0, 1.07], speed: 0.1}\n"),
     "segments[1] (move_linear) at t = 0.000 s: the tool does not move: give a duration"),
    ((HOME, "- move_joint: {positions: [0, 0, 0, 0, 200, 0], duration: 1}\n"),
     "segments[1].move_joint.positions (joint_5): 200 deg is above the upper limit"),
    ((HOME, "- wait: {}\n"),
     "segments[1].wait.duration: missing"),
    ((HOME, "- move_joint: {positions: [10, 0, 0, 0, 90, 0], duration: 1e4}\n"),
     "segments[1] (move_joint) at t = 0.000 s: the program needs more than 30000 knots"),
    ((HOME, "- move_linear: {position: [0.9, 0, 0.5], speed: 1e-5}\n"),
     "segments[1] (move_linear) at t = 0.000 s: the program needs more than 30000 knots"),
])
def test_bad_programs_are_refused_naming_the_segment_and_field(chain, tmp_path, body,
                                                               expected):
    message = refused(chain, program(tmp_path, *body))
    assert message.startswith(str(tmp_path / "program.yaml") + ": "), message
    assert expected in message, message
    assert "\n" not in message


def test_task_moves_need_the_kinematics_and_a_known_tool_frame(chain, tmp_path):
    path = program(tmp_path, HOME, "- move_linear: {position: [0.9, 0, 0.5], duration: 2}\n")
    assert "move_linear and move_circular need the robot's kinematics" in \
        refused(chain, path, model=False)
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    joints = tree.commanded_joints
    framed = tmp_path / "framed.yaml"
    framed.write_text(HEADER + "tool_frame: hand\nsegments:\n  " + HOME +
                      "  - move_linear: {position: [0.9, 0, 0.5], duration: 2}\n")
    with pytest.raises(InputError, match=r"framed.yaml: tool_frame: .*no link 'hand'"):
        JointTrajectory.from_file(str(framed), joints, model=tree)
    # joint moves and waits alone need no kinematics
    plain = program(tmp_path, HOME, "- wait: {duration: 1}\n",
                    "- move_joint: {positions: [10, 0, 0, 0, 90, 0], duration: 2}\n",
                    name="plain.yaml")
    trajectory = JointTrajectory.from_file(plain, chain.joints)
    assert math.isclose(trajectory.duration, 3.0)
    np.testing.assert_allclose(trajectory.sample(3.0)[0], np.radians([10, 0, 0, 0, 90, 0]),
                               atol=1e-12)
    # half-way through the quintic joint move, half-way in joint space
    np.testing.assert_allclose(trajectory.sample(2.0)[0], np.radians([5, 0, 0, 0, 90, 0]),
                               atol=1e-9)


# Issue 21, points 1 and 10: durations and speeds outside sane bounds were an
# OverflowError traceback (1e308 s, 1e-320 m/s), were taken (a wait of 1e308
# s, 10 deg in 1e-300 s at 1.75e299 rad/s), or were refused naming
# ``waypoints[k]``, which programs do not have.
LINE = "- move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], %s}\n"
ARC = ("- move_circular: {via: {position: [0.85, 0.2, 0.35]}, "
       "position: [0.65, 0.0, 0.35], %s}\n")
JOINT = "- move_joint: {positions: [10, 20, 0, 0, 90, 0], %s}\n"


@pytest.mark.parametrize("segment, expected", [
    (JOINT % "duration: 1.0e308",
     "segments[1].move_joint.duration: 1e+308 s is above the range of a duration, "
     "0.001 to 86400 s"),
    (JOINT % "duration: 1.8e306", "segments[1].move_joint.duration: 1.8e+306 s is above"),
    (ARC % "duration: 1.0e308", "segments[1].move_circular.duration: 1e+308 s is above"),
    (LINE % "speed: 1.0e-320", "segments[1].move_linear.speed: 9.99989e-321 m/s is below "
                               "the range of a speed, 1e-06 to 10 m/s"),
    ("- wait: {duration: 1.0e308}\n", "segments[1].wait.duration: 1e+308 s is above"),
    (JOINT % "duration: 1.0e-300", "segments[1].move_joint.duration: 1e-300 s is below"),
    (JOINT % "duration: 5.0e-324", "segments[1].move_joint.duration: 4.94066e-324 s is below"),
    (LINE % "duration: 1.0e-300", "segments[1].move_linear.duration: 1e-300 s is below"),
    (LINE % "duration: 1.0e-9", "segments[1].move_linear.duration: 1e-09 s is below"),
    (LINE % "speed: 1.0e308", "segments[1].move_linear.speed: 1e+308 m/s is above"),
    (ARC % "speed: 1.0e300", "segments[1].move_circular.speed: 1e+300 m/s is above"),
])
@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
def test_durations_and_speeds_out_of_bounds_are_refused_naming_the_field(
        chain, tmp_path, segment, expected, interpolation):
    path = tmp_path / "program.yaml"
    path.write_text(HEADER + f"interpolation: {interpolation}\nsegments:\n  " + HOME
                    + "  " + segment)
    message = refused(chain, str(path))
    assert message == f"{path}: {expected}" or message.startswith(f"{path}: {expected}"), \
        message
    assert "waypoints" not in message


def test_speeds_in_millimetres_are_bounded_in_millimetres(chain, tmp_path):
    path = tmp_path / "program.yaml"
    path.write_text(HEADER.replace("length: m", "length: mm") + "segments:\n  " + HOME +
                    "  - move_linear: {position: [900, -300, 350], speed: 20000}\n")
    assert refused(chain, str(path)).endswith(
        "segments[1].move_linear.speed: 20000 mm/s is above the range of a speed, "
        "0.001 to 10000 mm/s (a wrong unit?)")


def test_durations_and_speeds_at_the_bounds_load(chain, tmp_path):
    path = program(tmp_path, HOME,
                   "- move_linear: {position: [0.81, 0.0, 1.069999], speed: 10}\n",
                   "- move_linear: {position: [0.81, 0.0, 1.07], speed: 1.0e-6}\n",
                   JOINT % "duration: 0.001", "- wait: {duration: 86400}\n")
    trajectory = JointTrajectory.from_file(path, chain.joints, model=chain)
    assert math.isclose(trajectory.duration, 1e-7 + 1.0 + 0.001 + 86400, rel_tol=1e-9)


def test_a_joint_named_twice_in_a_program_is_refused(chain, tmp_path):
    """Issue 21, point 2: joint_1 took joint_2's 20 deg, joint_2 stayed at 0."""
    path = tmp_path / "program.yaml"
    path.write_text(HEADER.replace("joint_2", "joint_1") + "segments:\n  " + HOME +
                    "  " + JOINT % "duration: 2")
    assert refused(chain, str(path)) == f"{path}: joint_names: repeated: joint_1"


def test_a_tool_frame_a_dh_table_has_not_is_refused(chain, tmp_path):
    """Issue 21, point 12: ``tool_frame: nosuch`` with a DH table was ignored
    (the player, on the URDF, refused it); ``tool0`` is the table's tool."""
    move = "  - move_linear: {position: [0.9, 0, 0.5], duration: 2}\n"
    framed = tmp_path / "framed.yaml"
    framed.write_text(HEADER + "tool_frame: nosuch\nsegments:\n  " + HOME + move)
    assert refused(chain, str(framed)) == (
        f"{framed}: tool_frame: 'nosuch': with a DH table the poses are of its tool, "
        f"tool0 (or leave tool_frame out); another link needs the URDF")
    framed.write_text(HEADER + "tool_frame: tool0\nsegments:\n  " + HOME + move)
    plain = program(tmp_path, HOME, move, name="plain.yaml")
    times = np.linspace(0, 2, 21)
    np.testing.assert_array_equal(
        JointTrajectory.from_file(str(framed), chain.joints, model=chain).sample(times)[0],
        JointTrajectory.from_file(plain, chain.joints, model=chain).sample(times)[0])


# Issue 21, point 11: these said "joint_5 would jump ... through a
# singularity or into another configuration" (or "reaches its lower limit"
# for a position 1,000 m away), where the move is too fast or out of reach.
@pytest.mark.parametrize("units, segment, expected", [
    ("length: m", "- move_linear: {position: [900, -300, 350], rpy: [180, 0, 0], "
                  "duration: 2.5}\n",
     "segments[1] (move_linear) at t = 0.000 s: the position is out of reach: 1011 m "
     "from the base, and no pose of the tool is farther than 1.954 m (a length in "
     "another unit?)"),
    ("length: m", "- move_circular: {via: {position: [850, 200, 350]}, "
                  "position: [0.65, 0.0, 0.35], duration: 4}\n",
     "segments[1] (move_circular) at t = 0.000 s: the via position is out of reach: "
     "940.7 m from the base"),
    ("length: m", "- move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], "
                  "duration: 0.05}\n",
     "segments[1] (move_linear) at t = 0.050 s: too fast: joint_"),
    ("length: mm", "- move_linear: {position: [900, -300, 350], rpy: [180, 0, 0], "
                   "speed: 9000}\n",
     "too fast"),
])
@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
def test_a_move_too_fast_or_out_of_reach_says_so(chain, tmp_path, units, segment,
                                                 expected, interpolation):
    path = tmp_path / "program.yaml"
    path.write_text(HEADER.replace("length: m", units) +
                    f"interpolation: {interpolation}\nsegments:\n  " + HOME + "  " + segment)
    message = refused(chain, str(path))
    assert expected in message, message
    assert "singularity" not in message and "jump" not in message


def rpy_matrix(roll, pitch, yaw):
    """``Rz(yaw) Ry(pitch) Rx(roll)``, degrees, written out again."""
    return (rot_z(math.radians(yaw)) @ rot_y(math.radians(pitch)) @
            rot_x(math.radians(roll)))[:3, :3]


@pytest.mark.parametrize("via_rpy", [(180, 0, 1), (180, 0, 10), (170, 10, 30)])
def test_a_via_orientation_is_passed_through_smoothly(chain, tmp_path, via_rpy):
    """Issue 21, point 19: two ScLERPs meeting at the via point turned the
    tool abruptly there, and the program was refused ("the tool leaves its
    path by 2.7e-06 between knots 800 per second") whatever the via."""
    text = open(os.path.join(TRAJECTORIES, "circle_program.yaml")).read().replace(
        "via: {position: [0.85, 0.2, 0.35]}, position: [0.65, 0.0, 0.35],",
        f"via: {{position: [0.85, 0.2, 0.35], rpy: {list(via_rpy)}}}, "
        f"position: [0.65, 0.0, 0.35], rpy: [180, 0, 0],")
    path = tmp_path / "via.yaml"
    path.write_text(text)
    trajectory = JointTrajectory.from_file(str(path), chain.joints, model=chain)
    # at the via (a quarter turn of 8 s at constant speed: t = 2) and the end
    for t, rpy in ((2.0, via_rpy), (4.0, (180, 0, 0))):
        m = oracle_tool(trajectory.sample(t)[0])
        assert rotation_distance(m[:3, :3], rpy_matrix(*rpy)) <= LINE_TOLERANCE, t
    # still on the circle
    for t in np.random.default_rng(4).uniform(0, 4, 500):
        angle = 2 * math.pi * t / 8.0
        on_circle = np.array([0.85 + 0.2 * math.cos(angle), 0.2 * math.sin(angle), 0.35])
        m = oracle_tool(trajectory.sample(t)[0])
        assert np.linalg.norm(m[:3, 3] - on_circle) <= LINE_TOLERANCE, t
    # the angular velocity (finite differences of the oracle's rotations)
    # does not jump at the via: just before it as just after it
    h = 1e-4

    def angular_speed(t):
        a, b = (oracle_tool(trajectory.sample(t + d)[0])[:3, :3] for d in (-h, h))
        return rotation_distance(a, b) / (2 * h)

    assert abs(angular_speed(2.0 - 1e-3) - angular_speed(2.0 + 1e-3)) < 1e-2 * max(
        angular_speed(1.0), 1e-3)


@pytest.mark.parametrize("joints, model, message", [
    (None, "chain", "joints: expected the robot's joints (such as chain.joints), got None"),
    ([1, 2], "chain", "joints: expected the robot's joints"),
    ("chain", "lirl15", "model: expected the robot's kinematics (a DHChain or "
                        "KinematicTree), got 'lirl15'"),
])
def test_from_file_refuses_what_is_not_a_robot_by_name(chain, joints, model, message):
    """Issue 21, point 8: these raised TypeError and AttributeError."""
    path = os.path.join(TRAJECTORIES, "pick_and_place_program.yaml")
    with pytest.raises(InputError) as caught:
        JointTrajectory.from_file(path, chain.joints if joints == "chain" else joints,
                                  model=chain if model == "chain" else model)
    assert str(caught.value) == f"{path}: {message}" or \
        str(caught.value).startswith(f"{path}: {message}")
