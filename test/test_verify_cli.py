"""``dq-fk verify`` as a user runs it: exit status 0, 1 and 2, the table,
the JSON, the plot, and one clear line for each kind of bad input.

What the checks find is tested against oracles in test_verify.py; here the
command's contract: the default limits file beside the model, the same
answers by ``--urdf`` and by ``--dh``, and every bad file named.
"""

import json
import math
import os

import numpy as np
import pytest
import yaml

from collision_oracle import CELL, ROOT

from dq_fk.cli import main

pytest.importorskip("fcl")

URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
DH = os.path.join(ROOT, "config", "lirl15_dh.yaml")
LIMITS = os.path.join(ROOT, "config", "lirl15_joint_limits.yaml")
BLOCKED = os.path.join(ROOT, "config", "scenes", "lirl15_cell_blocked.yaml")
PROGRAM = os.path.join(ROOT, "config", "trajectories", "pick_and_place_program.yaml")
WAYPOINTS = os.path.join(ROOT, "config", "trajectories", "pick_and_place.yaml")


def run(capsys, *argv):
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_a_clean_program_exits_0_with_its_table(capsys):
    status, out, err = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--scene", CELL)
    assert status == 0 and not err
    assert "segments[6] (move_linear)" in out
    assert "cycle time 12.500 s" in out
    assert out.rstrip().endswith("ok: no collision, every limit kept")


def test_the_json_says_where_the_limits_came_from_and_the_least_clearance(capsys):
    status, out, _ = run(capsys, "verify", WAYPOINTS, "--urdf", URDF, "--scene", CELL,
                         "--json")
    assert status == 0
    record = json.loads(out)
    assert record["ok"] is True
    # config/lirl15_joint_limits.yaml, found from urdf/ in ../config
    assert os.path.samefile(record["limits_from"]["acceleration"], LIMITS)
    assert record["limits_from"]["position"] == "the model"
    least = record["clearance"]
    assert 0.0 < least["distance"] < 0.05 and len(least["pair"]) == 2
    assert sum(s["duration"] for s in record["segments"]) == pytest.approx(record["duration"])
    assert record["checks"]["exact"] > 0


def test_the_post_in_the_carry_path_exits_1_naming_the_segment(capsys):
    status, out, _ = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--scene", BLOCKED,
                         "--json")
    assert status == 1
    record = json.loads(out)
    assert record["ok"] is False
    hits = [c for c in record["collisions"] if "post" in c["pair"]]
    assert hits and {c["segment"] for c in hits} == {"segments[6] (move_linear)"}
    assert all(c["depth"] >= 0 and c["start"] <= c["end"] for c in hits)
    assert record["clearance"]["distance"] < 0


def test_the_dh_table_gives_what_the_urdf_gives(capsys):
    _, by_urdf, _ = run(capsys, "verify", WAYPOINTS, "--urdf", URDF, "--scene", CELL,
                        "--limits", LIMITS, "--json")
    _, by_dh, _ = run(capsys, "verify", WAYPOINTS, "--dh", DH, "--scene", CELL,
                      "--limits", LIMITS, "--json")
    a, b = json.loads(by_urdf), json.loads(by_dh)
    assert a["ok"] == b["ok"] is True
    assert a["clearance"]["pair"] == b["clearance"]["pair"]
    assert a["clearance"]["distance"] == pytest.approx(b["clearance"]["distance"], abs=1e-6)


def test_the_plot_is_written_and_not_overwritten_without_force(capsys, tmp_path):
    output = tmp_path / "verify.png"
    status, out, _ = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--scene", BLOCKED,
                         "--plot", str(output))
    assert status == 1 and f"wrote {output}" in out
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    status, _, err = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--plot", str(output))
    assert status == 2 and "--force" in err


def _limits(tmp_path, **joint_1):
    entry = {"has_velocity_limits": True, "max_velocity": 2.0,
             "has_acceleration_limits": True, "max_acceleration": 5.0}
    entry.update(joint_1)
    path = tmp_path / "limits.yaml"
    path.write_text(yaml.safe_dump({"joint_limits": {"joint_1": entry}}))
    return str(path)


@pytest.mark.parametrize("change,expected", [
    ({"max_velocity": -1.0}, "joint_limits.joint_1.max_velocity: -1.0 is not positive"),
    ({"max_acceleration": math.nan}, "joint_limits.joint_1.max_acceleration: nan is not finite"),
    ({"has_velocity_limits": "yes"}, "joint_limits.joint_1.has_velocity_limits: expected "
                                     "true or false"),
    ({"max_speed": 1.0}, "joint_limits.joint_1: unknown field(s) max_speed"),
])
def test_a_bad_limits_file_is_one_line_naming_the_field(capsys, tmp_path, change, expected):
    path = _limits(tmp_path, **change)
    status, out, err = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--limits", path)
    assert status == 2 and not out
    assert err.count("\n") == 1 and path in err and expected in err, err


def test_limits_of_a_joint_the_robot_has_not(capsys, tmp_path):
    path = tmp_path / "limits.yaml"
    path.write_text(yaml.safe_dump({"joint_limits": {"elbow": {
        "has_velocity_limits": True, "max_velocity": 1.0}}}))
    status, _, err = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--limits", str(path))
    assert status == 2
    assert "elbow: not a joint of the robot (it has joint_1, joint_2" in err


def test_a_scene_that_does_not_fit_the_robot(capsys, tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text(yaml.safe_dump({"units": {"length": "m", "angle": "deg"}, "objects": [{"name": "lamp", "sphere": {"radius": 0.1},
                                                  "frame": "gripper"}]}))
    status, _, err = run(capsys, "verify", WAYPOINTS, "--urdf", URDF, "--scene", str(scene))
    assert status == 2
    assert "object 'lamp': in the frame of link 'gripper', which the robot 'lirl15' " \
           "does not have" in err


def test_a_program_that_carries_what_the_scene_has_not(capsys, tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text(yaml.safe_dump({"units": {"length": "m", "angle": "deg"}, "objects": [
        {"name": "lamp", "sphere": {"radius": 0.1}, "position": [2, 2, 2]}]}))
    status, _, err = run(capsys, "verify", PROGRAM, "--urdf", URDF, "--scene", str(scene))
    assert status == 2
    assert "segments[4] (attach)" in err and "no object 'part' (the scene has: lamp)" in err


def test_a_program_of_another_robot(capsys, tmp_path):
    program = tmp_path / "other.yaml"
    program.write_text(yaml.safe_dump({"joint_names": ["shoulder", "elbow"],
                                       "units": {"angle": "rad", "length": "m"}, "waypoints": [
        {"time_from_start": 0.0, "positions": [0.0, 0.0]},
        {"time_from_start": 1.0, "positions": [0.1, 0.2]}]}))
    status, _, err = run(capsys, "verify", str(program), "--urdf", URDF)
    assert status == 2 and str(program) in err and "shoulder" in err, err


def _red_pixels(path):
    from matplotlib import image
    rgb = (image.imread(path)[:, :, :3] * 255).round()
    # matplotlib's tab:red, (214, 39, 40), as the path's points are drawn
    return int(np.sum(np.all(np.abs(rgb - (214, 39, 40)) <= 6, axis=2)))


def test_plot_colours_the_path_red_where_verify_finds_the_post(capsys, tmp_path):
    blocked, clean = tmp_path / "blocked.png", tmp_path / "clean.png"
    for scene, output in ((BLOCKED, blocked), (CELL, clean)):
        status, _, err = run(capsys, "plot", "--dh", DH, "-t", PROGRAM, "--scene", scene,
                             "-o", str(output))
        assert status == 0 and not err
    # the end marker is red too, in both: the path's red points are the difference
    assert _red_pixels(blocked) > _red_pixels(clean) + 50
