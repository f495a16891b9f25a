"""dq-fk urdf on valid but extreme limits: a URDF when rounding allows one,
else a message about the input, never "internal error".

The generated URDF is checked against its table before it is written. The
check allowed 1e-12 whatever the magnitudes, but a revolute joint at 3e4 rad
carries a rounding of 3e4 * eps, about 7e-12 rad, between two exact
evaluations (Rz(offset + q) against Rz(offset) Rz(q)), so LIRL15 with
joint_2's limits at +-3e4 rad was refused as "internal error, the generated
URDF disagrees", and limits of 1e308 raised a traceback. Now the tolerance
grows with the angles and lengths of the table; where it would pass what
dq-fk check and the node in DH mode accept (1e-9), the input is refused,
naming the joint and what to keep it within.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import dq_fk
from dq_fk.description.urdf_from_dh import generator_tolerance
from oracle import LIRL15_ROWS, chain_matrices
from urdf_oracle import MatrixURDF

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15 = os.path.join(ROOT, "config", "lirl15_dh.yaml")
USABLE = 1e-9     # what dq-fk check (by default) and the node accept


def dq_fk_command(*args):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    return subprocess.run([sys.executable, "-m", "dq_fk", *args], env=env,
                          capture_output=True, text=True, timeout=120)


def table(tmp_path, joint, limit, prismatic=False):
    """LIRL15 with ``joint``'s limits at +-``limit`` (and made prismatic)."""
    with open(LIRL15, encoding="utf-8") as stream:
        lines = stream.read().splitlines()
    number = next(i for i, l in enumerate(lines) if f"name: {joint}," in l)
    row = lines[number]
    head, _, _ = row.partition("lower:")
    lines[number] = head + f"lower: {-limit!r}, upper: {limit!r}}}"
    if prismatic:
        lines[number] = lines[number].replace("type: revolute", "type: prismatic")
    path = tmp_path / f"{joint}_{limit:g}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


@pytest.mark.parametrize("limit", [3e4, 9e4])
def test_limits_of_tens_of_thousands_of_radians_give_an_exact_urdf(tmp_path, limit):
    """joint_2 (theta_offset -pi/2) at +-3e4 and +-9e4 rad: written, and the
    URDF read with matrices equals the DH matrices near the limits within
    1e-9; dq-fk check agrees."""
    path = table(tmp_path, "joint_2", limit)
    output = tmp_path / "out.urdf"
    result = dq_fk_command("urdf", "--dh", path, "-o", str(output))
    assert result.returncode == 0, result.stderr
    model = MatrixURDF(output.read_text())
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = rng.uniform(-1, 1, 6)
        q[1] = rng.choice([-1, 1]) * rng.uniform(0.9, 1.0) * limit
        poses = model.link_poses({f"joint_{i + 1}": v for i, v in enumerate(q)})
        for i, expected in enumerate(chain_matrices(LIRL15_ROWS, q), start=1):
            assert np.abs(poses[f"link_{i}"] - expected).max() <= USABLE, (q, i)
    check = dq_fk_command("check", "--dh", path, "--urdf", str(output))
    assert check.returncode == 0, check.stdout + check.stderr


@pytest.mark.parametrize("joint, limit, prismatic", [
    ("joint_2", 1e5, False), ("joint_2", 1e300, False), ("joint_1", 1e308, False),
    ("joint_6", 1e5, True), ("joint_6", 1e300, True)])
def test_limits_too_large_for_an_exact_urdf_are_refused_naming_the_joint(
        tmp_path, joint, limit, prismatic):
    path = table(tmp_path, joint, limit, prismatic)
    output = tmp_path / "out.urdf"
    output.write_text("old")
    result = dq_fk_command("urdf", "--dh", path, "-o", str(output))
    assert result.returncode == 2, result.stdout + result.stderr
    assert output.read_text() == "old"
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    message = lines[0]
    assert "internal error" not in message
    kind = "a travel of" if prismatic else "an angle of"
    assert message.startswith(f"dq-fk: error: {path}: joint '{joint}': {kind} {limit:.3g} "), message
    assert "more than the 1e-09 that dq-fk check and the transform publisher accept" in message
    assert "; keep " in message


def test_the_tolerance_grows_with_the_magnitudes_from_1e_12(tmp_path):
    lirl15 = dq_fk.load_dh_table(LIRL15)
    assert generator_tolerance(lirl15, LIRL15) == 1e-12
    values = [generator_tolerance(dq_fk.load_dh_table(table(tmp_path, "joint_2", limit)), "t")
              for limit in (1e3, 1e4, 3e4, 9e4)]
    assert values == sorted(values) and values[0] < values[-1] <= USABLE
    # rounding of 3e4 rad, about 3e4 eps, is within it
    assert values[2] >= 3e4 * np.finfo(float).eps * math.pi


def test_limits_of_1e308_everywhere_are_one_line_and_check_samples_within_reach(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text(
        "robot: huge\nconvention: standard\nunits: {length: m, angle: rad}\njoints:\n"
        "  - {name: j1, type: revolute, theta_offset: 0, d: 0.1, a: 0.2, alpha: 0,"
        " lower: -1e308, upper: 1e308}\n"
        "  - {name: j2, type: prismatic, theta_offset: 0, d: 0.1, a: 0.2, alpha: 0,"
        " lower: -1e308, upper: 1e308}\n")
    result = dq_fk_command("urdf", "--dh", str(path), "-o", str(tmp_path / "huge.urdf"))
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1, result.stderr
    assert "Warning" not in result.stderr and "too large" in result.stderr
    # the same limits on the LIRL15 table checked against its sane URDF:
    # sampled within reach, so no overflow and no traceback
    urdf = tmp_path / "lirl15.urdf"
    assert dq_fk_command("urdf", "--dh", LIRL15, "-o", str(urdf)).returncode == 0
    text = open(LIRL15).read()
    for joint in ("joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"):
        start = text.index(f"name: {joint},")
        line_end = text.index("\n", start)
        line = text[start:line_end]
        line = line[:line.index("lower:")] + "lower: -1e308, upper: 1e308}"
        text = text[:start] + line + text[line_end:]
    wide = tmp_path / "wide.yaml"
    wide.write_text(text)
    result = dq_fk_command("check", "--dh", str(wide), "--urdf", str(urdf))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
