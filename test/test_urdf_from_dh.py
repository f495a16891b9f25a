"""dq-fk urdf and dq-fk check: DH table -> URDF -> dual quaternion tree."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import dq_fk
from dq_fk.description.urdf_from_dh import urdf_from_dh
from dq_fk import KinematicTree
from oracle import matrix_of_dq
from urdf_oracle import MatrixURDF

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LIRL15_DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
LIRL15_URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")

MIXED = """\
robot: mixed
convention: {convention}
units: {{length: m, angle: rad}}
base: {{xyz: [0.1, -0.2, 0.3], rpy: [0.2, 0.1, -0.4]}}
tool: {{xyz: [0, 0.01, 0.15], rpy: [pi, 0, pi/2]}}
joints:
  - {{name: swing, type: revolute, theta_offset: 0.3, d: 0.4, a: 0.1, alpha: -pi/2, lower: -3, upper: 3}}
  - {{name: slide, type: prismatic, theta_offset: -pi/2, d: 0.2, a: 0.0, alpha: pi/2, lower: 0, upper: 0.5}}
  - {{name: tilt, type: revolute, theta_offset: 0, d: 0, a: 0.35, alpha: 0.7, lower: -2, upper: 2}}
"""


def dq_fk_command(*args, cwd=ROOT):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    return subprocess.run([sys.executable, "-m", "dq_fk", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def tables(tmp_path):
    yield LIRL15_DH
    yield os.path.join(ROOT, "config", "ur5_dh.yaml")
    for convention in ("standard", "modified"):
        path = tmp_path / f"mixed_{convention}.yaml"
        path.write_text(MIXED.format(convention=convention))
        yield str(path)


def test_round_trip_equals_the_dh_chain_at_1000_configurations(tmp_path):
    for table in tables(tmp_path):
        chain = dq_fk.load_dh_table(table)
        text = urdf_from_dh(chain, table)
        tree = KinematicTree.from_urdf_string(text, source=table)
        q = np.random.default_rng(1).uniform(chain.lower_limits, chain.upper_limits,
                                             (1000, chain.dof))
        links = tree.fk(q)
        frames = chain.fk_all(q)
        tool = chain.fk(q)
        root = tree.link_index("base" if "base" in tree.link_names else "base_link")
        assert root == 0
        for i in range(chain.dof):
            got = links[:, tree.link_index(f"link_{i + 1}")]
            assert np.all(dq_fk.dq_equal(got, frames[:, i], atol=1e-12)), (table, i)
        assert np.all(dq_fk.dq_equal(links[:, tree.link_index("tool0")], tool, atol=1e-12))
        # and the same through the matrix oracle, which reads the XML itself
        oracle = MatrixURDF(text)
        for k in range(0, 1000, 97):
            expected = oracle.link_poses(dict(zip(chain.joint_names, q[k])))
            np.testing.assert_allclose(expected["tool0"], matrix_of_dq(tool[k]), atol=1e-12)


def test_committed_urdf_is_what_the_generator_writes(tmp_path):
    output = tmp_path / "lirl15.urdf"
    result = dq_fk_command("urdf", "--dh", "config/lirl15_dh.yaml", "--meshes",
                           "package://lirl15/meshes", "--output", str(output))
    assert result.returncode == 0, result.stderr
    assert output.read_text() == open(LIRL15_URDF).read()


def test_lirl15_urdf_structure_and_check_urdf():
    tree = KinematicTree.from_file(LIRL15_URDF, check_meshes=True)
    assert tree.root == "base_link"
    assert tree.joint_names == [f"joint_{i}" for i in range(1, 7)]
    for i in range(1, 7):
        assert f"link_{i}" in tree.link_names
    assert "tool0" in tree.link_names
    text = open(LIRL15_URDF).read()
    assert "DH frame i is link_i" in text
    result = subprocess.run(["check_urdf", LIRL15_URDF], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Successfully Parsed XML" in result.stdout


def test_check_passes_on_the_generated_urdf():
    result = dq_fk_command("check", "--dh", "config/lirl15_dh.yaml", "--urdf",
                           "urdf/lirl15.urdf", "--samples", "500")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "all 7 frames agree within 1e-09" in result.stdout


def test_check_names_the_frame_of_a_flipped_joint(tmp_path):
    text = open(LIRL15_URDF).read()
    start = text.index('<joint name="joint_3"')
    end = text.index("</joint>", start)
    flipped = text[:start] + text[start:end].replace('<axis xyz="0 0 1"', '<axis xyz="0 0 -1"') \
        + text[end:]
    assert flipped != text
    wrong = tmp_path / "urdf" / "wrong.urdf"
    wrong.parent.mkdir()
    wrong.write_text(flipped)
    shutil.copytree(os.path.join(ROOT, "meshes"), tmp_path / "meshes")
    shutil.copy(os.path.join(ROOT, "package.xml"), tmp_path / "package.xml")
    result = dq_fk_command("check", "--dh", LIRL15_DH, "--urdf", str(wrong))
    assert result.returncode == 1
    rows = {line.split()[0]: line for line in result.stdout.splitlines()[2:-1]}
    assert "DISAGREES" not in rows["link_1"] and "DISAGREES" not in rows["link_2"]
    assert "DISAGREES" in rows["link_3"]
    assert "first link_3:" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("urdf, expected", [
    ("<robot name='x'><link name='a'>", "not a valid URDF"),
    ("<robot name='x'><link name='a'/><link name='b'/></robot>", "more than one root link: a, b"),
    ("<robot name='x'><link name='base_link'/><joint name='joint_1' type='fixed'>"
     "<parent link='base_link'/><child link='gone'/></joint></robot>",
     "joint 'joint_1' names child link 'gone'"),
    ("<robot name='x'><link name='base_link'/><link name='l'/><joint name='other' type='continuous'>"
     "<parent link='base_link'/><child link='l'/></joint></robot>",
     "the DH table's joints joint_1, joint_2, joint_3, joint_4, joint_5, joint_6 are not"),
])
def test_check_refuses_bad_urdfs_with_exit_2(tmp_path, urdf, expected):
    path = tmp_path / "bad.urdf"
    path.write_text(urdf)
    result = dq_fk_command("check", "--dh", LIRL15_DH, "--urdf", str(path))
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.startswith(f"dq-fk: error: {path}: ")
    assert expected in result.stderr
    assert "Traceback" not in result.stderr


def test_urdf_command_with_a_missing_mesh_leaves_the_output_alone(tmp_path):
    output = tmp_path / "out.urdf"
    output.write_text("previous content")
    result = dq_fk_command("urdf", "--dh", LIRL15_DH, "--meshes",
                           f"file://{tmp_path}/no_meshes", "--output", str(output))
    assert result.returncode == 2
    assert "visual mesh of base_link does not exist" in result.stderr
    assert output.read_text() == "previous content"
    assert sorted(os.listdir(tmp_path)) == ["out.urdf"]


def test_urdf_command_refuses_an_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = dq_fk_command("urdf", "--dh", LIRL15_DH, "--output", str(blocker / "x.urdf"))
    assert result.returncode == 2
    assert "cannot write" in result.stderr
