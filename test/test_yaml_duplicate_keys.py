"""A key given twice in a YAML mapping is an error naming the key and both lines.

PyYAML keeps the last of two equal keys without a word, so a DH row with
``d`` written twice lost the first value. Every YAML file the package reads
(DH tables, trajectories) goes through ``description.files.read_yaml``.
"""

import os
import subprocess
import sys

import pytest

import dq_fk
from dq_fk import InputError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WAVE = os.path.join(ROOT, "config", "trajectories", "wave.yaml")

ROW = ("{name: j, type: revolute, theta_offset: 0, d: 0.3, a: 0.2, alpha: 0, "
       "lower: -1, upper: 1%s}")
TABLE = """\
robot: r
convention: standard
units: {length: m, angle: rad}
joints:
  - %s
named_configurations:
  zero: [0]
"""


def write(tmp_path, text, name="table.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def refusal(load, path):
    with pytest.raises(InputError) as caught:
        load(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(f"{path}: "), message
    return message[len(path) + 2:]


def test_a_key_twice_in_one_flow_mapping_names_the_line_and_both_columns(tmp_path):
    path = write(tmp_path, TABLE % (ROW % ", d: 0.5"))
    line = (TABLE % (ROW % ", d: 0.5")).splitlines()[4]
    first, second = line.index("d: 0.3") + 1, line.index("d: 0.5") + 1
    assert refusal(dq_fk.load_dh_table, path) == \
        f"key 'd' given twice, on line 5 (columns {first} and {second})"


def test_a_key_twice_in_a_block_mapping_names_both_lines(tmp_path):
    text = TABLE % (ROW % "") + "robot: s\n"
    path = write(tmp_path, text)
    assert refusal(dq_fk.load_dh_table, path) == "key 'robot' given twice, at lines 1 and 8"
    text = TABLE % (ROW % "") + "  zero: [0.5]\n"   # a named configuration twice
    assert refusal(dq_fk.load_dh_table, write(tmp_path, text)) == \
        "key 'zero' given twice, at lines 7 and 8"


def test_the_command_says_it_in_one_line(tmp_path):
    path = write(tmp_path, TABLE % (ROW % ", alpha: 0.1"))
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    result = subprocess.run([sys.executable, "-m", "dq_fk", "fk", "--dh", path, "--q", "0"],
                            env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.startswith(f"dq-fk: error: {path}: key 'alpha' given twice, on line 5 (")
    assert len(result.stderr.splitlines()) == 1


def test_trajectories_refuse_a_key_twice(tmp_path):
    robot = dq_fk.DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    with open(WAVE, encoding="utf-8") as stream:
        lines = stream.read().splitlines()
    number = next(i for i, l in enumerate(lines) if "time_from_start: 2.0" in l)
    lines[number] = lines[number].replace("time_from_start: 2.0,", "time_from_start: 2.0, "
                                          "time_from_start: 2.5,")
    path = write(tmp_path, "\n".join(lines) + "\n", "wave.yaml")
    message = refusal(lambda p: dq_fk.JointTrajectory.from_file(p, robot.joints), path)
    assert message.startswith(f"key 'time_from_start' given twice, on line {number + 1} (")
    lines.insert(5, "units: {angle: rad, length: m}")          # a second top-level units
    path = write(tmp_path, "\n".join(lines) + "\n", "wave2.yaml")
    message = refusal(lambda p: dq_fk.JointTrajectory.from_file(p, robot.joints), path)
    assert message == "key 'units' given twice, at lines 6 and 7"


def test_merged_keys_may_still_be_overridden(tmp_path):
    """YAML's ``<<`` merge: the mapping's own keys win over merged ones;
    that is not a key given twice."""
    # (the table's free-form "description" field holds the anchored row)
    text = TABLE.replace("joints:\n  - %s", "description: &row " + (ROW % "") +
                         "\njoints:\n  - {<<: *row, d: 0.4}")
    chain = dq_fk.load_dh_table(write(tmp_path, text))
    assert chain.joints[0].d == 0.4 and chain.joints[0].a == 0.2


def test_python_tags_are_still_refused(tmp_path):
    path = write(tmp_path, "!!python/object/apply:os.system ['true']\n")
    message = refusal(dq_fk.load_dh_table, path)
    assert "python/object" in message
