"""dq-fk ik --all as a user runs it: every solution, judged by the matrix oracle."""

import json
import os

import numpy as np
import pytest

from oracle import LIRL15_ROWS, chain_matrices, quaternion_of_matrix
from test_cli_task_space import LIRL15, LIRL15_URDF, dq_fk, strict_json

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PANDA = os.path.join(ROOT, "test", "config", "panda_mdh.yaml")
BRANCHY = os.path.join(ROOT, "test", "urdf", "branchy.urdf")


def tool(q):
    return chain_matrices(LIRL15_ROWS, q)[-1]


def test_all_lists_every_solution_with_its_configuration_in_json_and_text():
    q = np.radians([20, 35, -10, 40, 50, -30])
    m = tool(q)
    pose = [*m[:3, 3], *quaternion_of_matrix(m[:3, :3])]
    result = dq_fk("ik", "--dh", LIRL15, "--pose", *pose, "--all", "--json")
    assert result.returncode == 0, result.stderr
    data = strict_json(result.stdout)
    assert data["closed_form"] == "spherical" and data["count"] == len(data["solutions"])
    configurations = set()
    for solution in data["solutions"]:
        reached = tool(np.array(solution["q"]))
        assert np.linalg.norm(reached[:3, 3] - m[:3, 3]) <= 1e-12 + 1e-13
        assert np.linalg.norm(reached[:3, :3] - m[:3, :3]) <= 3e-12
        assert set(solution["configuration"]) == {"shoulder", "elbow", "wrist", "turns"}
        configurations.add(json.dumps(solution["configuration"], sort_keys=True))
    assert len(configurations) == data["count"]       # each solution its own
    assert min(np.abs(np.array(s["q"]) - q).max() for s in data["solutions"]) < 1e-9
    text = dq_fk("ik", "--dh", LIRL15, "--pose", *pose, "--all")
    assert text.returncode == 0
    lines = text.stdout.splitlines()
    assert lines[0].endswith(f"{data['count']} solution(s) within the limits (closed "
                             f"form, spherical wrist)")
    first = data["solutions"][0]["configuration"]
    assert lines[1].startswith(f"1: {first['shoulder']} {first['elbow']} {first['wrist']} "
                               f"turns {first['turns']}")


def test_all_of_a_urdf_arm_lists_the_solutions_of_its_dh_table():
    """LIRL15's URDF, read as a DH table from its joint axes: the same
    solutions and configurations as the table itself, each checked by the
    oracle."""
    q = np.radians([-30, 20, 15, -60, 35, 80])
    m = tool(q)
    pose = [*m[:3, 3], *quaternion_of_matrix(m[:3, :3])]
    listed = [strict_json(dq_fk("ik", *model, "--pose", *pose, "--all", "--json").stdout)
              for model in (["--dh", LIRL15], ["--urdf", LIRL15_URDF])]
    assert listed[1]["closed_form"] == "spherical" and listed[1]["link"] == "tool0"
    key = lambda s: (json.dumps(s["configuration"], sort_keys=True), np.round(s["q"], 9).tolist())  # noqa: E731
    assert sorted(map(key, listed[0]["solutions"])) == sorted(map(key, listed[1]["solutions"]))
    assert listed[1]["count"] >= 4
    for solution in listed[1]["solutions"]:
        reached = tool(np.array(solution["q"]))
        assert np.linalg.norm(reached[:3, 3] - m[:3, 3]) <= 1e-12 + 1e-13


def test_all_of_an_unreachable_pose_lists_none_and_exits_1():
    result = dq_fk("ik", "--dh", LIRL15, "--pose", 5, 0, 0.5, "--rpy", 180, 0, 0, "--deg",
                   "--all")
    assert result.returncode == 1
    assert "0 solution(s) within the limits" in result.stdout


@pytest.mark.parametrize("args, message", [
    (["--dh", PANDA, "--pose", 0.5, 0, 0.5, "--rpy", 180, 0, 0],
     "--all: panda_mdh: 7 joints: the closed form needs six revolute joints"),
    (["--urdf", BRANCHY, "--link", "left_tool", "--pose", 0.5, 0, 0.5, "--rpy", 180, 0, 0],
     "--all: " + BRANCHY + ": link 'left_tool': 4 movable joints from the root"),
    (["--dh", LIRL15, "--pose", 0.5, 0, 0.5, 1, 1, 0, 0],
     "--pose: target quaternion: not a unit quaternion"),
])
def test_all_without_a_closed_form_or_with_bad_input_exits_2_with_one_line(args, message):
    result = dq_fk("ik", *args, "--all")
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.startswith("dq-fk: error: ") and message in result.stderr
    assert result.stderr.count("\n") == 1
