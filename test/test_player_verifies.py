"""The trajectory player verifies its program at load, given a scene.

Against a master of its own, the player as ``rosrun`` starts it: with the
post in the carry path it refuses the pick-and-place program (exit 2, one
line naming the collision's segment and time) and publishes nothing; with
``_allow_violations:=true`` it warns and plays; in the clean cell it plays
and its latched ``~planned_path`` is the tool's path, red only where the
blocked cell's post stands. The oracle of the path: the test's own DH
matrices put the tool at the program's joint values.
"""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from oracle import LIRL15_ROWS, dh_matrix
from ros_graph import log_text, ros_master, wait_until

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, "urdf", "lirl15.urdf")
SRDF = os.path.join(ROOT, "urdf", "lirl15.srdf")
PROGRAM = os.path.join(ROOT, "config", "trajectories", "pick_and_place_program.yaml")
CELL = os.path.join(ROOT, "config", "scenes", "lirl15_cell.yaml")
BLOCKED = os.path.join(ROOT, "config", "scenes", "lirl15_cell_blocked.yaml")
POST_XY = (0.6, 0.25)      # the blocked cell's post, as its file writes it
RED = (1.0, 0.0, 0.0)
LISTENER = textwrap.dedent("""\
    import json, sys
    import rospy
    from visualization_msgs.msg import Marker
    rospy.init_node("listener", disable_signals=True)
    m = rospy.wait_for_message("/trajectory_player/planned_path", Marker, timeout=60)
    print(json.dumps({"frame": m.header.frame_id, "type": m.type,
                      "points": [[p.x, p.y, p.z] for p in m.points],
                      "colors": [[c.r, c.g, c.b] for c in m.colors]}), flush=True)
    """)


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    with ros_master(tmp_path_factory.mktemp("player_verifies")) as (env, children):
        for name, path in (("/robot_description", URDF),
                           ("/robot_description_semantic", SRDF)):
            subprocess.run(["rosparam", "set", "-t", path, name], env=env, check=True,
                           timeout=60)
        yield env, children


def _player(children, name, *params):
    return children.start(name, ["rosrun", "lirl15", "trajectory_player",
                                 f"_trajectory:={PROGRAM}", "_subscribers:=0",
                                 "__name:=trajectory_player", *params])


def _planned_path(env, tmp_path):
    script = tmp_path / "listener.py"
    script.write_text(LISTENER)
    out = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                         text=True, timeout=120, check=True).stdout
    return json.loads(out)


def test_the_post_in_the_carry_path_is_refused_with_its_segment(ros):
    env, children = ros
    player = _player(children, "refused", f"_scene:={BLOCKED}")
    wait_until(lambda: player.poll() is not None, "the player to refuse", 120)
    assert player.poll() == 2
    lines = [line for line in log_text(player.log_path).splitlines() if "refused" in line]
    assert len(lines) == 1, log_text(player.log_path)
    assert "COLLISION" in lines[0] and "(segments[6] (move_linear))" in lines[0]
    assert "_allow_violations:=true" in lines[0]


def test_allowed_it_warns_plays_and_draws_red_at_the_post(ros, tmp_path):
    env, children = ros
    player = _player(children, "allowed", f"_scene:={BLOCKED}", "_allow_violations:=true")
    wait_until(lambda: "verified in" in log_text(player.log_path)
               or player.poll() is not None, "the player to verify", 120)
    assert player.poll() is None, log_text(player.log_path)
    assert "COLLISION" in log_text(player.log_path)
    path = _planned_path(env, tmp_path)
    red = np.array([p for p, c in zip(path["points"], path["colors"])
                    if tuple(c) == RED])
    assert len(red)
    assert np.all(np.hypot(red[:, 0] - POST_XY[0], red[:, 1] - POST_XY[1]) < 0.3)


def test_in_the_cell_it_plays_and_the_path_is_the_tool_s(ros, tmp_path):
    env, children = ros
    player = _player(children, "clean", f"_scene:={CELL}")
    wait_until(lambda: "verified in" in log_text(player.log_path)
               or player.poll() is not None, "the player to verify", 120)
    assert player.poll() is None, log_text(player.log_path)
    assert "ok, least clearance" in log_text(player.log_path)
    path = _planned_path(env, tmp_path)
    assert path["frame"] == "base_link" and path["type"] == 4    # LINE_STRIP
    assert RED not in {tuple(c) for c in path["colors"]}
    points = np.array(path["points"])
    # the pick (0.9, -0.3, 0.10) and the place (0.3, 0.8, 0.10), tool0 down
    for target in ((0.9, -0.3, 0.10), (0.3, 0.8, 0.10)):
        assert np.min(np.linalg.norm(points - target, axis=1)) < 1e-3
    home = np.eye(4)
    for (kind, offset, d, a, alpha), q in zip(LIRL15_ROWS, np.radians([0, 0, 0, 0, 90, 0])):
        home = home @ dh_matrix(q + offset, d, a, alpha)
    assert points[0] == pytest.approx(home[:3, 3], abs=1e-9)
