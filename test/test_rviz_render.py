"""dq_fk.render without RViz (configs, the camera's options, GIFs, the tool
path) and dq_fk.system.processes (clean-up)."""

import os
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest

from dq_fk import InputError
from dq_fk.render import camera, command, dependencies, rviz_config, screenshots, video
from dq_fk.system import processes
from dq_fk.system.proc import descendants

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RENDER_RVIZ = os.path.join(ROOT, "rviz", "render.rviz")


def test_render_rviz_is_an_orbit_view_with_every_display_the_options_switch():
    config = rviz_config.load_rviz_config(RENDER_RVIZ)
    view = camera.OrbitView.from_config(config)
    assert view.distance > 0 and len(view.focal) == 3
    names = {d["Name"]: d["Class"] for d in config["Visualization Manager"]["Displays"]}
    assert names[rviz_config.ROBOT_DISPLAY] == "rviz/RobotModel"
    assert names[rviz_config.TF_DISPLAY] == "rviz/TF"
    assert names[rviz_config.MARKER_DISPLAY] == "rviz/Marker"
    marker = next(d for d in config["Visualization Manager"]["Displays"]
                  if d["Name"] == rviz_config.MARKER_DISPLAY)
    assert marker["Marker Topic"] == "/dq_transform_publisher/end_effector_marker"
    assert config["Visualization Manager"]["Global Options"]["Fixed Frame"] == "base_link"
    assert rviz_config.window_size(config) == (640, 480)


def test_configure_sets_camera_size_displays_and_trail(tmp_path):
    base = rviz_config.load_rviz_config(RENDER_RVIZ)
    view = camera.OrbitView(distance=1.5, yaw=-0.2, pitch=0.3, focal=(1, 2, 3),
                                 fov=0.9)
    config = rviz_config.configure(base, view, (320, 200), {"TF": False}, trail=True)
    path = tmp_path / "x.rviz"
    rviz_config.write_rviz_config(config, path)
    again = rviz_config.load_rviz_config(path)
    assert camera.OrbitView.from_config(again) == view
    assert rviz_config.window_size(again) == (320, 200)
    displays = {d["Name"]: d for d in again["Visualization Manager"]["Displays"]}
    assert displays["TF"]["Enabled"] is False
    assert displays["RobotModel"]["Links"]["tool0"]["Show Trail"] is True
    off = rviz_config.configure(base, view, (320, 200), trail=False)
    assert off["Visualization Manager"]["Displays"][1]["Links"]["tool0"]["Show Trail"] is False
    # the base config is left as it was
    assert camera.OrbitView.from_config(base) != view


@pytest.mark.parametrize("change, message", [
    ({"distance": 0.0}, "--distance"), ({"fov": 4.0}, "--fov"),
    ({"pitch": 1.6}, "--pitch"), ({"yaw": float("nan")}, "--yaw"),
])
def test_bad_camera_values_are_refused(change, message):
    view = camera.replace_view(camera.OrbitView(), **change)
    with pytest.raises(InputError, match=message):
        view.check()


def test_a_file_that_is_not_an_orbit_config_is_refused(tmp_path):
    path = tmp_path / "bad.rviz"
    path.write_text("Visualization Manager:\n  Views:\n    Current:\n      Class: rviz/XYOrbit\n")
    with pytest.raises(InputError, match="rviz/Orbit"):
        rviz_config.load_rviz_config(path)
    path.write_text("just: [text")
    with pytest.raises(InputError, match="not an RViz config"):
        rviz_config.load_rviz_config(path)


def test_missing_message_names_programs_and_packages():
    text = dependencies.missing_message([("Xvfb", "xvfb"), ("rviz", "rviz")])
    assert text == ("cannot render, not installed: Xvfb (Debian package xvfb), rviz "
                    "(Debian package rviz); install with: apt-get install rviz xvfb "
                    "(./run setup installs them)")


def test_missing_programs_on_an_empty_path_lists_them_all():
    missing = dependencies.missing_programs(environ={"PATH": "/nonexistent"}, video="mp4")
    names = [name for name, _ in missing]
    for program in ("Xvfb", "rviz", "roslaunch", "rosmaster", "rosrun"):
        assert program in names
    assert any(name.startswith("ffmpeg") for name in names)


def frames(count, size=(40, 30)):
    from PIL import Image
    out = []
    for k in range(count):
        image = Image.new("RGB", size, (48, 48, 48))
        image.putpixel((k % size[0], 5), (255, 0, 255))
        out.append(image)
    return out


def test_trim_still_keeps_a_few_still_frames_at_each_end():
    still = frames(1) * 10
    moving = frames(6)
    sequence = still + moving + [moving[-1]] * 10
    trimmed = screenshots.trim_still(sequence, keep=2)
    assert len(trimmed) == 2 + 6 + 2
    assert screenshots.trim_still(still, keep=2) == still   # nothing moves: all kept


def test_write_gif_loops_with_the_frame_rate(tmp_path):
    from PIL import Image, ImageSequence
    path = tmp_path / "x.gif"
    video.write_gif(frames(8), str(path), fps=5)
    with Image.open(path) as gif:
        assert gif.n_frames == 8 and gif.info["loop"] == 0
        first = np.asarray(gif.convert("RGB"))
        durations = [f.info["duration"] for f in ImageSequence.Iterator(gif)]
    assert durations == [200] * 8
    assert tuple(first[5, 0]) == (255, 0, 255)
    assert os.listdir(tmp_path) == ["x.gif"]


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as stream:
            return stream.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_children_are_stopped_with_everything_they_started(tmp_path):
    """A child that starts grandchildren, one of which leaves in a session of
    its own and is orphaned, as roslaunch's nodes are: close() stops all."""
    children = processes.Children(str(tmp_path))
    try:
        pid_file = tmp_path / "escaped.pid"
        script = (f"setsid sh -c 'echo $$ > {pid_file}; exec sleep 120' & "
                  "sleep 120 & trap '' INT; wait")
        process = children.start("shell", ["sh", "-c", script], dict(os.environ))
        deadline = time.monotonic() + 10
        while not pid_file.exists() or not pid_file.read_text().strip():
            assert time.monotonic() < deadline
            time.sleep(0.05)
        escaped = int(pid_file.read_text())
        children.remember()
        os.kill(process.pid, signal.SIGKILL)     # the parent dies: its children are orphans
        process.wait(timeout=10)
        time.sleep(0.2)
        assert _alive(escaped)
    finally:
        started = time.monotonic()
        children.close()
    assert not _alive(escaped)
    assert time.monotonic() - started < 3 * processes.STOP_GRACE + 5
    assert not descendants(os.getpid())


def test_stop_escalates_to_sigkill_for_a_child_that_ignores_sigint_and_sigterm(tmp_path):
    children = processes.Children(str(tmp_path))
    try:
        process = children.start("stubborn", ["sh", "-c", "trap '' INT TERM; "
                                               "while :; do sleep 0.1; done"],
                                  dict(os.environ))
        time.sleep(0.3)
        children.stop(process, grace=0.5)
        assert process.returncode == -signal.SIGKILL
    finally:
        children.close()


@pytest.mark.skipif(shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None,
                    reason="ffmpeg is not installed (only --video mp4 needs it)")
def test_write_mp4_makes_an_h264_video(tmp_path):
    path = tmp_path / "x.mp4"
    video.write_mp4(frames(12, size=(64, 48)), str(path), fps=6)
    probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0",
                            "-count_frames", "-show_entries",
                            "stream=codec_name,width,height,nb_read_frames,avg_frame_rate",
                            "-of", "default=noprint_wrappers=1", str(path)],
                           capture_output=True, text=True, timeout=60)
    assert probe.returncode == 0, probe.stderr
    fields = dict(line.split("=", 1) for line in probe.stdout.split())
    assert fields == {"codec_name": "h264", "width": "64", "height": "48",
                      "avg_frame_rate": "6/1", "nb_read_frames": "12"}
    assert os.listdir(tmp_path) == ["x.mp4"]


def test_tool_path_follows_the_circle_from_its_first_waypoint():
    from dq_fk import JointTrajectory
    from dq_fk import KinematicTree
    tree = KinematicTree.from_file(os.path.join(ROOT, "urdf", "lirl15.urdf"))
    joints = tree.commanded_joints
    trajectory = JointTrajectory.from_file(
        os.path.join(ROOT, "config", "trajectories", "circle.yaml"), joints)
    q, xyz = command.tool_path(tree, trajectory, np.linspace(0, trajectory.duration, 200))
    assert q.shape == (200, 6) and xyz.shape == (200, 3)
    np.testing.assert_allclose(q[0], trajectory.positions[0], atol=1e-12)
    np.testing.assert_allclose(np.hypot(xyz[:, 0] - 0.85, xyz[:, 1]), 0.2, atol=1e-3)
    np.testing.assert_allclose(xyz[:, 2], 0.35, atol=1e-3)


def test_the_rviz_service_type_has_genmsgs_checksum():
    """The SendFilePath type declared for rospy (Debian ships none) carries
    the checksum genmsg computes from the service's definition, and its
    request serializes as std_msgs/String does (uint32 length, bytes)."""
    import io

    import genmsg
    import genmsg.msg_loader
    import rospkg
    from dq_fk.ros.rviz_load_config import send_file_path_type
    context = genmsg.MsgContext.create_default()
    spec = genmsg.msg_loader.load_srv_from_string(
        context, "std_msgs/String path\n---\nbool success\n", "rviz/SendFilePath")
    std_msgs = os.path.join(rospkg.RosPack().get_path("std_msgs"), "msg")
    genmsg.msg_loader.load_depends(context, spec, {"std_msgs": [std_msgs]})
    service, string = send_file_path_type()
    assert service._type == "rviz/SendFilePath"
    assert service._md5sum == genmsg.compute_md5(context, spec)
    buffer = io.BytesIO()
    service._request_class(path=string(data="/tmp/a.rviz")).serialize(buffer)
    assert buffer.getvalue() == b"\x0b\x00\x00\x00/tmp/a.rviz"
    response = service._response_class()
    response.deserialize(b"\x01")
    assert response.success is True
