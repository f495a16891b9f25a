"""dq-fk fk: a warning per joint outside its limits, and an error, never a nan,
when the pose overflows.

The node warns about joint states outside the limits and never publishes a
transform that is not finite; dq-fk fk printed both without a word (a
prismatic value of 1e308 printed +nan and exited 0, and --json wrote NaN,
which is not JSON).
"""

import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from oracle import LIRL15_ROWS, chain_matrices

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15 = os.path.join(ROOT, "config", "lirl15_dh.yaml")
# joint_1..joint_6 limits in config/lirl15_dh.yaml (rad)
LIMITS = [(-2.967, 2.967), (-1.745, 2.705), (-2.618, 1.484), (-3.316, 3.316),
          (-2.182, 2.182), (-6.283, 6.283)]

SLIDER = """\
robot: slider
convention: standard
units: {length: m, angle: rad}
joints:
  - {name: turn, type: revolute, theta_offset: 0, d: 0.3, a: 0.2, alpha: pi/2, lower: -3, upper: 3}
  - {name: slide, type: prismatic, theta_offset: 0, d: 0.1, a: 0, alpha: 0, lower: 0, upper: 0.5}
"""
ROWS = [("revolute", 0.0, 0.3, 0.2, math.pi / 2), ("prismatic", 0.0, 0.1, 0.0, 0.0)]


def dq_fk(*args):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    return subprocess.run([sys.executable, "-m", "dq_fk", *args], env=env,
                          capture_output=True, text=True, timeout=60)


@pytest.fixture
def slider(tmp_path):
    path = tmp_path / "slider.yaml"
    path.write_text(SLIDER)
    return str(path)


def lirl15_with_prismatic(tmp_path, *names):
    """LIRL15's table with the joints ``names`` made prismatic."""
    with open(LIRL15, encoding="utf-8") as stream:
        table = stream.read()
    for name in names:
        assert table.count(f"{name}, type: revolute") == 1
        table = table.replace(f"{name}, type: revolute", f"{name}, type: prismatic")
    path = tmp_path / "sliding.yaml"
    path.write_text(table)
    return str(path)


@pytest.fixture
def sliding_wrist(tmp_path):
    """LIRL15 with joint_6 prismatic."""
    return lirl15_with_prismatic(tmp_path, "joint_6")


@pytest.fixture
def sliding_pair(tmp_path):
    """LIRL15 with joints 2 and 3 prismatic: their axes are parallel (alpha_2
    = 0), so two values of 1e308 put the tool 2e308 m out, past the floats."""
    return lirl15_with_prismatic(tmp_path, "joint_2", "joint_3")


def test_each_joint_outside_its_limits_gets_one_warning_line():
    q = [3.0, 0.0, -2.7, 0.0, 2.2, -7.0]        # joints 1, 3, 5, 6 outside
    result = dq_fk("fk", "--dh", LIRL15, "--q", *map(str, q), "--json")
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    outside = [i for i, (v, (lo, hi)) in enumerate(zip(q, LIMITS)) if not lo <= v <= hi]
    assert len(lines) == len(outside) == 4, result.stderr
    for line, i in zip(lines, outside):
        lo, hi = LIMITS[i]
        assert line == (f"dq-fk: warning: joint 'joint_{i + 1}' at {q[i]:.6g} rad is "
                        f"outside its limits [{lo:.6g}, {hi:.6g}] rad"), line
    # the pose is still given: the robot is where the values say
    pose = json.loads(result.stdout)["poses"][-1]
    np.testing.assert_allclose(pose["position"],
                               chain_matrices(LIRL15_ROWS, q)[-1][:3, 3], atol=1e-12)


def test_warnings_speak_the_units_the_values_came_in(slider):
    result = dq_fk("fk", "--dh", slider, "--q", "200", "0.75", "--deg")
    assert result.returncode == 0, result.stderr
    assert result.stderr.splitlines() == [
        "dq-fk: warning: joint 'turn' at 200 deg is outside its limits "
        f"[{math.degrees(-3):.6g}, {math.degrees(3):.6g}] deg",
        "dq-fk: warning: joint 'slide' at 0.75 m is outside its limits [0, 0.5] m"]


def test_values_within_the_limits_give_no_warning(slider):
    for args in (["--q", "0", "0"], ["--q", "-3", "0.5"], ["--q", "171.8", "0", "--deg"]):
        result = dq_fk("fk", "--dh", slider, *args)
        assert result.returncode == 0 and result.stderr == "", (args, result.stderr)
    result = dq_fk("fk", "--dh", LIRL15, "--named", "reach")
    assert result.returncode == 0 and result.stderr == ""


@pytest.mark.parametrize("value", ["1e308", "-1e308", "1.7976931348623157e308"])
@pytest.mark.parametrize("extra", [[], ["--json"], ["--all"], ["--all", "--json"]])
def test_an_overflowing_pose_is_an_error_never_a_nan(sliding_pair, value, extra):
    result = dq_fk("fk", "--dh", sliding_pair, "--q", "0.3", value, value, "0", "0", "0",
                   *extra)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert result.stdout == ""
    assert "nan" not in result.stderr.lower()
    error = result.stderr.splitlines()[-1]
    assert re.fullmatch(r"dq-fk: error: --q: the pose of the .+ overflows \(not finite\): "
                        r"prismatic joint 'joint_[23]' at -?1(\.\d+)?e\+308 m is too far out",
                        error), error


@pytest.mark.parametrize("value", [1e308, -1e308, 1.7976931348623157e308])
def test_a_tool_pose_near_the_float_limit_is_printed(sliding_wrist, value):
    """1e308 m along the last axis leaves the tool position finite, and the
    tool pose (``fk``, the one ``dq-fk fk`` prints) is computed without
    intermediate values past it."""
    result = dq_fk("fk", "--dh", sliding_wrist, "--q", "0.3", "0", "0", "0", "0",
                   repr(value), "--json")
    assert result.returncode == 0, result.stderr
    pose = json.loads(result.stdout)["poses"][-1]
    expected = chain_matrices(LIRL15_ROWS[:5] + [("prismatic",) + LIRL15_ROWS[5][1:]],
                              [0.3, 0, 0, 0, 0, value])[-1][:3, 3]
    assert np.all(np.isfinite(pose["position"]))
    np.testing.assert_allclose(pose["position"], expected, rtol=1e-12, atol=1e-12 * abs(value))


def test_a_large_but_finite_pose_is_printed(slider):
    """1e200 m overflows nothing: printed, checked against the matrices."""
    result = dq_fk("fk", "--dh", slider, "--q", "0.3", "1e200", "--json")
    assert result.returncode == 0, result.stderr
    pose = json.loads(result.stdout)["poses"][-1]
    expected = chain_matrices(ROWS, [0.3, 1e200])[-1][:3, 3]
    np.testing.assert_allclose(pose["position"], expected, atol=1e-12 * 1e200)


def test_negative_values_with_an_exponent_are_values(slider):
    """argparse took "-1e-3" for an option."""
    result = dq_fk("fk", "--dh", slider, "--q", "-1e-3", "2.5E-1", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["q"] == [-1e-3, 0.25]
