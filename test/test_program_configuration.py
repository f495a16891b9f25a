"""Programs that keep the arm's configuration (``configuration:``), judged by
the matrix oracle: each knot's labels recomputed here from the joint values
by the definitions of kinematics/arm_configurations.py, with frames from
test/oracle.py's 4x4 DH product; each knot's pose against the oracle's FK."""

import itertools
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from dq_fk import DHChain, InputError, JointTrajectory
from dq_fk.kinematics.tool_model import ToolModel
from oracle import LIRL15_ROWS, chain_matrices, quaternion_of_matrix

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LIRL15 = os.path.join(ROOT, "config", "lirl15_dh.yaml")
HEADER = ("joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]\n"
          "units: {angle: deg, length: m}\n")
POSE_TOLERANCE = 1e-9    # m and rad: the program's path tolerance
KNOT_STEP = 0.05         # rad: the most a joint moves between knots 10 ms apart here
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
CHOICES = {"shoulder": ("front", "back"), "elbow": ("up", "down"),
           "wrist": ("noflip", "flip")}


@pytest.fixture(scope="module")
def chain():
    return DHChain.from_yaml(LIRL15)


# UR5's table, as config/ur5_dh.yaml gives it (type, theta_offset, d, a, alpha)
UR5_ROWS = [("revolute", 0.0, 0.089159, 0.0, math.pi / 2), ("revolute", 0.0, 0.0, -0.425, 0.0),
            ("revolute", 0.0, 0.0, -0.39225, 0.0), ("revolute", 0.0, 0.10915, 0.0, math.pi / 2),
            ("revolute", 0.0, 0.09465, 0.0, -math.pi / 2), ("revolute", 0.0, 0.0823, 0.0, 0.0)]
UR5_HEADER = ("joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, "
              "wrist_1_joint, wrist_2_joint, wrist_3_joint]\nunits: {angle: rad, length: m}\n")


def labels(q, rows=LIRL15_ROWS):
    """(shoulder, elbow, wrist) at ``q`` by the definitions: ``O_i``, ``z_i``
    joint i's axis (frame i-1's origin and z), ``x1`` frame 1's x axis, ``W``
    the wrist point: LIRL15's wrist centre (frame 4's origin), on UR5 where
    the axes of joints 5 and 6 meet (frame 5's origin: d6 along axis 6 from
    it, a5 = 0 and d5 along axis 5 to it), and ``P`` the point of the elbow's
    sign: ``W``, on UR5 a point of joint 4's axis (``O_4``)."""
    frames = [np.eye(4)] + chain_matrices(rows, q)
    origin, z = (lambda i: frames[i - 1][:3, 3]), (lambda i: frames[i - 1][:3, 2])
    ur = rows is UR5_ROWS
    x1, wrist = frames[1][:3, 0], frames[5 if ur else 4][:3, 3]
    point = origin(4) if ur else wrist
    r = x1 @ (wrist - origin(1))
    bend = math.copysign(1, r) * np.cross(point - origin(2), origin(3) - origin(2)) @ \
        np.cross(x1, z(1))
    flip = np.cross(z(4), z(6)) @ z(5)
    return ("front" if r >= 0 else "back", "up" if bend >= 0 else "down",
            "noflip" if flip >= 0 else "flip")


def program(tmp_path, body, top=""):
    path = tmp_path / "program.yaml"
    path.write_text(HEADER + top + "segments:\n" + textwrap.indent(textwrap.dedent(body), "  "))
    return str(path)


def refused(chain, path):
    with pytest.raises(InputError) as caught:
        JointTrajectory.from_file(path, chain.joints, model=chain)
    return str(caught.value)


@pytest.mark.parametrize("table, rows", [("lirl15_dh.yaml", LIRL15_ROWS),
                                         ("ur5_dh.yaml", UR5_ROWS)])
def test_the_labels_here_are_the_libraries_on_random_solutions(table, rows):
    """The test's own labels agree with every solution ik_all gives (so
    either could not be wrong alone the same way)."""
    arm = DHChain.from_yaml(os.path.join(ROOT, "config", table))
    rng = np.random.default_rng(19)
    for _ in range(50):
        q = rng.uniform(arm.lower_limits, arm.upper_limits)
        for s in arm.ik_all(arm.fk(q), respect_limits=False):
            if not s.singular:
                c = s.configuration
                assert labels(s.q, rows) == (c.shoulder, c.elbow, c.wrist)


def test_the_configuration_of_joint_values_is_the_definitions(chain):
    """``ToolModel.configuration_of``, which a task move keeps and the teleop
    starts from: the labels recomputed here, on seeded joint values and with
    the wrist straight (q5 = 0, its label the ``>= 0`` one: noflip), where a
    program keeps it and the teleop (``at_singularity=False``) leaves it out."""
    tool = ToolModel(chain)
    for q in np.random.default_rng(31).uniform(chain.lower_limits, chain.upper_limits,
                                               (20, 6)):
        expected = dict(zip(CHOICES, labels(q)))
        assert tool.configuration_of(q) == expected, q
        assert tool.configuration_of(q, at_singularity=False) == expected, q
    straight = np.array([0.2, 0.3, -0.5, 0.4, 0.0, -0.3])
    assert labels(straight)[2] == "noflip"
    assert tool.configuration_of(straight) == dict(zip(CHOICES, labels(straight)))
    assert tool.configuration_of(straight, at_singularity=False) == \
        dict(zip(("shoulder", "elbow"), labels(straight)[:2]))


def test_a_program_keeps_its_configuration_at_every_knot(chain, tmp_path):
    path = program(tmp_path, """\
        - move_joint: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0]}
        - move_linear: {position: [0.9, -0.3, 0.10], speed: 0.25}
        - move_linear: {position: [0.9, 0.3, 0.10], duration: 2}
        - move_joint: {position: [0.7, 0.3, 0.35], rpy: [180, 0, 0], duration: 2,
                       configuration: {wrist: flip}}
        - move_linear: {position: [0.7, 0.3, 0.15], speed: 0.2, configuration: {wrist: flip}}
        - move_circular: {via: {position: [0.8, 0.45, 0.15]}, position: [0.7, 0.6, 0.15],
                          duration: 2, configuration: {wrist: flip}}
        """, top="configuration: {shoulder: front, elbow: up, wrist: noflip}\n")
    trajectory = JointTrajectory.from_file(path, chain.joints, model=chain)
    (_, _, first_end), (_, _, second_end), (_, flip_start, flip_end), _, (_, arc, _) = \
        trajectory.segments
    for t, q in zip(trajectory.times, trajectory.positions):
        if not flip_start < t < flip_end:   # (the joint move itself may pass anywhere)
            assert labels(q) == ("front", "up", "flip" if t >= flip_end else "noflip"), t
        tool = chain_matrices(LIRL15_ROWS, q)[-1]
        if not flip_start < t < flip_end:   # the linear moves, their ends
            assert np.abs(tool[:3, :3] - TOOL_DOWN).max() < POSE_TOLERANCE
        if first_end - 1e-9 <= t <= second_end + 1e-9:
            assert abs(tool[2, 3] - 0.10) < POSE_TOLERANCE and abs(tool[0, 3] - 0.9) < POSE_TOLERANCE
        if t >= arc:   # (the arc through three points at z = 0.15 lies in that plane)
            assert abs(tool[2, 3] - 0.15) < POSE_TOLERANCE
    assert np.abs(np.diff(trajectory.positions, axis=0)).max() < KNOT_STEP
    end = chain_matrices(LIRL15_ROWS, trajectory.positions[-1])[-1]
    assert np.linalg.norm(end[:3, 3] - [0.7, 0.6, 0.15]) < POSE_TOLERANCE


# Found by a seeded search (random starts within the limits, lines to random
# nearby poses): a 1 s line towards the elbow's stretch, where damped least
# squares from the knot before slid from elbow up to elbow down near the end
# (steps of 0.08 rad, under the sampler's jump check) and the program was
# refused at t = 0 for leaving its path; the target is up's.
START = [-1.0852968172302973, 1.6012090501055865, -1.2165201420043998,
         1.8436569910872311, -1.6301170240164293, -2.043116373890286]
TARGET = [-1.712206994817872, 2.4345000000000003, -1.3723105283947223,
          1.2745732299539998, -0.9370776492645305, -1.211650855269794]


def test_a_move_linear_the_numerical_search_made_jump_keeps_its_configuration(chain, tmp_path):
    end = chain_matrices(LIRL15_ROWS, TARGET)[-1]
    start = chain_matrices(LIRL15_ROWS, START)[-1]
    path = tmp_path / "program.yaml"
    path.write_text(HEADER.replace("deg", "rad") + f"""segments:
  - move_joint: {{positions: {START}}}
  - move_linear: {{position: {end[:3, 3].tolist()},
                  quaternion_wxyz: {quaternion_of_matrix(end[:3, :3]).tolist()}, duration: 1}}
""")
    # the same arm, 1 nm off a spherical wrist: no closed form, the numerical search
    table = open(LIRL15).read().replace("d: 0.660, a: 0.0,", "d: 0.660, a: 1.0e-9,")
    (tmp_path / "nearly.yaml").write_text(table)
    nearly = DHChain.from_yaml(str(tmp_path / "nearly.yaml"))
    assert nearly.closed_form is None
    assert "leaves its path" in refused(nearly, str(path))
    trajectory = JointTrajectory.from_file(str(path), chain.joints, model=chain)
    kept = labels(START)
    assert kept == labels(TARGET) == ("front", "up", "flip")
    line = end[:3, 3] - start[:3, 3]
    for q in trajectory.positions:
        assert labels(q) == kept
        offset = chain_matrices(LIRL15_ROWS, q)[-1][:3, 3] - start[:3, 3]
        assert np.linalg.norm(np.cross(offset, line)) / np.linalg.norm(line) < POSE_TOLERANCE
    assert np.abs(np.diff(trajectory.positions, axis=0)).max() < KNOT_STEP
    assert np.abs(trajectory.positions[-1] - TARGET).max() < 1e-9


def test_the_first_move_takes_its_configuration_or_lists_those_that_reach_it(chain, tmp_path):
    """Every choice of the three labels at a pose just left of joint 1's
    reach behind (back would need joint_1 beyond 170 deg): the start has
    it, or the refusal names exactly the choices that load."""
    loaded, listed = set(), None
    for choice in itertools.product(*CHOICES.values()):
        asked = dict(zip(CHOICES, choice))
        path = program(tmp_path, f"""\
            - move_joint: {{position: [0.9, 0.05, 0.35], rpy: [180, 0, 0],
                           configuration: {{shoulder: {asked['shoulder']}, elbow: {asked['elbow']}, wrist: {asked['wrist']}}}}}
            - wait: {{duration: 0.1}}
            """)
        try:
            trajectory = JointTrajectory.from_file(path, chain.joints, model=chain)
        except InputError as error:
            message = str(error)
            assert "segments[0] (move_joint) at t = 0.000 s: configuration: no solution in " \
                f"{' '.join(choice)} within the limits" in message
            listed = set(message.split("configurations that reach the pose: ")[1].split(", "))
            continue
        q = trajectory.positions[0]
        assert labels(q) == choice
        tool = chain_matrices(LIRL15_ROWS, q)[-1]
        assert np.linalg.norm(tool[:3, 3] - [0.9, 0.05, 0.35]) < POSE_TOLERANCE
        assert np.abs(tool[:3, :3] - TOOL_DOWN).max() < POSE_TOLERANCE
        loaded.add(" ".join(choice))
    assert listed is not None and loaded == listed and 0 < len(loaded) < 8


def test_a_linear_move_that_crosses_out_of_its_configuration_is_refused(chain, tmp_path):
    """The wrist straightens and would bend the other way (joint_5 from +0.3
    to -0.3 rad, the rest alike): the noflip knots cannot follow past the
    middle of the move."""
    start = np.degrees([0.2, 0.5, -0.3, 0.0, 0.3, 0.0])
    end = chain_matrices(LIRL15_ROWS, [0.2, 0.5, -0.3, 0.0, -0.3, 0.0])[-1]
    path = program(tmp_path, f"""\
        - move_joint: {{positions: {start.tolist()}}}
        - move_linear: {{position: {end[:3, 3].tolist()},
                        quaternion_wxyz: {quaternion_of_matrix(end[:3, :3]).tolist()}, duration: 4}}
        """)
    message = refused(chain, path)
    assert "segments[1] (move_linear) at t = " in message
    assert 1.5 < float(message.split(" at t = ")[1].split(" s:")[0]) < 2.5
    assert "singularity" in message


@pytest.mark.parametrize("field, value, message", [
    ("configuration", "{elbow: sideways}",
     "segments[1].move_linear.configuration.elbow: expected up or down, got 'sideways' (valid:"),
    ("configuration", "{knee: up}", "segments[1].move_linear.configuration: unknown key(s) knee"),
    ("configuration", "{turns: [0, 0, 0, 0, 0, 0]}",
     "segments[1].move_linear.configuration.turns: a move_linear or move_circular keeps"),
])
def test_bad_configuration_fields_name_the_file_move_and_field(chain, tmp_path, field, value,
                                                               message):
    path = program(tmp_path, f"""\
        - move_joint: {{positions: [0, 0, 0, 0, 90, 0]}}
        - move_linear: {{position: [0.9, -0.3, 0.35], duration: 2, {field}: {value}}}
        """)
    assert refused(chain, path).startswith(f"{path}: {message}")


def test_a_configuration_on_joint_values_and_on_an_arm_without_closed_form(chain, tmp_path):
    path = program(tmp_path, """\
        - move_joint: {positions: [0, 0, 0, 0, 90, 0], configuration: {wrist: flip}}
        """)
    assert refused(chain, path).startswith(f"{path}: segments[0].move_joint.configuration: "
                                           f"a move_joint to joint values")
    table = open(LIRL15).read().replace("d: 0.660, a: 0.0,", "d: 0.660, a: 0.01,")
    bent = tmp_path / "bent.yaml"
    bent.write_text(table)
    other = DHChain.from_yaml(str(bent))
    assert other.closed_form is None
    path = program(tmp_path, """\
        - move_joint: {positions: [0, 0, 0, 0, 90, 0]}
        - move_linear: {position: [0.9, -0.3, 0.35], duration: 2}
        """, top="configuration: {elbow: up}\n")
    with pytest.raises(InputError) as caught:
        JointTrajectory.from_file(path, other.joints, model=other)
    assert str(caught.value).startswith(
        f"{path}: segments[1] (move_linear): the program's configuration: needs an arm "
        f"with a closed form, and this model has none: ")


@pytest.mark.parametrize("command", ["plot", "verify"])
def test_dq_fk_plot_and_verify_take_a_program_with_a_configuration(tmp_path, command):
    path = program(tmp_path, """\
        - move_joint: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0]}
        - move_linear: {position: [0.9, -0.3, 0.10], speed: 0.25}
        - move_joint: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], duration: 2,
                       configuration: {wrist: flip}}
        """, top="configuration: {shoulder: front, elbow: up, wrist: noflip}\n")
    args = (["plot", "--dh", LIRL15, "--trajectory", path, "--output", tmp_path / "p.png"]
            if command == "plot" else ["verify", path, "--dh", LIRL15])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    result = subprocess.run([sys.executable, "-m", "dq_fk", *map(str, args)], env=env,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    if command == "plot":
        assert (tmp_path / "p.png").stat().st_size > 0


def test_turns_on_a_joint_move_to_a_pose(chain, tmp_path):
    """joint_6's range is +-2 pi: turns 1 is the same pose a whole turn on,
    q = wrap(q) + 2 pi turns with wrap(q) in (-pi, pi]."""
    ends = []
    for turns in (0, 1):
        path = program(tmp_path, f"""\
            - move_joint: {{position: [0.9, -0.3, 0.35], rpy: [180, 0, 0],
                           configuration: {{turns: [0, 0, 0, 0, 0, {turns}]}}}}
            - move_linear: {{position: [0.9, -0.3, 0.10], speed: 0.25}}
            """, top="configuration: {shoulder: front, elbow: up, wrist: noflip}\n")
        trajectory = JointTrajectory.from_file(path, chain.joints, model=chain)
        q = trajectory.positions[0]
        assert math.ceil((q[5] - math.pi) / (2 * math.pi)) == turns
        assert all(-math.pi < v <= math.pi for v in q[:5])
        assert labels(q) == ("front", "up", "noflip")
        ends.append(trajectory.positions[-1])
    # the same knots a turn of joint_6 apart: the line follows the start's turn
    assert np.abs(ends[1] - ends[0] - [0, 0, 0, 0, 0, 2 * math.pi]).max() < 1e-9
    assert "configuration.turns: expected 6 whole numbers" in refused(chain, program(
        tmp_path, """\
        - move_joint: {position: [0.9, -0.3, 0.35], configuration: {turns: [0, 1]}}
        """))


@pytest.mark.parametrize("choice", [("front", "up", "noflip"), ("back", "down", "flip")])
def test_a_ur5_program_keeps_its_configuration(tmp_path, choice):
    """UR5 (UR-like wrist, every joint +-2 pi): the start in a configuration,
    then a line 0.15 m down and one across, every knot in it."""
    arm = DHChain.from_yaml(os.path.join(ROOT, "config", "ur5_dh.yaml"))
    top = chain_matrices(UR5_ROWS, [0.3, -1.2, 1.4, -1.6, -1.5, 0.4])[-1]
    quaternion = quaternion_of_matrix(top[:3, :3]).tolist()
    corners = [top[:3, 3], top[:3, 3] - [0, 0, 0.15], top[:3, 3] - [0.1, 0.1, 0.15]]
    path = tmp_path / "ur5.yaml"
    asked = dict(zip(CHOICES, choice))
    path.write_text(UR5_HEADER + f"""configuration: {asked}
segments:
  - move_joint: {{position: {corners[0].tolist()}, quaternion_wxyz: {quaternion}}}
  - move_linear: {{position: {corners[1].tolist()}, speed: 0.1}}
  - move_linear: {{position: {corners[2].tolist()}, speed: 0.1}}
""".replace("'", ""))
    trajectory = JointTrajectory.from_file(str(path), arm.joints, model=arm)
    (_, _, corner), _ = trajectory.segments
    for t, q in zip(trajectory.times, trajectory.positions):
        assert labels(q, UR5_ROWS) == choice
        tool = chain_matrices(UR5_ROWS, q)[-1]
        a, b = (corners[0], corners[1]) if t <= corner + 1e-9 else (corners[1], corners[2])
        offset, line = tool[:3, 3] - a, b - a
        assert np.linalg.norm(np.cross(offset, line)) / np.linalg.norm(line) < POSE_TOLERANCE
        assert np.abs(tool[:3, :3] - top[:3, :3]).max() < POSE_TOLERANCE
    assert np.abs(np.diff(trajectory.positions, axis=0)).max() < KNOT_STEP


def test_the_shipped_program_on_the_urdf_model_keeps_the_same_knots(chain):
    """configuration_program.yaml on LIRL15's URDF (its chain's closed form,
    KinematicTree.closed_form_chain) as on its DH table: the same knots,
    each in the configuration its segment asks (by the labels here)."""
    from dq_fk import KinematicTree
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    path = os.path.join(ROOT, "config", "trajectories", "configuration_program.yaml")
    on_tree = JointTrajectory.from_file(path, tree.commanded_joints, model=tree)
    on_chain = JointTrajectory.from_file(path, chain.joints, model=chain)
    assert np.abs(on_tree.positions - on_chain.positions).max() < 1e-9
    wrists = {"segments[1] (move_linear)": "noflip", "segments[3] (move_linear)": "noflip",
              "segments[5] (move_linear)": "flip", "segments[7] (move_linear)": "flip"}
    lines = [(label, start, end) for label, start, end in on_tree.segments
             if label in wrists]
    assert len(lines) == 4
    for label, start, end in lines:
        inside = (on_tree.times >= start) & (on_tree.times <= end)
        assert {labels(q) for q in on_tree.positions[inside]} == \
            {("front", "up", wrists[label])}
