"""What a controller did with a trajectory: ``dq-fk plot --bag`` draws, from
a recorded bag, the joint values planned against those the arm reported,
and how far the tool went from its path.

The bag is read by ``python -m dq_fk.ros.bag_tracks`` (a child program:
rosbag imports rospy, which this room never does). The planned motion is
the trajectory sent, interpolated as the controller interpolates it
(``kinematics.joint_splines``), from where the arm was at rest when it
started, then through every point after the start (a point at time 0
of a trajectory that starts on arrival is where the controller already
is), where the last joint state at or before the start has the arm.
At each joint state's stamp ``t`` from the start on:

* the joint error is the executed value minus the planned one;
* the tool's deviation from its path is the distance from where the
  executed joint values put the tool to the nearest point of the planned
  tool path (``off_path``), what a person sees as the arm leaving its path;
* its lag is the distance to where the plan has the tool at ``t``.

The tool is the DH table's, computed by one batch FK call for each.
"""

import os
import subprocess
import sys
import tempfile

import numpy as np

from ..algebra.dual_quaternion import position
from ..algebra.errors import InputError, one_line
from ..description.files import atomic_output
from ..kinematics.dh_convention import REVOLUTE
from ..kinematics.joint_splines import JointSplines
from .plot import equal_axes

FIGURE_SIZE = (13.0, 8.5)     # inches
DPI = 100
PATH_STEP = 0.001             # s between the planned path's samples
REFINE = 20                   # times shorter chords near the nearest one
CHUNK = 64                    # joint states compared with the path at once
TIMEOUT = 120.0               # s to read a bag


def read_tracks(bag, goal=1):
    """``dq_fk.ros.bag_tracks``'s arrays of the ``goal``-th trajectory in ``bag``."""
    if not os.path.isfile(bag):
        raise InputError(f"{bag}: cannot read: no such file")
    with tempfile.TemporaryDirectory(prefix="dq-fk-bag-") as folder:
        output = os.path.join(folder, "tracks.npz")
        # the child imports this dq_fk, wherever it comes from
        package = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        environment = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [package] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
        try:
            result = subprocess.run(
                [sys.executable, "-m", "dq_fk.ros.bag_tracks", bag, output, str(goal)],
                capture_output=True, text=True, timeout=TIMEOUT, stdin=subprocess.DEVNULL,
                env=environment)
        except subprocess.TimeoutExpired:
            raise InputError(f"{bag}: not read in {TIMEOUT:g} s") from None
        if result.returncode != 0:
            lines = result.stderr.strip().splitlines() or [f"exit status {result.returncode}"]
            if "No module named 'rosbag'" in result.stderr:
                lines = [f"{bag}: reading a bag needs rosbag (Debian's python3-rosbag)"]
            raise InputError(one_line(lines[-1]))
        with np.load(output) as arrays:
            return {name: arrays[name] for name in arrays.files}


def tracking(chain, tracks):
    """The planned and executed motion at the joint states' stamps, as a dict
    (``t``, ``planned``, ``executed``: joint values ``(T, n)`` in the
    chain's order; ``error``; ``tool_planned``, ``tool_executed`` ``(T, 3)``;
    ``off_path``, ``lag`` ``(T,)`` m; ``path`` ``(S, 3)``)."""
    names = [str(name) for name in tracks["names"]]
    missing = [name for name in chain.joint_names if name not in names]
    if missing:
        raise InputError(f"the trajectory in the bag does not move {', '.join(missing)} "
                         f"of {chain.name}")
    order = [names.index(name) for name in chain.joint_names]
    times = tracks["times"]
    later = times > 0
    rest = np.zeros((1, len(order)))

    def column(values, first):
        return np.vstack([first, values[later][:, order]])

    t = tracks["state_times"]
    executed = tracks["state_positions"][:, order]
    at_start = executed[max(np.searchsorted(t, 0.0, side="right") - 1, 0)]
    t, executed = t[t >= 0], executed[t >= 0]
    splines = JointSplines(np.concatenate([[0.0], times[later]]),
                           column(tracks["positions"], at_start),
                           column(tracks["velocities"], rest),
                           column(tracks["accelerations"], rest))
    planned = splines.sample(t)[0]
    tool_planned = position(chain.fk(planned))
    tool_executed = position(chain.fk(executed))
    distances, path = off_path(chain, splines, tool_executed)
    return {"t": t, "planned": planned, "executed": executed, "error": executed - planned,
            "tool_planned": tool_planned, "tool_executed": tool_executed,
            "off_path": distances, "lag": np.linalg.norm(tool_executed - tool_planned, axis=1),
            "path": path, "duration": splines.end}


def distance_to_path(points, path):
    """``(T,)`` distances from ``points (T, 3)`` to the polyline ``path
    (S, 3)``, and the index of each one's nearest segment."""
    if len(path) == 1:
        return np.linalg.norm(points - path[0], axis=1), np.zeros(len(points), dtype=int)
    start, step = path[:-1], np.diff(path, axis=0)
    length2 = np.maximum(np.einsum("ij,ij->i", step, step), 1e-300)
    distances, nearest = np.empty(len(points)), np.empty(len(points), dtype=int)
    for begin in range(0, len(points), CHUNK):
        chunk = points[begin:begin + CHUNK, None, :]                     # (c, 1, 3)
        u = np.clip(np.einsum("csj,sj->cs", chunk - start, step) / length2, 0.0, 1.0)
        squared = np.sum((chunk - (start + u[..., None] * step)) ** 2, axis=-1)
        nearest[begin:begin + CHUNK] = np.argmin(squared, axis=1)
        distances[begin:begin + CHUNK] = np.sqrt(np.min(squared, axis=1))
    return distances, nearest


def off_path(chain, splines, tool):
    """``(T,)`` distances from the tool positions ``tool (T, 3)`` to the
    planned tool path, and that path every ``PATH_STEP`` s: the nearest of
    its chords, then the chords ``REFINE`` times shorter around it (a chord
    of a curved path lies off it by its length squared over 8 radii)."""
    times = np.arange(0.0, splines.end + PATH_STEP, PATH_STEP)
    path = position(chain.fk(splines.sample(times)[0]))
    _, nearest = distance_to_path(tool, path)
    fine = times[nearest][:, None] + PATH_STEP * np.linspace(-1.0, 2.0, 3 * REFINE + 1)
    around = position(chain.fk(splines.sample(fine)[0]))             # (T, F, 3)
    return np.array([distance_to_path(point[None], chords)[0][0]
                     for point, chords in zip(tool, around)]), path


def plot_tracking(chain, bag, output, goal=1):
    """Draw ``tracking`` of the ``goal``-th trajectory in ``bag`` as a PNG;
    return the summary the command prints."""
    from matplotlib.figure import Figure    # Agg: no display needed

    tracks = read_tracks(bag, goal)
    track = tracking(chain, tracks)
    t = track["t"]
    revolute = np.array([j.type == REVOLUTE for j in chain.joints])
    shown = np.where(revolute, 180.0 / np.pi, 1.0)     # degrees, metres

    figure = Figure(figsize=FIGURE_SIZE, dpi=DPI, constrained_layout=True)
    figure.suptitle(f"{chain.name}: {os.path.basename(bag)}, trajectory {goal} of "
                    f"{int(tracks['goals'])}: planned (dashed) and executed")
    grid = figure.add_gridspec(3, 2, width_ratios=(1.0, 1.0))
    joints = figure.add_subplot(grid[0:2, 0])
    errors = figure.add_subplot(grid[2, 0], sharex=joints)
    for i, name in enumerate(chain.joint_names):
        line, = joints.plot(t, track["executed"][:, i] * shown[i], linewidth=1.2, label=name)
        joints.plot(t, track["planned"][:, i] * shown[i], "--", color=line.get_color(),
                    linewidth=0.9)
        errors.plot(t, track["error"][:, i] * shown[i], linewidth=1.0, label=name)
    joints.set_ylabel("joint values (deg, m)")
    errors.set_ylabel("executed - planned (deg, m)")
    errors.set_xlabel("time from the start (s)")
    joints.legend(loc="best", fontsize="small")
    tool = figure.add_subplot(grid[2, 1])
    tool.plot(t, 1000 * track["off_path"], label="off the path")
    tool.plot(t, 1000 * track["lag"], label="from where the plan has it", linewidth=0.9)
    tool.set_ylabel("tool (mm)")
    tool.set_xlabel("time from the start (s)")
    tool.legend(loc="best", fontsize="small")
    space = figure.add_subplot(grid[0:2, 1], projection="3d")
    path, executed = track["path"], track["tool_executed"]
    space.plot(*path.T, "--", color="0.4", linewidth=1.0, label="planned")
    space.plot(*executed.T, color="tab:red", linewidth=1.0, label="executed")
    equal_axes(space, np.vstack([path, executed]))
    space.set_xlabel("x (m)")
    space.set_ylabel("y (m)")
    space.set_zlabel("z (m)")
    space.set_title("tool path in the base frame")
    space.legend(loc="upper left", fontsize="small")
    with atomic_output(output, suffix=".png") as temporary:
        figure.savefig(temporary, format="png")
    worst = np.unravel_index(np.argmax(np.abs(track["error"])), track["error"].shape)
    return {"goal": goal, "goals": int(tracks["goals"]), "points": len(tracks["times"]),
            "duration": track["duration"], "states": len(t),
            "joint": chain.joint_names[worst[1]], "joint_error": float(track["error"][worst]),
            "unit": "rad" if revolute[worst[1]] else "m",
            "joint_error_time": float(t[worst[0]]),
            "off_path": float(np.max(track["off_path"])), "lag": float(np.max(track["lag"]))}
