"""The URDF corpus (test/urdf/corpus): what published robot descriptions hold.

Each file has one feature (an encoding declaration, a byte order mark,
xacro's output, <gazebo>, transmissions, materials by name, textures,
joints without limits, mimic chains, ...); test/urdf/corpus/expected.yaml
says what each must give. Every file goes through every entry point that
reads a URDF (a file, bytes, the text the node's robot_description
parameter holds, and dq-fk check) and is compared with:

* the 4x4 matrix oracle (test/urdf_oracle.py, ElementTree) at seeded random
  configurations, every link within 1e-12 (m, and rotation entries);
* urdfdom, the parser of robot_state_publisher: check_urdf accepts what we
  accept and refuses what we refuse, except where expected.yaml says we
  refuse on purpose; urdf_to_graphviz gives the same links and the same
  joints between the same links.

(test/ros/urdf_corpus.test puts every accepted file through the node beside
robot_state_publisher.)
"""

import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

from dq_fk import InputError, KinematicTree
from dq_fk.cli import main as dq_fk_main
from oracle import matrix_of_dq
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CORPUS = os.path.join(HERE, "urdf", "corpus")
with open(os.path.join(CORPUS, "expected.yaml"), encoding="utf-8") as _stream:
    EXPECTED = yaml.safe_load(_stream)
ACCEPTED = sorted(name for name, e in EXPECTED.items() if "refused" not in e)
REFUSED = sorted(name for name, e in EXPECTED.items() if "refused" in e)
TOL = 1e-12
SAMPLES = 40
SKIPPED = "(skipped: it does not affect kinematics)"


def path_of(name):
    return os.path.join(CORPUS, f"{name}.urdf")


def raw(name):
    with open(path_of(name), "rb") as stream:
        return stream.read()


def entry_points(name):
    """``{entry point: callable}``, each reading the file as one way in does.

    "parameter": the text roslaunch's ``textfile=`` puts into
    robot_description (the file decoded as UTF-8, a byte order mark kept).
    """
    path, data = path_of(name), raw(name)
    return {"file": lambda: KinematicTree.from_file(path),
            "bytes": lambda: KinematicTree.from_urdf_string(data, source=path),
            "parameter": lambda: KinematicTree.from_urdf_string(data.decode("utf-8"),
                                                                source=path)}


def random_q(tree, count, seed):
    low = np.where(np.isfinite(tree.lower_limits), tree.lower_limits, -np.pi)
    high = np.where(np.isfinite(tree.upper_limits), tree.upper_limits, np.pi)
    return np.random.default_rng(seed).uniform(low, high, (count, len(tree.joint_names)))


def test_every_file_of_the_corpus_is_listed():
    files = {name[:-5] for name in os.listdir(CORPUS) if name.endswith(".urdf")}
    assert files == set(EXPECTED)
    assert len(ACCEPTED) >= 18 and len(REFUSED) >= 9


@pytest.mark.parametrize("name", ACCEPTED)
def test_every_entry_point_reads_the_same_tree_as_the_oracle(name):
    oracle = MatrixURDF(raw(name))
    trees = {kind: read() for kind, read in entry_points(name).items()}
    first = trees["file"]
    assert first.joint_names, "each corpus robot has a joint to move"
    q = random_q(first, SAMPLES, seed=sum(map(ord, name)))
    for kind, tree in trees.items():
        assert (tree.link_names, tree.movable_joint_names, tree.joint_names) == \
            (first.link_names, first.movable_joint_names, first.joint_names), kind
        batch = tree.fk(q)
        for k in range(len(q)):
            expected = oracle.link_poses(dict(zip(tree.joint_names, q[k])))
            assert set(expected) == set(tree.link_names)
            for i, link in enumerate(tree.link_names):
                np.testing.assert_allclose(matrix_of_dq(batch[k, i]), expected[link],
                                           atol=TOL, err_msg=f"{kind}, {link}")


@pytest.mark.parametrize("name", ACCEPTED)
def test_warnings_name_what_was_skipped(name):
    expected = EXPECTED[name].get("warnings", [])
    for kind, read in entry_points(name).items():
        notes = read().urdf_warnings
        assert len(notes) == len(expected), (kind, notes)
        for note, piece in zip(notes, expected):
            assert note == f"{path_of(name)}: {piece} {SKIPPED}", kind


@pytest.mark.parametrize("name", REFUSED)
def test_refusals_say_what_is_wrong(name):
    expected = f"{path_of(name)}: {EXPECTED[name]['refused']}"
    for kind, read in entry_points(name).items():
        with pytest.raises(InputError) as error:
            read()
        message = str(error.value)
        assert message.startswith(expected), (kind, message)
        assert message.splitlines() == [message]


def test_joints_without_limits_and_continuous_joints_read_as_urdfdom_reads_them():
    tree = KinematicTree.from_file(path_of("joints_without_limits"))
    limits = dict(zip(tree.joint_names, zip(tree.lower_limits, tree.upper_limits)))
    assert limits == {"rotor_joint": (-np.inf, np.inf), "blade_joint": (-np.inf, np.inf),
                      "tip_joint": (0.0, 0.0)}
    tree = KinematicTree.from_file(path_of("continuous_joints"))
    axes = {j.name: j.axis for j in tree.movable_joints}
    s = 2 ** -0.5
    assert axes == {"default_axis": (1.0, 0.0, 0.0), "long_axis": (0.0, 0.0, 1.0),
                    "skew_axis": pytest.approx((s, s, 0.0), abs=2e-16),
                    "limited_continuous": (0.0, -1.0, 0.0)}
    assert np.all(np.isinf(tree.lower_limits)) and np.all(np.isinf(tree.upper_limits))


def test_mimic_chains_follow_their_target():
    tree = KinematicTree.from_file(path_of("mimic_chain"))
    assert tree.joint_names == ["driver_joint"]
    movable = dict(zip(tree.movable_joint_names, tree.movable_positions([0.03])))
    assert movable["finger_a_joint"] == pytest.approx(-0.03, abs=1e-15)
    assert movable["finger_b_joint"] == pytest.approx(-0.5 * -0.03 + 0.002, abs=1e-15)
    assert movable["knuckle_joint"] == pytest.approx(20 * 0.03 - 0.1, abs=1e-15)
    assert movable["knuckle_z_joint"] == pytest.approx(1.2 * (20 * 0.03 - 0.1), abs=1e-15)


# -- urdfdom (check_urdf, urdf_to_graphviz from liburdfdom-tools) -------------------

def urdfdom_tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.skip(f"{name} is missing (Debian: apt-get install liburdfdom-tools)")
    return path


def urdfdom_tree(path, folder):
    """``(links, {joint: (parent, child)})`` as urdfdom reads ``path``."""
    output = os.path.join(str(folder), "tree")
    result = subprocess.run([urdfdom_tool("urdf_to_graphviz"), path, output],
                            capture_output=True, text=True, timeout=60, cwd=str(folder))
    with open(output + ".gv", encoding="utf-8") as stream:
        graph = stream.read()
    assert result.returncode == 0, result.stdout + result.stderr
    boxes, _, ellipses = graph.partition("node [shape=ellipse")
    links = set(re.findall(r'^"([^"]*)" \[label=', boxes, re.M))
    edges = re.findall(r'^"([^"]*)" -> "([^"]*)"', ellipses, re.M)
    parents = {joint: parent for parent, joint in edges if parent in links}
    children = {joint: child for joint, child in edges if child in links and joint not in links}
    assert set(parents) == set(children)
    return links, {joint: (parents[joint], children[joint]) for joint in parents}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_check_urdf_accepts_what_we_accept(name):
    result = subprocess.run([urdfdom_tool("check_urdf"), path_of(name)],
                            capture_output=True, text=True, timeout=60)
    expected = EXPECTED[name]
    urdfdom_accepts = "refused" not in expected or expected.get("check_urdf") == "accepts"
    assert (result.returncode == 0) == urdfdom_accepts, result.stdout + result.stderr


@pytest.mark.parametrize("name", ACCEPTED)
def test_urdfdom_reads_the_same_links_and_joints(name, tmp_path):
    links, joints = urdfdom_tree(path_of(name), tmp_path)
    tree = KinematicTree.from_file(path_of(name))
    assert links == set(tree.link_names)
    assert joints == {j.name: (j.parent, j.child) for j in tree.joints}


# -- dq-fk check ------------------------------------------------------------------------

def check(capsys, *args):
    status = dq_fk_main(["check", *args])
    out, err = capsys.readouterr()
    return status, out.splitlines(), err.splitlines()


@pytest.mark.parametrize("name", ACCEPTED)
def test_dq_fk_check_reads_the_kinematics_and_warns(name, capsys):
    status, out, err = check(capsys, "--urdf", path_of(name))
    tree = KinematicTree.from_file(path_of(name))
    assert (status, err) == (0, [])
    assert out[0].startswith(f"{path_of(name)}: robot {tree.name!r}, root {tree.root!r}: "
                             f"{len(tree.link_names)} links, {len(tree.joints)} joints")
    expected = [f"warning: {note}" for note in tree.urdf_warnings]
    missing = EXPECTED[name].get("missing_meshes", 0)
    if missing:
        expected.append(f"warning: {path_of(name)}: mesh files do not exist: link "
                        f"'base_link': package://no_such_description/meshes/base.dae; "
                        f"link 'base_link': package://no_such_description/meshes/base.stl; "
                        f"link 'link_1': package://no_such_description/meshes/link_1.dae; "
                        f"and {missing - 3} more ({missing} in all) (--require-meshes "
                        f"makes this an error)")
    assert out[1:] == (expected or ["no warnings"])


@pytest.mark.parametrize("name", REFUSED)
def test_dq_fk_check_refuses_with_one_line(name, capsys):
    status, out, err = check(capsys, "--urdf", path_of(name))
    assert status == 2 and out == []
    assert len(err) == 1
    assert err[0].startswith(f"dq-fk: error: {path_of(name)}: {EXPECTED[name]['refused']}")


def test_dq_fk_check_requires_meshes_only_when_asked(capsys):
    status, out, err = check(capsys, "--urdf", path_of("missing_meshes"), "--require-meshes")
    assert status == 2 and out == [] and len(err) == 1
    assert err[0].startswith(f"dq-fk: error: {path_of('missing_meshes')}: mesh files do not "
                             f"exist: link 'base_link': ")
    assert err[0].endswith("; and 2 more (5 in all)")


def test_dq_fk_check_reads_standard_input():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [env.get("PYTHONPATH")] if p])
    result = subprocess.run([sys.executable, "-m", "dq_fk", "check", "--urdf", "-"],
                            input=raw("byte_order_mark"), capture_output=True,
                            timeout=60, env=env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.decode().splitlines() == [
        "<stdin>: robot 'byte_order_mark', root 'base_link': 3 links, 2 joints "
        "(2 independent, 0 mimic, 0 fixed)", "no warnings"]
    result = subprocess.run([sys.executable, "-m", "dq_fk", "check", "--urdf", "-"],
                            input=raw("planar_joint"), capture_output=True,
                            timeout=60, env=env)
    assert result.returncode == 2
    assert result.stderr.decode().startswith(
        "dq-fk: error: <stdin>: joint 'floor_to_puck': type 'planar' is not supported")


def test_dq_fk_check_compares_a_published_style_urdf_with_its_dh_table(tmp_path, capsys):
    """LIRL15's URDF as published descriptions start and end: a byte order mark,
    an encoding declaration, xacro's banner, <gazebo>, an untyped transmission;
    and no mesh files next to it."""
    with open(os.path.join(ROOT, "urdf", "lirl15.urdf"), encoding="utf-8") as stream:
        body = re.sub(r"\A<\?xml[^>]*\?>\s*", "", stream.read())
    extras = ('  <gazebo reference="link_1"><material>Gazebo/Grey</material></gazebo>\n'
              '  <transmission name="joint_1_trans"><joint name="joint_1"/></transmission>\n')
    text = ('\ufeff<?xml version="1.0" encoding="UTF-8"?>\n'
            '<!-- | written out by xacro from lirl15.urdf.xacro | -->\n'
            + body.replace("</robot>", extras + "</robot>"))
    path = tmp_path / "lirl15_published.urdf"
    path.write_text(text, encoding="utf-8")
    status, out, err = check(capsys, "--dh", os.path.join(ROOT, "config", "lirl15_dh.yaml"),
                             "--urdf", str(path), "--samples", "200")
    assert (status, err) == (0, []), out
    assert "all 7 frames agree within 1e-09" in out
    assert f"warning: {path}: transmission 'joint_1_trans' has no type {SKIPPED}" in out


def test_dq_fk_check_with_a_table_warns_about_meshes_unless_they_are_required(tmp_path, capsys):
    with open(os.path.join(ROOT, "urdf", "lirl15.urdf"), encoding="utf-8") as stream:
        text = stream.read().replace("package://lirl15/", "package://no_such_description/")
    path = tmp_path / "lirl15_elsewhere.urdf"
    path.write_text(text, encoding="utf-8")
    table = os.path.join(ROOT, "config", "lirl15_dh.yaml")
    status, out, err = check(capsys, "--dh", table, "--urdf", str(path), "--samples", "50")
    assert (status, err) == (0, [])
    assert out[-2] == "all 7 frames agree within 1e-09"
    assert out[-1].startswith(f"warning: {path}: mesh files do not exist: link 'base_link': "
                              f"package://no_such_description/meshes/visual/base_link.dae; ")
    assert out[-1].endswith("; and 11 more (14 in all) (--require-meshes makes this an error)")
    status, out, err = check(capsys, "--dh", table, "--urdf", str(path), "--require-meshes")
    assert status == 2 and out == [] and len(err) == 1
    assert err[0].endswith("; and 11 more (14 in all)")


def refusal_of(text):
    with pytest.raises(InputError) as caught:
        KinematicTree.from_urdf_string(text, source="r.urdf")
    return str(caught.value)


def test_a_floating_joint_inside_the_robot_is_not_told_to_remove_the_robot():
    """Issue 21, point 13: a floating joint below the arm was told to
    "remove the joint and the links above it", which is the whole arm."""
    arm = ('<robot name="r"><link name="base"/><link name="hand"/><link name="part"/>'
           '<joint name="wrist" type="revolute"><parent link="base"/><child link="hand"/>'
           '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
           '<joint name="grasp" type="floating"><parent link="hand"/><child link="part"/>'
           '</joint></robot>')
    message = refusal_of(arm)
    assert message.startswith("r.urdf: joint 'grasp': type 'floating' is not supported: ")
    assert "the links above it" not in message
    assert ("describe the links from 'part' down as a robot of their own (without the "
            "joint) and publish 'hand' -> 'part' from the node that knows that pose") in message
    # at the root, the parent link is all that is above it
    assert "remove the joint and the links above it and publish 'world' -> 'base_link'" in \
        refusal_of(open(path_of("floating_joint")).read())


def test_a_mimic_of_a_missing_joint_says_what_to_do():
    """Issue 21, point 13: the missing-mimic refusal gave no "what to do"."""
    message = refusal_of(open(path_of("mimic_missing_target")).read())
    assert message.endswith("which is not a joint of this URDF; name the joint it follows "
                            "in <mimic joint=...>, add that joint, or remove the <mimic> "
                            "element (then 'right_finger_joint' is a joint of its own)")
