"""The ``dq-fk render`` command: ``job_from_arguments`` checks the options
and makes a ``RenderJob``; ``run_render`` shows the arm at the trajectory's
first configuration (the paper's Fig. 4), plays the whole trajectory once,
recording it as an animated GIF or MP4, and keeps the end-effector trail at
the end (Fig. 5).

Bad input is an ``InputError`` (exit status 2) raised before any process
starts; a failed render a ``RenderError`` (1); a signal ``Stopped`` (128 +
the signal). Existing pictures are not overwritten unless the job says so.
"""

import os
import tempfile
import time
from dataclasses import dataclass

import numpy as np

from ..algebra.errors import InputError
from ..description.dh_urdf_names import TOOL_LINK
from ..description.resources import resolve_resource
from .camera import OrbitView, replace_view
from .dependencies import missing_message, missing_programs
from .errors import RenderError, Stopped, signals_stop_the_render
from .progress import Progress
from .rviz_config import (DEFAULT_SIZE, TF_DISPLAY, configure, load_rviz_config,
                          window_size)
from .scene import SCENE_TIMEOUT, STARTUP_TIMEOUT, Scene
from .screenshots import robot_visible, same_picture, trim_still
from .video import save_image, write_gif, write_mp4

DEFAULT_FPS = 10
MAX_FPS = 30                      # RViz itself draws at 30 frames a second
MIN_SIZE, MAX_SIZE = (160, 120), (3840, 2160)
HOLD_SECONDS = 0.5                # still frames kept at each end of the motion
RVIZ_TRAIL_LENGTH = 2.0           # m of a link trail that RViz keeps (its RibbonTrail)


@dataclass
class RenderJob:
    """What ``dq-fk render`` was asked for (paths already checked)."""

    trajectory: str
    output: str
    name: str
    model: str
    dh: str
    rvizconfig: str
    size: tuple = DEFAULT_SIZE
    fps: float = DEFAULT_FPS
    video: str = "gif"
    view: OrbitView = None
    timeout: float = STARTUP_TIMEOUT
    tf: bool = False
    force: bool = False           # overwrite pictures already in the output folder
    scene: str = ""               # a scene file: the planned path drawn, coloured


def package_path(path):
    """A path, or a ``package://`` one resolved through ROS's package path."""
    resolved = resolve_resource(path, [os.path.dirname(os.path.abspath(__file__))])
    if resolved is None:
        raise InputError(f"{path}: package not found (source "
                         f".ws/catkin/devel/setup.bash)")
    return resolved


def job_from_arguments(args):
    """The ``RenderJob`` of ``dq-fk render``'s parsed options; InputError
    naming the option for a bad one."""
    trajectory = package_path(args.trajectory)
    rvizconfig = package_path(args.rvizconfig)
    config = load_rviz_config(rvizconfig)
    size = args.size or window_size(config)
    low, high = MIN_SIZE, MAX_SIZE
    if not (low[0] <= size[0] <= high[0] and low[1] <= size[1] <= high[1]):
        raise InputError(f"--size: {size[0]}x{size[1]} is outside "
                         f"{low[0]}x{low[1]} .. {high[0]}x{high[1]}")
    if args.video == "mp4" and (size[0] % 2 or size[1] % 2):
        raise InputError(f"--size: an MP4 needs even width and height, got "
                         f"{size[0]}x{size[1]}")
    fps = DEFAULT_FPS if args.fps is None else args.fps
    if not 0 < fps <= MAX_FPS:
        raise InputError(f"--fps: expected above 0 and at most {MAX_FPS}, got {fps:g}")
    timeout = STARTUP_TIMEOUT if args.timeout is None else args.timeout
    if not timeout > 0:
        raise InputError(f"--timeout: must be above 0, got {timeout:g}")
    changes = {key: value for key, value in (
        ("yaw", args.yaw), ("pitch", args.pitch), ("distance", args.distance),
        ("fov", args.fov), ("focal", tuple(args.focal) if args.focal else None))
        if value is not None}
    view = replace_view(OrbitView.from_config(config), **changes)
    name = args.name or os.path.splitext(os.path.basename(trajectory))[0]
    if not name or os.sep in name:
        raise InputError(f"--name: not a file name: {name!r}")
    return RenderJob(
        trajectory=trajectory, output=args.output, name=name,
        model=package_path(args.model), dh=package_path(args.dh) if args.dh else "",
        rvizconfig=rvizconfig, size=size, fps=fps, video=args.video, view=view,
        timeout=timeout, tf=args.tf, force=args.force,
        scene=package_path(args.scene) if args.scene else "")


def output_paths(job):
    """``{kind: path}`` of the files the job writes."""
    paths = {"initial": os.path.join(job.output, f"{job.name}_initial.png"),
             "trail": os.path.join(job.output, f"{job.name}_trail.png")}
    if job.video != "none":
        paths["video"] = os.path.join(job.output, f"{job.name}_motion.{job.video}")
    return paths


def check_output_folder(folder, paths, force):
    """Make the folder if need be and prove it takes files; InputError if
    not, or if one of ``paths`` is there already and ``force`` is false."""
    try:
        os.makedirs(folder, exist_ok=True)
        handle, probe = tempfile.mkstemp(prefix=".dq-fk-probe-", dir=folder)
        os.close(handle)
        os.unlink(probe)
    except OSError as error:
        raise InputError(f"{folder}: cannot write to the output folder: "
                         f"{error.strerror}") from None
    there = [path for path in paths if os.path.lexists(path)]
    if there and not force:
        more = f" and {len(there) - 1} more" if len(there) > 1 else ""
        raise InputError(f"{there[0]}{more}: already there; give --force to overwrite, "
                         f"or another --output or --name")


def run_render(job, progress=None):
    """Run the render; returns ``{kind: path}`` of the files written."""
    from ..description.joint_limits_file import limits_for
    from ..kinematics.kinematic_tree import KinematicTree
    from ..kinematics.trajectory import JointTrajectory

    progress = progress or Progress()
    tree = KinematicTree.from_file(job.model, check_meshes=True)
    joints = tree.commanded_joints
    # (the player finds the same limits beside the trajectory: docs/timing.md)
    limits = limits_for(None, tree.name, joints, [job.model, job.trajectory])
    trajectory = JointTrajectory.from_file(job.trajectory, joints, model=tree, limits=limits)
    if job.dh:
        from ..description.dh_yaml import load_dh_table
        load_dh_table(job.dh)
    base = load_rviz_config(job.rvizconfig)
    view = (job.view or OrbitView.from_config(base)).check()
    # RViz starts without the trail: a link trail made before the first TF
    # would begin at the origin. The trail comes with a reload once the arm
    # is drawn at the first configuration.
    still = configure(base, view, job.size, {TF_DISPLAY: job.tf}, trail=False)
    trailing = configure(base, view, job.size, {TF_DISPLAY: job.tf}, trail=True)
    paths = output_paths(job)
    check_output_folder(job.output, paths.values(), job.force)
    missing = missing_programs(job.video)
    if missing:
        raise RenderError(missing_message(missing))

    names = list(tree.joint_names)
    first = tool_path(tree, trajectory, [0.0])[0][0]
    _, path = tool_path(tree, trajectory, np.linspace(0.0, trajectory.duration, 400))
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    if length > RVIZ_TRAIL_LENGTH:
        progress(f"note: the tool path is {length:.2f} m long and RViz keeps the last "
                 f"{RVIZ_TRAIL_LENGTH:g} m of a trail, so the trail picture shows its "
                 f"end (dq-fk plot draws all of it)")

    with signals_stop_the_render():
        with Scene(still, job.size, model=job.model, dh=job.dh,
                   progress=progress) as scene:
            try:
                scene.start(job.timeout)
                scene.hold(names, first)
                scene.wait_for(robot_visible, SCENE_TIMEOUT + job.timeout,
                               "RViz to draw the arm (is the camera pointing "
                               "at it? see --focal, --distance)")
                scene.load_config(trailing)
                initial = scene.wait_for(robot_visible, SCENE_TIMEOUT,
                                         "RViz to draw the arm again")
                save_image(initial, paths["initial"])
                progress(f"wrote {paths['initial']} (the first configuration)")
                frames = record(scene, job.trajectory, trajectory.duration, job.fps,
                                progress, keep_frames=job.video != "none",
                                obstacles=job.scene)
                final = scene.wait_for(robot_visible, SCENE_TIMEOUT, "the last frame")
                save_image(final, paths["trail"])
                progress(f"wrote {paths['trail']} (the end-effector trail)")
            except RenderError as error:
                if not isinstance(error, Stopped):
                    error.args = (f"{error.args[0]} (logs kept in {scene.log_dir})",)
                raise
            progress("stopping RViz and the virtual display")
        if job.video != "none":
            hold = max(1, int(round(HOLD_SECONDS * job.fps)))
            frames = trim_still([initial] * hold + frames, hold)
            progress(f"encoding {len(frames)} frames ...")
            if job.video == "gif":
                write_gif(frames, paths["video"], job.fps)
            else:
                write_mp4(frames, paths["video"], job.fps)
            progress(f"wrote {paths['video']} ({len(frames)} frames, "
                     f"{job.fps:g} fps, {job.size[0]}x{job.size[1]})")
    return paths


def tool_path(tree, trajectory, times):
    """Joint values ``(T, n)`` of the tree's joints along the trajectory (the
    joints it leaves out held where the player holds them) and the tool's
    positions ``(T, 3)`` in the root link."""
    from ..algebra.dual_quaternion import position
    joints = tree.commanded_joints
    q, _ = trajectory.sample_joints(joints, np.asarray(times, dtype=float))
    tool = TOOL_LINK if TOOL_LINK in tree.link_names else tree.link_names[-1]
    return q, position(tree.fk(q)[:, tree.link_index(tool)])


def record(scene, trajectory_path, duration, fps, progress, keep_frames=True,
           obstacles=""):
    """Play the trajectory once and take a screenshot every ``1/fps`` s, from
    the player's start until ``HOLD_SECONDS`` after it has finished;
    ``obstacles``: a scene file the player verifies it in (its planned path
    drawn)."""
    player = scene.play(trajectory_path, obstacles=obstacles)
    frames, period = [], 1.0 / fps
    start = time.monotonic()
    deadline = start + duration + SCENE_TIMEOUT
    first = moving_since = finished_at = None
    next_shot = start
    shots = 0
    while True:
        now = time.monotonic()
        if now >= next_shot:
            frame = scene.grab()
            shots += 1
            if keep_frames:
                frames.append(frame)
            if first is None:
                first = frame
            elif moving_since is None and not same_picture(first, frame):
                moving_since = now
            next_shot += period
            if next_shot < now:                 # fell behind: skip, keep the clock
                next_shot = now + period
            if moving_since is None:
                progress.update(f"recording: waiting for the arm to move, {shots} frames")
            else:
                progress.update(f"recording {min(now - moving_since, duration):5.1f} / "
                                f"{duration:.1f} s of the trajectory, {shots} frames")
        status = player.poll()
        if status is not None and finished_at is None:
            if status != 0:
                scene.check_running()
            finished_at = now
        if finished_at is not None and now - finished_at >= HOLD_SECONDS:
            break
        if now > deadline:
            raise RenderError(f"the trajectory ({duration:g} s) had not finished "
                              f"playing after {duration + SCENE_TIMEOUT:g} s")
        time.sleep(max(0.0, min(next_shot - time.monotonic(), 0.05)))
    progress.update(f"recorded {shots} frames in {time.monotonic() - start:.1f} s",
                    force=True)
    progress.end_line()
    scene.driver = None
    return frames
