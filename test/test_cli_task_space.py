"""dq-fk ik and dq-fk jacobian as a user runs them, judged by the matrix oracle."""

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
LIRL15_URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
BRANCHY = os.path.join(ROOT, "test", "urdf", "branchy.urdf")


def dq_fk(*args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(ROOT, "src")] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, "-m", "dq_fk", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=120)


def tool(q):
    return chain_matrices(LIRL15_ROWS, q)[-1]


@pytest.mark.parametrize("model", [("--dh", LIRL15), ("--urdf", LIRL15_URDF)])
def test_ik_json_gives_joint_values_that_the_oracle_puts_at_the_pose(model):
    q = np.radians([20, 35, -10, 40, 50, -30])
    m = tool(q)
    # the quaternion (w, x, y, z) of m, checked by the oracle's own formula
    w = math.sqrt(1 + np.trace(m[:3, :3])) / 2
    quaternion = [w, (m[2, 1] - m[1, 2]) / (4 * w), (m[0, 2] - m[2, 0]) / (4 * w),
                  (m[1, 0] - m[0, 1]) / (4 * w)]
    np.testing.assert_allclose(matrix_of_pose((0, 0, 0), quaternion[1:] + quaternion[:1]),
                               np.block([[m[:3, :3], np.zeros((3, 1))], [0, 0, 0, 1]]),
                               atol=1e-12)
    result = dq_fk("ik", *model, "--pose", *m[:3, 3], *quaternion, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["status"] == "converged" and data["success"] is True
    assert data["link"] == ("tool" if model[0] == "--dh" else "tool0")
    reached = tool(np.array(data["q"]))
    assert np.linalg.norm(reached[:3, 3] - m[:3, 3]) <= 1e-9
    assert np.linalg.norm(reached[:3, :3] - m[:3, :3]) <= 1e-8
    np.testing.assert_allclose(data["reached"]["position"], m[:3, 3], atol=1e-9)
    assert data["position_error"] <= 1e-9 and data["rotation_error"] <= 1e-9


def test_ik_text_with_rpy_in_degrees_and_a_seed():
    # tool pointing straight down over (0.9, -0.3, 0.35), as pick_and_place.yaml
    result = dq_fk("ik", "--dh", LIRL15, "--pose", 0.9, -0.3, 0.35, "--rpy", 180, 0, 0,
                   "--deg", "--seed", -18, 35, 22, 0, 32, -18)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith(f"lirl15 ({LIRL15}), tool: converged: position error")
    degrees = [float(v) for v in lines[2].split(":")[1].split()]
    np.testing.assert_allclose(degrees, [-18.4349, 35.2448, 22.3382, 0, 32.4170, -18.4349],
                               atol=1e-4)
    reached = tool(np.radians(degrees))
    np.testing.assert_allclose(reached[:3, 3], [0.9, -0.3, 0.35], atol=1e-5)
    np.testing.assert_allclose(reached[:3, :3], np.diag([1, -1, -1]), atol=1e-5)
    assert "-0.0000" not in result.stdout


def test_ik_of_an_unreachable_pose_exits_1_with_the_closest_pose():
    result = dq_fk("ik", "--dh", LIRL15, "--pose", 3, 0, 0, 1, 0, 0, 0, "--json")
    assert result.returncode == 1, result.stderr
    data = json.loads(result.stdout)
    assert data["status"] == "unreachable" and data["success"] is False
    reached = tool(np.array(data["q"]))
    assert math.isclose(data["position_error"], np.linalg.norm(reached[:3, 3] - [3, 0, 0]),
                        abs_tol=1e-9)
    np.testing.assert_allclose(data["reached"]["position"], reached[:3, 3], atol=1e-9)


def test_jacobian_json_has_the_layout_the_issue_gives():
    # all joints at zero: joint_1 turns about the base z axis, so its column
    # is v = z x t = (-t_y, t_x, 0), w = (0, 0, 1) at the oracle's tool point t
    result = dq_fk("jacobian", "--dh", LIRL15, "--q", 0, 0, 0, 0, 0.5, 0, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    jacobian = np.array(data["jacobian"])
    assert jacobian.shape == (6, 6) and np.array(data["pose_jacobian"]).shape == (8, 6)
    t = tool([0, 0, 0, 0, 0.5, 0])[:3, 3]
    np.testing.assert_allclose(jacobian[:, 0], [-t[1], t[0], 0, 0, 0, 1], atol=1e-12)
    singular_values = np.linalg.svd(jacobian, compute_uv=False)
    assert math.isclose(data["manipulability"], np.prod(singular_values), rel_tol=1e-9)
    assert math.isclose(data["smallest_singular_value"], singular_values[-1], rel_tol=1e-9)
    # in the tool frame: R^T of both halves
    tool_frame = dq_fk("jacobian", "--dh", LIRL15, "--q", 0, 0, 0, 0, 0.5, 0, "--json",
                       "--frame", "tool")
    rotation = tool([0, 0, 0, 0, 0.5, 0])[:3, :3]
    in_tool = np.array(json.loads(tool_frame.stdout)["jacobian"])
    np.testing.assert_allclose(in_tool, np.vstack([rotation.T @ jacobian[:3],
                                                   rotation.T @ jacobian[3:]]), atol=1e-12)


def test_limit_warnings_speak_the_units_the_values_came_in():
    """As dq-fk fk: a joint given in degrees is warned about in degrees."""
    result = dq_fk("jacobian", "--dh", LIRL15, "--q", 400, 30, -45, 0, 60, 0, "--deg")
    assert result.returncode == 0, result.stderr
    lo, hi = math.degrees(-2.967), math.degrees(2.967)
    assert (f"dq-fk: warning: joint 'joint_1' at 400 deg is outside its limits "
            f"[{lo:.6g}, {hi:.6g}] deg") in result.stderr.splitlines(), result.stderr
    result = dq_fk("jacobian", "--dh", LIRL15, "--q", 7, 0.5, -0.8, 0, 1, 0)
    assert ("dq-fk: warning: joint 'joint_1' at 7 rad is outside its limits "
            "[-2.967, 2.967] rad") in result.stderr.splitlines(), result.stderr


def test_jacobian_text_warns_near_a_singularity_and_of_a_urdf_link():
    result = dq_fk("jacobian", "--dh", LIRL15, "--q", 0, 30, -45, 0, 0, 0, "--deg")
    assert result.returncode == 0, result.stderr
    assert "dq-fk: warning: near a singularity: the smallest singular value" in result.stderr
    assert "  vx " in result.stdout and "  wz " in result.stdout
    assert "manipulability (Yoshikawa)" in result.stdout
    clear = dq_fk("jacobian", "--dh", LIRL15, "--q", 0, 30, -45, 0, 60, 0, "--deg")
    assert clear.stderr == ""
    branchy = dq_fk("jacobian", "--urdf", BRANCHY, "--link", "left_tool",
                    "--q", 0.1, 0.2, 0.3, 0.4, 0.5, 0.01, "--json")
    assert branchy.returncode == 0, branchy.stderr
    data = json.loads(branchy.stdout)
    assert data["link"] == "left_tool"
    columns = dict(zip(data["joints"], np.array(data["jacobian"]).T))
    assert not np.any(columns["right_shoulder"]) and not np.any(columns["finger_a_joint"])


@pytest.mark.parametrize("args, message", [
    (["ik", "--dh", LIRL15, "--pose", 1, 2, 3], "--pose: expected x y z (m) qw qx qy qz"),
    (["ik", "--dh", LIRL15, "--pose", 1, 0, 0, 2, 0, 0, 0],
     "--pose: target quaternion: not a unit quaternion"),
    (["ik", "--dh", LIRL15, "--pose", 1, 0, 0, 1, 0, 0, 0, "--seed", 0, 0],
     "--seed: " + LIRL15 + " has 6 joints"),
    (["ik", "--dh", LIRL15, "--urdf", LIRL15_URDF, "--pose", 1, 0, 0, 1, 0, 0, 0],
     "give --dh or --urdf, one of them"),
    (["jacobian", "--dh", LIRL15, "--link", "tool0", "--q", 0, 0, 0, 0, 0, 0],
     "--link: names a URDF link, so needs --urdf"),
    (["jacobian", "--urdf", BRANCHY, "--q", 0, 0, 0, 0, 0, 0], "leaf links"),
    (["jacobian", "--urdf", LIRL15_URDF, "--link", "hand", "--q", 0, 0, 0, 0, 0, 0],
     "no link 'hand'"),
    (["jacobian", "--dh", LIRL15, "--q", 0, 0, 0, 0, 0], "--q: " + LIRL15 + " has 6 joints"),
])
def test_bad_arguments_exit_2_with_one_line(args, message):
    result = dq_fk(*args)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr.startswith("dq-fk: error: ") and message in result.stderr
    assert result.stderr.count("\n") == 1


def strict_json(text):
    """JSON as the standard has it: Infinity and NaN are not JSON."""
    def refuse(constant):
        raise AssertionError(f"not JSON: {constant}")
    return json.loads(text, parse_constant=refuse)


# Issue 21, points 3, 4 and 5: far targets printed nan, a pose that was not
# the FK of q, and Infinity in --json, with numpy's RuntimeWarnings on
# stderr; a joint value of 1e308 printed as +inf degrees, exit 0; the norm
# of a quaternion that is not unit was misreported (1 + |norm - 1|).
@pytest.mark.parametrize("args, message", [
    (["ik", "--dh", LIRL15, "--pose", 1e16, 0, 0, "--rpy", 180, 0, 0, "--deg"],
     "--pose: target position: 1e+16 m from the base, beyond 1e+09 m (a wrong unit?)"),
    (["ik", "--dh", LIRL15, "--pose", -1e308, 0, 0, "--rpy", 180, 0, 0, "--json"],
     "--pose: target position: 1e+308 m from the base, beyond 1e+09 m"),
    (["ik", "--urdf", LIRL15_URDF, "--pose", 0, 3e9, 0, 1, 0, 0, 0],
     "--pose: target position: 3e+09 m from the base"),
    (["jacobian", "--dh", LIRL15, "--q", 1e308, 0, 0, 0, 0, 0],
     "--q: joint_1 at 1e+308 rad is beyond 1e+09 rad or m (a wrong unit?)"),
    (["jacobian", "--dh", LIRL15, "--q", 0, 1e300, 0, 0, 0, 0, "--deg"],
     "--q: joint_2 at 1e+300 deg is beyond"),
    (["ik", "--dh", LIRL15, "--pose", 1, 0, 0, 1, 0, 0, 0, "--seed", 1e308, 0, 0, 0, 0, 0],
     "--seed: joint_1 at 1e+308 rad is beyond"),
    (["ik", "--dh", LIRL15, "--pose", 1, 0, 1, 0, 0, 0, 0],
     "--pose: target quaternion: not a unit quaternion (norm 0)"),
    (["ik", "--dh", LIRL15, "--pose", 1, 0, 1, 0, 0.7071, 0, 0.7071],
     "--pose: target quaternion: not a unit quaternion (norm 0.99999041)"),
])
def test_far_targets_huge_joint_values_and_bad_norms_exit_2_with_one_line(args, message):
    result = dq_fk(*args)
    assert (result.returncode, result.stdout) == (2, "")
    assert result.stderr == f"dq-fk: error: {message}\n" or \
        result.stderr.startswith(f"dq-fk: error: {message}"), result.stderr
    assert result.stderr.count("\n") == 1   # no RuntimeWarning either


def test_a_large_but_finite_joint_value_prints_finite():
    result = dq_fk("jacobian", "--dh", LIRL15, "--q", 1e6, 0, 0, 0, 0.5, 0, "--json")
    assert result.returncode == 0, result.stderr
    data = strict_json(result.stdout)
    assert data["q"][0] == 1e6
    text = dq_fk("jacobian", "--dh", LIRL15, "--q", 1e6, 0, 0, 0, 0.5, 0)
    assert "inf" not in text.stdout and "nan" not in text.stdout
    assert "+57295779.5131" in text.stdout   # 1e6 rad in degrees


def test_ik_json_of_a_far_unreachable_target_is_json_and_the_fk_of_q():
    result = dq_fk("ik", "--dh", LIRL15, "--pose", 5e8, 0, 0, 1, 0, 0, 0, "--json")
    assert result.returncode == 1, result.stderr
    assert result.stderr == ""
    data = strict_json(result.stdout)
    assert data["status"] == "unreachable"
    reached = tool(np.array(data["q"]))
    np.testing.assert_allclose(data["reached"]["position"], reached[:3, 3], atol=1e-9)
    assert math.isclose(data["position_error"], np.linalg.norm(reached[:3, 3] - [5e8, 0, 0]),
                        rel_tol=1e-12)
