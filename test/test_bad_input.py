"""Bad DH files and bad joint values: one InputError naming what is wrong."""

import math
import os
import textwrap

import numpy as np
import pytest

import dq_fk
from dq_fk import DHChain, InputError, ModifiedDHChain, load_dh_table

CONFIG = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "config")

GOOD = """\
robot: two
convention: standard
units: {length: m, angle: rad}
joints:
  - {name: a1, type: revolute, theta_offset: 0, d: 0.1, a: 0.2, alpha: pi/2, lower: -pi, upper: pi}
  - {name: a2, type: prismatic, theta_offset: -pi/2, d: 0, a: 0.3, alpha: 0, lower: 0, upper: 0.5}
named_configurations:
  home: [0.5, 0.1]
"""


def write(tmp_path, text, name="table.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


def test_good_file_reads_units_and_pi(tmp_path):
    chain = load_dh_table(write(tmp_path, GOOD))
    assert chain.joint_names == ["a1", "a2"]
    assert chain.joints[0].alpha == pytest.approx(math.pi / 2, abs=0)
    assert chain.joints[1].theta_offset == -math.pi / 2
    np.testing.assert_array_equal(chain.named_configurations["home"], [0.5, 0.1])


def test_degrees_and_millimetres_are_converted(tmp_path):
    text = GOOD.replace("{length: m, angle: rad}", "{length: mm, angle: deg}")
    text = text.replace("alpha: pi/2", "alpha: 90").replace("d: 0.1", "d: 100")
    text = text.replace("theta_offset: -pi/2", "theta_offset: -90")
    text = text.replace("lower: -pi, upper: pi", "lower: -170, upper: 170")
    text = text.replace("lower: 0, upper: 0.5", "lower: 0, upper: 500")
    text = text.replace("home: [0.5, 0.1]", "home: [90, 100]")
    chain = load_dh_table(write(tmp_path, text))
    assert chain.joints[0].alpha == pytest.approx(math.pi / 2, rel=1e-15)
    assert chain.joints[0].d == pytest.approx(0.1, rel=1e-15)
    assert chain.joints[0].upper == pytest.approx(math.radians(170), rel=1e-15)
    assert chain.joints[1].theta_offset == pytest.approx(-math.pi / 2, rel=1e-15)
    assert chain.joints[1].upper == pytest.approx(0.5, rel=1e-15)
    np.testing.assert_allclose(chain.named_configurations["home"], [math.pi / 2, 0.1])


@pytest.mark.parametrize("change, expected", [
    (lambda t: t.replace("convention: standard\n", ""), "convention: missing"),
    (lambda t: t.replace("alpha: pi/2, ", ""), r"joints\[0\].alpha: missing"),
    (lambda t: t.replace("d: 0.1", "d: far"), r"joints\[0\] \(a1\).d: expected a number"),
    (lambda t: t.replace("d: 0.1", "d: pi"), r"joints\[0\] \(a1\).d: expected a number, got 'pi'"),
    (lambda t: t.replace("angle: rad", "angle: deg"),
     r"joints\[0\] \(a1\).alpha: expected a number, got 'pi/2'"),
    (lambda t: t.replace("d: 0.1", "d: .nan"), r"joints\[0\] \(a1\).d: .* not finite"),
    (lambda t: t.replace("d: 0.1", "d: true"), r"joints\[0\] \(a1\).d: expected a number"),
    (lambda t: t.replace("type: prismatic", "type: spherical"),
     r"joints\[1\] \(a2\).type: 'spherical' is not one of revolute, prismatic"),
    (lambda t: t.replace("convention: standard", "convention: craig"),
     "convention: 'craig' is not one of standard, modified"),
    (lambda t: t.replace("angle: rad", "angle: grad"), "units.angle: 'grad'"),
    (lambda t: t.replace("alpha: 0,", "alpah: 0,"), r"joints\[1\]: unknown field\(s\) alpah"),
    (lambda t: t.replace("lower: 0, upper: 0.5", "lower: 1, upper: 0.5"),
     r"joints\[1\] \(a2\).lower: 1 is above upper"),
    (lambda t: t.replace("home: [0.5, 0.1]", "home: [0.5]"),
     "named_configurations.home: expected a list of 2 numbers"),
    (lambda t: t.replace("name: a2", "name: a1"), "joint names repeat: a1"),
    (lambda t: t.split("joints:")[0] + "joints: []\n", "joints: expected a non-empty list"),
    (lambda t: "- just\n- a list\n", "top level: expected a mapping, got list"),
    (lambda t: "", "top level: expected a mapping, got nothing"),
    (lambda t: "joints: [unclosed\n", "YAML error at line"),
])
def test_bad_file_names_file_and_field(tmp_path, change, expected):
    path = write(tmp_path, change(GOOD))
    with pytest.raises(InputError, match=expected) as error:
        load_dh_table(path)
    assert str(error.value).startswith(path)
    assert isinstance(error.value, ValueError)


def test_missing_unreadable_and_binary_files(tmp_path):
    with pytest.raises(InputError, match="nope.yaml: cannot read"):
        load_dh_table(str(tmp_path / "nope.yaml"))
    with pytest.raises(InputError, match="cannot read"):
        load_dh_table(str(tmp_path))
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(InputError, match="binary.yaml"):
        load_dh_table(str(binary))


def test_safe_loader_refuses_python_tags(tmp_path):
    path = write(tmp_path, "!!python/object/apply:os.system ['true']\n")
    with pytest.raises(InputError, match="YAML error"):
        load_dh_table(path)


def test_loader_for_one_convention_refuses_the_other(tmp_path):
    path = write(tmp_path, GOOD.replace("standard", "modified"))
    with pytest.raises(InputError, match="use ModifiedDHChain"):
        DHChain.from_yaml(path)
    assert isinstance(ModifiedDHChain.from_yaml(path), ModifiedDHChain)


@pytest.fixture(scope="module")
def lirl15():
    return DHChain.from_yaml(os.path.join(CONFIG, "lirl15_dh.yaml"))


@pytest.mark.parametrize("q, expected", [
    ([0.0] * 5, r"expected 6 joint values .* got shape \(5,\)"),
    (np.zeros((4, 7)), r"got shape \(4, 7\)"),
    (0.5, r"got shape \(\)"),
    ([0, 0, float("nan"), 0, 0, 0], "joint 'joint_3' is NaN or Inf"),
    (np.array([[0.0] * 6, [0, 0, 0, 0, 0, math.inf]]), "joint 'joint_6' is NaN or Inf"),
    (["a", 0, 0, 0, 0, 0], "expected numbers"),
    ([[0, 1], [2]], "expected numbers"),
])
def test_bad_configurations_name_the_joint(lirl15, q, expected):
    for call in (lirl15.fk, lirl15.fk_all, lirl15.links, lirl15.pose):
        with pytest.raises(InputError, match=expected):
            call(q)


def test_bad_joint_definitions():
    with pytest.raises(InputError, match="joint 'x': type 'ball'"):
        dq_fk.DHJoint("x", "ball", 0, 0, 0, 0)
    with pytest.raises(InputError, match="joint 'x': d is not finite"):
        dq_fk.DHJoint("x", "revolute", 0, math.nan, 0, 0)
    with pytest.raises(InputError, match="base: not a unit dual quaternion"):
        DHChain([dq_fk.DHJoint("x", "revolute", 0, 0, 0, 0)], base=np.ones(8))


def test_exponents_without_a_dot_are_numbers(tmp_path):
    # YAML 1.1 reads 1e-3 as a string; a DH table means a number by it.
    chain = load_dh_table(write(tmp_path, GOOD.replace("d: 0.1", "d: 1e-1")))
    assert chain.joints[0].d == 0.1
