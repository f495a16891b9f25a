"""URDF kinematic trees in dual quaternions against a 4x4 matrix oracle."""

import os

import numpy as np
import pytest

from dq_fk import InputError
from dq_fk import KinematicTree
from oracle import matrix_of_dq
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BRANCHY = os.path.join(HERE, "urdf", "branchy.urdf")
TOL = 1e-12


def random_q(tree, count, seed):
    low = np.where(np.isfinite(tree.lower_limits), tree.lower_limits, -4.0)
    high = np.where(np.isfinite(tree.upper_limits), tree.upper_limits, 4.0)
    return np.random.default_rng(seed).uniform(low, high, (count, len(tree.joint_names)))


@pytest.mark.parametrize("path", [BRANCHY, os.path.join(ROOT, "urdf", "lirl15.urdf")])
def test_every_link_matches_the_matrix_oracle(path):
    text = open(path).read()
    tree, oracle = KinematicTree.from_file(path), MatrixURDF(text)
    q = random_q(tree, 300, seed=9)
    batch = tree.fk(q)
    assert batch.shape == (300, len(tree.link_names), 8)
    for k in range(len(q)):
        expected = oracle.link_poses(dict(zip(tree.joint_names, q[k])))
        single = tree.fk(q[k])
        for i, link in enumerate(tree.link_names):
            np.testing.assert_allclose(matrix_of_dq(batch[k, i]), expected[link], atol=TOL)
            np.testing.assert_allclose(matrix_of_dq(single[i]), expected[link], atol=TOL)


def test_branchy_has_the_joint_types_and_mimic_chain():
    tree = KinematicTree.from_file(BRANCHY)
    assert tree.root == "world"
    assert tree.joint_names == ["lift_joint", "torso_joint", "left_shoulder",
                                "left_elbow", "right_shoulder", "finger_a_joint"]
    assert "finger_b_joint" in tree.movable_joint_names
    assert "finger_c_joint" in tree.movable_joint_names
    q = np.zeros(6)
    q[5] = 0.03
    movable = dict(zip(tree.movable_joint_names, tree.movable_positions(q)))
    assert movable["finger_b_joint"] == pytest.approx(-0.03, abs=1e-15)
    assert movable["finger_c_joint"] == pytest.approx(5 * -0.03 + 0.1, abs=1e-15)


def test_joint_transforms_are_origin_times_motion():
    text = open(BRANCHY).read()
    tree, oracle = KinematicTree.from_file(BRANCHY), MatrixURDF(text)
    by_name = {j["name"]: j for j in oracle.joints}
    movable = tree.movable_positions(random_q(tree, 50, seed=4))
    transforms = tree.joint_transforms(movable)
    for k in range(len(movable)):
        single = tree.joint_transforms(movable[k])
        for i, name in enumerate(tree.movable_joint_names):
            expected = oracle.joint_matrix(by_name[name], movable[k, i])
            np.testing.assert_allclose(matrix_of_dq(transforms[k, i]), expected, atol=TOL)
            np.testing.assert_allclose(matrix_of_dq(single[i]), expected, atol=TOL)
    fixed = dict((j.name, dq) for j, dq in tree.fixed_transforms())
    np.testing.assert_allclose(matrix_of_dq(fixed["camera_joint"]),
                               by_name["camera_joint"]["origin"], atol=TOL)


LINKS = '<link name="a"/><link name="b"/><link name="c"/>'


def joint(name, parent, child, kind="fixed", extra=""):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/>{extra}</joint>')


@pytest.mark.parametrize("body, expected", [
    (LINKS + joint("j1", "a", "b"), "more than one root link: a, c"),
    (LINKS + joint("j1", "a", "b") + joint("j2", "b", "c") + joint("j3", "c", "b"),
     "link 'b' is the child of two joints: 'j1' and 'j3'"),
    ('<link name="r"/>' + LINKS + joint("j1", "a", "b") + joint("j2", "b", "c")
     + joint("j3", "c", "a"), "cycle through links a, b, c"),
    (LINKS + joint("j1", "a", "b") + joint("j2", "b", "nowhere"),
     "joint 'j2' names child link 'nowhere', which does not exist"),
    (LINKS + joint("j1", "a", "b", "floating") + joint("j2", "b", "c"),
     "joint 'j1': type 'floating' is not supported"),
    (LINKS + joint("j1", "a", "b", "planar") + joint("j2", "b", "c"),
     "joint 'j1': type 'planar' is not supported"),
    (LINKS + joint("j1", "a", "b", "revolute") + joint("j2", "b", "c"),
     "joint 'j1': revolute joint has no <limit>"),
    (LINKS + joint("j1", "a", "b", "continuous", '<axis xyz="0 0 0"/>') + joint("j2", "b", "c"),
     r"joint 'j1': axis \[0.0, 0.0, 0.0\] has no direction"),
    (LINKS + joint("j1", "a", "b", "continuous", '<mimic joint="j2"/>')
     + joint("j2", "b", "c", "continuous", '<mimic joint="j1"/>'),
     "mimic joints form a cycle: j1 -> j2 -> j1"),
    (LINKS + joint("j1", "a", "b", "continuous", '<mimic joint="j2"/>') + joint("j2", "b", "c"),
     "joint 'j1' mimics 'j2', which is not a movable joint"),
    ('<link name="a"/><link name="a"/>', "link names repeat: a"),
    (LINKS + joint("j1", "a", "b", "fixed", '<origin xyz="1 2"/>') + joint("j2", "b", "c"),
     r"joint 'j1': <origin> xyz: expected 3 numbers, got '1 2'"),
])
def test_bad_trees_name_the_element(body, expected):
    with pytest.raises(InputError, match=expected) as error:
        KinematicTree.from_urdf_string(f'<robot name="x">{body}</robot>', source="t.urdf")
    assert str(error.value).startswith("t.urdf: ")


def test_unparsable_and_missing_files(tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(InputError, match="broken.urdf: not a valid URDF"):
        KinematicTree.from_file(str(broken))
    with pytest.raises(InputError, match="nope.urdf: cannot read"):
        KinematicTree.from_file(str(tmp_path / "nope.urdf"))


def test_missing_mesh_is_named(tmp_path):
    path = tmp_path / "meshy.urdf"
    path.write_text('<robot name="m"><link name="a"><visual><geometry>'
                    '<mesh filename="package://lirl15/meshes/visual/nothing.dae"/>'
                    '</geometry></visual></link></robot>')
    assert KinematicTree.from_file(str(path)).link_names == ["a"]
    with pytest.raises(InputError, match="mesh files do not exist: link 'a': "
                                         "package://lirl15/meshes/visual/nothing.dae"):
        KinematicTree.from_urdf_string(path.read_text(), source=str(path),
                                       mesh_search_from=[ROOT])


def test_bad_configurations_name_the_joint():
    tree = KinematicTree.from_file(BRANCHY)
    with pytest.raises(InputError, match="expected 6 joint values"):
        tree.fk([0.0] * 5)
    with pytest.raises(InputError, match="joint 'left_elbow' is NaN or Inf"):
        tree.fk([0, 0, 0, float("inf"), 0, 0])


def test_a_tree_of_fixed_joints_only_single_and_batch():
    text = ('<robot name="x"><link name="a"/><link name="b"/><joint name="f" type="fixed">'
            '<parent link="a"/><child link="b"/><origin xyz="1 2 3" rpy="0 0 0.5"/></joint>'
            '</robot>')
    tree = KinematicTree.from_urdf_string(text)
    expected = MatrixURDF(text).link_poses({})["b"]
    np.testing.assert_allclose(matrix_of_dq(tree.fk([])[1]), expected, atol=TOL)
    batch = tree.fk(np.zeros((4, 0)))
    assert batch.shape == (4, 2, 8)
    for pose in batch[:, 1]:
        np.testing.assert_allclose(matrix_of_dq(pose), expected, atol=TOL)
