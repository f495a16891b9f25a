"""The dq-fk command as a user runs it: output values, JSON, exit codes."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from oracle import LIRL15_ROWS, chain_matrices, matrix_of_pose

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15 = os.path.join(ROOT, "config", "lirl15_dh.yaml")


def dq_fk(*args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, "-m", "dq_fk", *args], env=env,
                          capture_output=True, text=True, timeout=60)


def test_json_pose_matches_the_matrix_oracle():
    q = [10, -20, 30, -40, 50, -60]
    result = dq_fk("fk", "--dh", LIRL15, "--q", *map(str, q), "--deg", "--json", "--all")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    frames = chain_matrices(LIRL15_ROWS, np.radians(q))
    assert [p["frame"] for p in data["poses"]][-1] == "tool"
    assert len(data["poses"]) == 7
    for pose, m in zip(data["poses"], frames + [frames[-1]]):
        np.testing.assert_allclose(pose["position"], m[:3, 3], atol=1e-12)
        w, x, y, z = pose["quaternion_wxyz"]
        assert pose["quaternion_xyzw"] == [x, y, z, w]
        rotation = matrix_of_pose((0, 0, 0), pose["quaternion_xyzw"])[:3, :3]
        np.testing.assert_allclose(rotation, m[:3, :3], atol=1e-12)
        roll, pitch, yaw = pose["rpy"]
        # the same angles modulo a turn (an angle at -180 degrees is given as +180)
        assert abs(math.remainder(math.atan2(m[2, 1], m[2, 2]) - roll, math.tau)) <= 1e-9
        assert abs(math.remainder(math.atan2(m[1, 0], m[0, 0]) - yaw, math.tau)) <= 1e-9
        np.testing.assert_allclose(math.asin(-m[2, 0]), pitch, atol=1e-9)
        assert -math.pi < roll <= math.pi + 1e-5 and -math.pi < yaw <= math.pi + 1e-5
        np.testing.assert_allclose(pose["rpy_deg"], np.degrees(pose["rpy"]))


def test_text_output_of_a_named_configuration():
    result = dq_fk("fk", "--dh", LIRL15, "--named", "zero")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    position = [line for line in lines if "position (m)" in line][0]
    np.testing.assert_allclose([float(v) for v in position.split()[2:]],
                               [0.91, 0.0, 1.17], atol=1e-6)
    assert any("(x,y,z,w)" in line and "(ROS)" in line for line in lines)
    assert any(line.strip().startswith("rpy (deg)") for line in lines)


@pytest.mark.parametrize("args, expected", [
    (["fk", "--dh", LIRL15, "--q", "1", "2"], "lirl15 has 6 joints"),
    (["fk", "--dh", LIRL15, "--q", "1", "2", "x", "4", "5", "6"], "not a number: 'x'"),
    (["fk", "--dh", LIRL15, "--q", "nan", "2", "3", "4", "5", "6"], "not finite: 'nan'"),
    (["fk", "--dh", "/no/such.yaml", "--q", "0"], "/no/such.yaml: cannot read"),
    (["fk", "--dh", LIRL15, "--named", "nowhere"], "no named configuration 'nowhere'"),
    (["fk", "--dh", LIRL15], "one of the arguments --q --named is required"),
    (["nonsense"], "invalid choice"),
])
def test_bad_input_is_one_line_and_exit_2(args, expected):
    result = dq_fk(*args)
    assert result.returncode == 2
    assert result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert expected in result.stderr
    assert "Traceback" not in result.stderr


def test_bad_yaml_field_is_named_on_the_command_line(tmp_path):
    table = tmp_path / "bad.yaml"
    table.write_text(open(LIRL15).read().replace("a: 0.610", "a: long"))
    result = dq_fk("fk", "--dh", str(table), "--named", "zero")
    assert result.returncode == 2
    assert f"{table}: joints[1] (joint_2).a: expected a number" in result.stderr
