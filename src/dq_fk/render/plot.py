"""A picture of a trajectory without RViz: the tool path computed by batch FK.

``plot_trajectory`` samples a joint-space trajectory (``JointTrajectory``) at
evenly spaced times, evaluates the whole batch with one ``chain.fk`` call and
draws, with matplotlib (the Agg backend: no display needed), four panels in
one PNG:

* the tool's path in 3D in the base frame, coloured by time, start and end
  marked;
* its position ``x, y, z`` (m) against time;
* its orientation against time as the quaternion ``(w, x, y, z)`` of the
  library, with the sign (``q`` and ``-q`` are the same rotation) that the
  transform publisher and ``dq-fk fk`` print: chosen at 4 decimals,
  continuing the sample before where that choice is ambiguous
  (``algebra.quaternion.canonical_sign``);
* the same orientation as roll, pitch and yaw (deg, ROS's fixed-axis XYZ,
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``), unwrapped so that a turn through 180
  degrees shows as a continuous curve instead of a jump. Where the pitch is
  within ``GIMBAL_LOCK`` of +-90 degrees roll and yaw are not defined (only
  their sum or difference is) and are left out of the plot.

Joints of the chain that the trajectory does not name are held as the
trajectory player holds them (``JointTrajectory.sample_joints``).
"""

import os

import numpy as np

from ..algebra.dual_quaternion import orientation, position
from ..algebra.errors import InputError
from ..algebra.quaternion import PRINTED_MARGIN, canonical_signs, rpy_from_quat, wrap_rpy
from ..description.files import atomic_output

DEFAULT_SAMPLES = 500
# More samples than this add nothing a 1200-pixel-wide picture shows, and
# cost: 100,000 take about 7 s and 190 MB, 1e6 took 58 s and 1.27 GB.
MAX_SAMPLES = 100_000
FIGURE_SIZE = (12.0, 8.0)     # inches
DPI = 100
# the colours of the states of ``plot_trajectory``'s path: as the planned
# path in RViz (the collision monitor's green, orange and red)
STATE_COLOURS = ((0, "tab:green", "clear"), (1, "tab:orange", "near"),
                 (2, "tab:red", "collision or limit"))
# Roll and yaw are undefined this close (rad) to pitch +-90 degrees.
GIMBAL_LOCK = np.radians(1.0)


def sample_tool_poses(chain, trajectory, samples=DEFAULT_SAMPLES):
    """Times ``(T,)`` s, joint values ``(T, n)``, tool poses ``(T, 8)``.

    ``T = samples`` times evenly spaced from 0 to the trajectory's duration
    (one time for a one-waypoint trajectory); the poses are the tool in the
    base frame, from one batch ``chain.fk`` call.
    """
    if not 2 <= samples <= MAX_SAMPLES:
        raise InputError(f"samples: expected 2 to {MAX_SAMPLES:,}, got {samples}")
    duration = trajectory.duration
    times = np.linspace(0.0, duration, samples) if duration > 0 else np.zeros(1)
    q, _ = trajectory.sample_joints(chain.joints, times)
    return times, q, chain.fk(q)


def unwrapped_rpy(quaternions):
    """``(T, 3)`` roll, pitch, yaw (rad), each stretch unwrapped; roll and yaw
    NaN where the pitch is within ``GIMBAL_LOCK`` of +-90 degrees. A stretch
    starts in (-180, 180] degrees as the node prints angles (``wrap_rpy``),
    so a roll of a half turn plots at +180, not at -180."""
    rpy = wrap_rpy(rpy_from_quat(quaternions), PRINTED_MARGIN)
    locked = np.abs(np.abs(rpy[:, 1]) - 0.5 * np.pi) < GIMBAL_LOCK
    rpy[locked, 0] = rpy[locked, 2] = np.nan
    edges = np.flatnonzero(np.diff(np.concatenate([[1], locked, [1]]).astype(int)))
    for start, stop in zip(edges[::2], edges[1::2]):   # stretches not locked
        rpy[start:stop] = np.unwrap(rpy[start:stop], axis=0)
    return rpy


def plot_trajectory(chain, trajectory, output, samples=DEFAULT_SAMPLES,
                    title=None, states=None):
    """Draw the tool path of ``trajectory`` and write it as a PNG to ``output``.

    Returns a dict with the sample count, the path length (m) and the
    position range, for the command's summary line, and the quaternions
    drawn (``(T, 4)``, signs as printed). ``states``, if given, colours the
    path instead of time: a function of the sample times giving each one's
    state (0 clear, 1 near, 2 in collision or breaking a limit, as
    ``dq-fk verify`` finds it), green, orange and red.
    """
    from matplotlib.figure import Figure    # Agg: no display needed

    times, q, dq_base_tool = sample_tool_poses(chain, trajectory, samples)
    xyz = position(dq_base_tool)
    quat = canonical_signs(orientation(dq_base_tool))
    rpy = np.degrees(unwrapped_rpy(quat))
    length = float(np.sum(np.linalg.norm(np.diff(xyz, axis=0), axis=1)))

    figure = Figure(figsize=FIGURE_SIZE, dpi=DPI, constrained_layout=True)
    figure.suptitle(title or (f"{chain.name}: tool path of "
                              f"{os.path.basename(str(trajectory.source))} "
                              f"({trajectory.interpolation}, "
                              f"{trajectory.duration:g} s, path {length:.3f} m)"))
    grid = figure.add_gridspec(3, 2, width_ratios=(1.15, 1.0))

    path = figure.add_subplot(grid[:, 0], projection="3d")
    if states is None:
        points = path.scatter(xyz[:, 0], xyz[:, 1], xyz[:, 2], c=times, s=4,
                              cmap="viridis", depthshade=False)
    else:
        state = states(times)
        for value, colour, label in STATE_COLOURS:
            here = state == value
            path.scatter(xyz[here, 0], xyz[here, 1], xyz[here, 2], color=colour, s=4,
                         depthshade=False, label=f"{label} ({int(here.sum())})")
    path.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], color="0.6", linewidth=0.6)
    path.scatter(*xyz[0], color="tab:green", s=60, marker="o", label="start")
    path.scatter(*xyz[-1], color="tab:red", s=60, marker="X", label="end")
    path.scatter(0, 0, 0, color="black", s=30, marker="^",
                 label="base_link origin")
    equal_axes(path, np.vstack([xyz, np.zeros((1, 3))]))
    path.set_xlabel("x (m)")
    path.set_ylabel("y (m)")
    path.set_zlabel("z (m)")
    path.set_title("tool position in the base frame")
    path.legend(loc="upper left", fontsize="small")
    if states is None:
        colour_bar = figure.colorbar(points, ax=path, shrink=0.6, pad=0.08)
        colour_bar.set_label("time (s)")

    panels = [
        (xyz, ("x", "y", "z"), "position (m)"),
        (quat, ("w", "x", "y", "z"), "quaternion (w, x, y, z)"),
        (rpy, ("roll", "pitch", "yaw"), "roll, pitch, yaw (deg)"),
    ]
    axes = None
    for row, (values, names, label) in enumerate(panels):
        axes = figure.add_subplot(grid[row, 1], sharex=axes)
        for column, name in enumerate(names):
            axes.plot(times, values[:, column], label=name, linewidth=1.4)
        axes.set_ylabel(label)
        if values is quat:
            axes.set_ylim(-1.1, 1.1)
        axes.grid(True, alpha=0.3)
        axes.legend(loc="center left", bbox_to_anchor=(1.01, 0.5),
                    fontsize="small", frameon=False)
    axes.set_xlabel("time (s)")
    _save_png(figure, output)
    return {"samples": len(times), "length": length, "quaternions": quat,
            "lower": xyz.min(axis=0), "upper": xyz.max(axis=0)}


def equal_axes(axes, points):
    """The same scale on x, y and z, so a circle looks round."""
    lower, upper = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (lower + upper)
    half = 0.5 * max(float(np.max(upper - lower)), 0.1) * 1.05
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)
    axes.set_zlim(centre[2] - half, centre[2] + half)
    axes.set_box_aspect((1, 1, 1))


def _save_png(figure, output):
    with atomic_output(output, suffix=".png") as temporary:
        figure.savefig(temporary, format="png")
