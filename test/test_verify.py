"""``verify``: programs made to break each check at a known time, and found there.

The oracles share no code with the checks: collisions by FCL called here on
the link meshes placed by the test's own DH matrices (``CellOracle``,
sampled every millisecond or finer), limits by the closed forms of the
quintic time law and by finite differences of the trajectory as played.
"""

import math
import os

import numpy as np
import pytest
import yaml

from collision_oracle import CELL, ROOT, CellOracle, LINKS, link_frames, transformed

from dq_fk import JointTrajectory, Scene
from dq_fk.description.joint_limits_file import read_joint_limits
from dq_fk.verification import verify

fcl = pytest.importorskip("fcl")

LIMITS = os.path.join(ROOT, "config", "lirl15_joint_limits.yaml")
BLOCKED = os.path.join(ROOT, "config", "scenes", "lirl15_cell_blocked.yaml")
FIXTURE = os.path.join(ROOT, "meshes", "scene", "fixture.stl")
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")
JOINTS = [f"joint_{i}" for i in range(1, 7)]
SAMPLING = 1e-3          # s: the resolution a time must be found to


def _program(tmp_path, segments, name="program.yaml", **top):
    document = {"joint_names": JOINTS, "units": {"angle": "deg", "length": "m"},
                "segments": segments, **top}
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document))
    return str(path)


def _first_contact(oracle, trajectory, model, times, pairs):
    """The first of ``times`` at which FCL finds one of ``pairs`` colliding."""
    oracle.pairs = list(pairs)
    for t in times:
        q = trajectory.sample_joints(model.tree.commanded_joints, t)[0]
        oracle.place(link_frames(q)[0])
        hit = oracle.colliding()
        if hit:
            return t, hit
    return None, set()


@pytest.mark.parametrize("name,loop", [("pick_and_place_program.yaml", False),
                                       ("pick_and_place_optimal.yaml", False),
                                       ("pick_and_place.yaml", False),
                                       ("circle_program.yaml", True),
                                       ("wave.yaml", False)])
def test_the_shipped_programs_are_clean_in_the_cell(model, name, loop):
    limits = read_joint_limits(LIMITS, model.tree.commanded_joints)
    trajectory = JointTrajectory.from_file(os.path.join(TRAJECTORIES, name),
                                           model.tree.commanded_joints, model=model.tree,
                                           limits=limits)
    report = verify(trajectory, model, CELL, limits, loop=loop)
    assert report.ok, report.text()
    assert report.clearance.clearance > 0.0


def test_the_circle_program_played_once_starts_at_speed_from_rest(model):
    # interpolation: linear, made to loop: from rest its first knot is at speed
    report = verify(os.path.join(TRAJECTORIES, "circle_program.yaml"), model, CELL, LIMITS)
    steps = [v for v in report.violations if v.step is not None]
    assert sorted({round(v.time, 9) for v in steps}) == [0.0, 8.0]
    assert all(v.kind == "acceleration" and math.isinf(v.value) for v in steps)


def test_a_post_in_the_carry_path_is_hit_when_fcl_says(model, meshes):
    report = verify(os.path.join(TRAJECTORIES, "pick_and_place_program.yaml"), model,
                    BLOCKED, LIMITS)
    assert not report.ok
    with_post = [c for c in report.contacts if "post" in c.pair]
    first = min(with_post, key=lambda c: c.start)
    assert report.segment_at(first.start) == "segments[6] (move_linear)"
    trajectory = JointTrajectory.from_file(os.path.join(TRAJECTORIES,
                                                        "pick_and_place_program.yaml"),
                                           model.tree.commanded_joints, model=model.tree)
    oracle = CellOracle(meshes, FIXTURE, BLOCKED)
    times = np.arange(5.0, 7.5, SAMPLING)
    hit_at, hit = _first_contact(oracle, trajectory, model, times,
                                 [(link, "post") for link in LINKS])
    # the links reach the post first (the part, carried below tool0, follows)
    assert hit_at is not None
    assert hit_at - 2 * SAMPLING <= first.start <= hit_at + SAMPLING
    assert first.pair[0] in {a for a, _ in hit}


def test_the_wrist_folded_onto_link_2_is_found_when_fcl_says(model, meshes, tmp_path):
    oracle = CellOracle(meshes, FIXTURE)
    pairs = [("link_2", "link_4"), ("link_2", "link_5"), ("link_2", "link_6")]
    oracle.pairs = pairs
    # joint_3 to its limit folds the forearm and the wrist onto the upper arm
    end = [0, 30, 85, 0, 90, 0]
    oracle.place(link_frames(np.radians(end))[0])
    assert oracle.colliding(), "the folded wrist must hit link_2"
    path = _program(tmp_path, [{"move_joint": {"positions": [0, 0, 0, 0, 90, 0]}},
                               {"move_joint": {"positions": end, "duration": 3.0}}])
    report = verify(path, model, limits=LIMITS)
    trajectory = JointTrajectory.from_file(path, model.tree.commanded_joints, model=model.tree)
    hit_at, hit = _first_contact(oracle, trajectory, model, np.arange(0.0, 3.0, SAMPLING),
                                 pairs)
    found = [c for c in report.contacts if tuple(sorted(c.pair)) in pairs]
    assert found, report.text()
    first = min(found, key=lambda c: c.start)
    assert hit_at - 2 * SAMPLING <= first.start <= hit_at + SAMPLING
    assert tuple(sorted(first.pair)) in hit


def test_a_line_past_the_wrist_singularity_breaks_the_wrists_speed(model, tmp_path):
    # the tool points along +x, 4 cm above where the wrist is straight
    # (joint_5 = 0 at q = 0 puts tool0 at (0.91, 0, 1.17)): crossing y = 0
    # joints 4 and 6 turn half a turn; by symmetry fastest at the middle
    path = _program(tmp_path, [
        {"move_joint": {"positions": [-20, 0, 0, 0, 20, 0]}},
        {"move_linear": {"position": [0.91, -0.3, 1.21], "rpy": [0, 90, 0], "duration": 1.0}},
        {"move_linear": {"position": [0.91, 0.3, 1.21], "duration": 2.0}}])
    report = verify(path, model, limits=LIMITS)
    fast = {v.joint: v for v in report.violations if v.kind == "velocity"}
    assert set(fast) == {"joint_4", "joint_6"}
    trajectory = JointTrajectory.from_file(path, model.tree.commanded_joints, model=model.tree)
    h = 1e-5
    for joint, v in fast.items():
        i = JOINTS.index(joint)
        assert report.segment_at(v.time) == "segments[2] (move_linear)"
        assert v.time == pytest.approx(2.0, abs=SAMPLING)
        ahead, behind = (trajectory.sample(2.0 + s)[0][i] for s in (h, -h))
        assert v.value == pytest.approx((ahead - behind) / (2 * h), rel=1e-3)
        assert abs(v.value) > v.limit > 0 or abs(v.value) > -v.limit > 0
    segment = next(s for s in report.segments if s.label == "segments[2] (move_linear)")
    assert segment.near_singularity
    assert segment.singular_time == pytest.approx(2.0, abs=0.02)


def test_a_short_segment_breaks_the_acceleration_limit_where_the_time_law_peaks(model, tmp_path):
    delta, duration = 0.3, 0.4          # rad, s: 1.41 rad/s at most, under 2.0
    path = _program(tmp_path, [{"move_joint": {"positions": [0, 0, 0, 0, 90, 0]}},
                               {"wait": {"duration": 1.0}},
                               {"move_joint": {"positions": [math.degrees(delta), 0, 0, 0,
                                                             90, 0], "duration": duration}}])
    report = verify(path, model, limits=LIMITS)
    kinds = {(v.kind, v.joint) for v in report.violations}
    assert ("velocity", "joint_1") not in kinds
    hard = [v for v in report.violations if v.kind == "acceleration"]
    assert [v.joint for v in hard] == ["joint_1", "joint_1"]   # speeding up, slowing down
    # s'' = 60 u - 180 u^2 + 120 u^3 peaks at u = 1/2 - sqrt(3)/6, 10 sqrt(3)/3;
    # the program is played as a cubic spline through knots 10 ms apart
    # (its acceleration is linear between them): there, to a knot and 1 %
    knots = 1 / 100
    u = 0.5 - math.sqrt(3) / 6
    assert hard[0].time == pytest.approx(1.0 + u * duration, abs=knots / 2 + SAMPLING)
    assert hard[1].time == pytest.approx(1.0 + (1 - u) * duration, abs=knots / 2 + SAMPLING)
    peak = 10 * math.sqrt(3) / 3 * delta / duration ** 2
    assert hard[0].value == pytest.approx(peak, rel=1e-2)
    assert hard[1].value == pytest.approx(-peak, rel=1e-2)
    assert all(report.segment_at(v.time) == "segments[2] (move_joint)" for v in hard)


def test_a_graze_between_100_hz_samples_is_missed_by_them_and_found(model, meshes, tmp_path):
    # joint_1 turns the arm fast; a 3 mm sphere stands where the point of
    # link_6 farthest from the axis passes, 0.3 mm inside its path, at t =
    # 0.5025 s (joint_6 turned 45 degrees: an edge leads, not a flat face)
    turn, duration, graze = 80.0, 1.0, 0.5025
    q_at = lambda t: np.radians([-turn / 2 + turn * _quintic(t / duration), 0, 0, 0, 90, 45])
    vertices = meshes["link_6"][0]
    moved = transformed(link_frames(q_at(graze))[0, 6], vertices)
    tip = moved[np.argmax(np.hypot(moved[:, 0], moved[:, 1]))]
    outward = np.array([tip[0], tip[1], 0.0]) / np.hypot(tip[0], tip[1])
    radius, depth = 0.003, 0.0003
    centre = tip + outward * (radius - depth)
    scene = tmp_path / "graze.yaml"
    scene.write_text(yaml.safe_dump({"units": {"length": "m", "angle": "deg"}, "objects": [
        {"name": "pin", "sphere": {"radius": radius}, "position": centre.tolist()}]}))
    path = _program(tmp_path, [{"move_joint": {"positions": [-turn / 2, 0, 0, 0, 90, 45]}},
                               {"move_joint": {"positions": [turn / 2, 0, 0, 0, 90, 45],
                                               "duration": duration}}])
    oracle = CellOracle(meshes, FIXTURE, str(scene))
    pairs = [(link, "pin") for link in LINKS]
    trajectory = JointTrajectory.from_file(path, model.tree.commanded_joints, model=model.tree)
    at_100_hz, _ = _first_contact(oracle, trajectory, model, np.arange(0.0, duration, 0.01),
                                  pairs)
    assert at_100_hz is None, "100 Hz samples must miss the graze"
    fine, hit = _first_contact(oracle, trajectory, model, np.arange(0.5, 0.51, 1e-5), pairs)
    assert hit == {("link_6", "pin")}
    report = verify(path, model, str(scene))
    (contact,) = report.contacts
    assert contact.pair == ("link_6", "pin")
    assert fine - SAMPLING <= contact.start <= fine + 1e-4
    assert 0.5 < contact.start <= contact.end < 0.51


def _quintic(u):
    return u ** 3 * (10 - 15 * u + 6 * u * u)


def test_the_same_report_from_a_loaded_trajectory_and_a_scene_object(model):
    path = os.path.join(TRAJECTORIES, "pick_and_place.yaml")
    trajectory = JointTrajectory.from_file(path, model.tree.commanded_joints)
    by_object = verify(trajectory, model, Scene.from_file(CELL), LIMITS)
    by_file = verify(path, model, CELL, LIMITS)
    assert by_object.as_dict()["clearance"] == by_file.as_dict()["clearance"]
    assert by_object.ok and by_file.ok


def test_a_jerk_limit_is_broken_where_the_quintic_starts_and_ends(model, tmp_path):
    # the third derivative of the quintic law, 60 - 360 u + 360 u^2: 60
    # delta / T^3 at both ends, -30 delta / T^3 at the middle
    delta, duration = 0.5, 1.0
    limits = tmp_path / "limits.yaml"
    limits.write_text(yaml.safe_dump({"joint_limits": {"joint_2": {
        "has_jerk_limits": True, "max_jerk": 10.0}}}))
    path = _program(tmp_path, [{"move_joint": {"positions": [0, 0, 0, 0, 90, 0]}},
                               {"move_joint": {"positions": [0, math.degrees(delta), 0, 0,
                                                             90, 0], "duration": duration}}])
    report = verify(path, model, limits=str(limits))
    jerks = [v for v in report.violations if v.kind == "jerk"]
    assert [v.joint for v in jerks] == ["joint_2"] * 3
    # (the program plays cubics through knots 10 ms apart: a jerk each)
    assert [v.time for v in jerks] == pytest.approx([0.0, 0.5, 1.0], abs=0.01 + SAMPLING)
    # a cubic's jerk is constant: each knot interval's is the law's mean over
    # it, at the ends of the segment 60 - 180 h + 120 h^2 (h = 0.01 / T)
    h = 0.01 / duration
    end = (60 - 180 * h + 120 * h * h) * delta / duration ** 3
    assert [v.value for v in jerks] == pytest.approx(
        [end, -30 * delta / duration ** 3, end], rel=1e-3)
    assert report.violations == jerks
