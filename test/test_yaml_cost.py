"""What a YAML file within the size cap may cost to read or refuse.

Issue 21, point 7: a 2 MiB program, within the 2 MiB cap, took 29 s and
742 MB to refuse (PyYAML's own parser, then inverse kinematics up to the
knot budget), and a refusal could print a 4 KB line. Now a YAML file holds
at most ``MAX_YAML_NODES`` values and ``MAX_YAML_DEPTH`` levels, checked
by libyaml's event parser before anything is built; a program's knots are
counted before any inverse kinematics; a message lists a few of many names.
(Times and memory are measured, not asserted: see the issue's report.)
"""

import os

import pytest

from dq_fk import DHChain, InputError, JointTrajectory
from dq_fk.description import files
from dq_fk.kinematics import tool_model

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15 = DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
HEADER = ("joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]\n"
          "units: {angle: deg, length: m}\n")
HOME = "  - move_joint: {positions: [0, 0, 0, 0, 90, 0]}\n"


def refusal(path):
    with pytest.raises(InputError) as caught:
        JointTrajectory.from_file(str(path), LIRL15.joints, model=LIRL15)
    return str(caught.value)


def test_a_file_of_too_many_values_is_refused_before_it_is_built(tmp_path, monkeypatch):
    waits = "  - wait: {duration: 1}\n" * (files.MAX_YAML_NODES // 4)
    path = tmp_path / "waits.yaml"
    path.write_text(HEADER + "segments:\n" + HOME + waits)
    assert os.path.getsize(path) < 2 * files.MIB   # within the size cap

    def never(*_args, **_kwargs):
        raise AssertionError("the document was built")
    monkeypatch.setattr(files.yaml, "load", never)
    assert refusal(path) == (f"{path}: too large: over 300,000 values, the most a YAML "
                             f"trajectory (write a longer one as CSV) may hold")


def test_a_file_at_the_node_cap_loads(tmp_path):
    # 6 + 2 values in the header, 12 a waypoint
    waypoints = "".join(f"  - {{time_from_start: {k}, positions: [0, 0, 0, 0, 0, 0]}}\n"
                        for k in range((files.MAX_YAML_NODES - 20) // 12))
    path = tmp_path / "long.yaml"
    path.write_text(HEADER + "waypoints:\n" + waypoints)
    trajectory = JointTrajectory.from_file(str(path), LIRL15.joints)
    assert len(trajectory.times) == (files.MAX_YAML_NODES - 20) // 12


@pytest.mark.parametrize("text", ["[" * 100_000 + "]" * 100_000,
                                  "a: " + "{b: " * 100_000 + "1" + "}" * 100_000],
                         ids=["lists", "mappings"])
def test_deep_nesting_is_refused_without_building_it(tmp_path, text):
    path = tmp_path / "deep.yaml"
    path.write_text(text)
    assert refusal(path) == f"{path}: YAML error: nested too deeply (over 64 levels)"


def test_a_program_past_the_knot_budget_is_refused_before_any_inverse_kinematics(
        tmp_path, monkeypatch):
    calls = []
    ik = tool_model.ToolModel.ik
    monkeypatch.setattr(tool_model.ToolModel, "ik",
                        lambda self, *a, **k: calls.append(1) or ik(self, *a, **k))
    moves = ("  - move_linear: {position: [0.9, -0.3, 0.10], rpy: [180, 0, 0], speed: 0.1}\n"
             "  - move_linear: {position: [0.9, -0.3, 0.35], duration: 3}\n") * 60
    path = tmp_path / "long.yaml"
    path.write_text(HEADER + "segments:\n" + HOME + moves)
    message = refusal(path)
    assert "the program needs more than 30000 knots" in message, message
    assert message.startswith(f"{path}: segments[")
    assert calls == []


def test_a_refusal_lists_a_few_of_many_names(tmp_path):
    fields = "".join(f"  field_{k:04d}_{'x' * 60}: 1\n" for k in range(1000))
    path = tmp_path / "fields.yaml"
    path.write_text(HEADER + "waypoints: []\n" + fields.replace("  field", "field"))
    message = refusal(path)
    assert "unknown field(s) field_0000_" in message and "(1000 in all)" in message
    assert len(message) < 1000, len(message)
    names = ", ".join(f"joint_{k}" for k in range(7, 2000))
    path.write_text(f"joint_names: [{names}]\nunits: {{angle: deg, length: m}}\n"
                    f"waypoints: [{{time_from_start: 0, positions: [0]}}]\n")
    message = refusal(path)
    assert "unknown joint(s) joint_7, joint_8" in message and "(1993 in all)" in message
    assert len(message) < 1000, len(message)
