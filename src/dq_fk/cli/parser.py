"""The ``dq-fk`` command's arguments: the parser and the argument types.

Every usage error is one line and exit status 2 (``EXIT_USAGE``).
"""

import argparse
import math
import re

from ..description.urdf_from_dh import USABLE_TOLERANCE
from ..render.plot import DEFAULT_SAMPLES, MAX_SAMPLES

EXIT_USAGE = 2
# A negative number on the command line, exponent included: a value, not an option.
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


class _Parser(argparse.ArgumentParser):
    """Reports a usage error in one line, exit status 2."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # Python 3.11's argparse takes "-1e-3" for an option (its pattern of a
        # negative number has no exponent), so "--q 0 -1e-3" failed.
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} "
                              f"(see {self.prog} --help)\n")


def build_parser():
    parser = _Parser(prog="dq-fk", description=(
        "Forward kinematics with unit dual quaternions under the "
        "Denavit-Hartenberg convention."))
    commands = parser.add_subparsers(dest="command", metavar="COMMAND",
                                     parser_class=_Parser)
    commands.required = True
    fk = commands.add_parser(
        "fk", help="pose of the tool (or every DH frame) for one configuration",
        description="Print the pose of the tool in the base frame: position "
                    "(m), quaternion in (w, x, y, z) and ROS (x, y, z, w) "
                    "order, and roll-pitch-yaw (ROS fixed-axis XYZ).")
    fk.add_argument("--dh", required=True, metavar="FILE",
                    help="DH table (YAML), e.g. config/lirl15_dh.yaml")
    source = fk.add_mutually_exclusive_group(required=True)
    source.add_argument("--q", nargs="+", metavar="Q", type=_number,
                        help="joint values: rad (or deg with --deg) for "
                             "revolute joints, m for prismatic ones")
    source.add_argument("--named", metavar="NAME",
                        help="a configuration from the table's "
                             "named_configurations")
    fk.add_argument("--deg", action="store_true",
                    help="revolute joint values in --q are in degrees")
    fk.add_argument("--all", action="store_true",
                    help="print every DH frame 1..n as well as the tool")
    fk.add_argument("--json", action="store_true", help="print JSON")

    urdf = commands.add_parser(
        "urdf", help="write a kinematically exact URDF for a DH table",
        description="Write a URDF whose links link_1..link_n are exactly the "
                    "DH frames, with each link's meshes attached at identity. "
                    "The file is checked against the DH table before it "
                    "replaces the output, and written atomically.")
    urdf.add_argument("--dh", required=True, metavar="FILE", help="DH table (YAML)")
    urdf.add_argument("--meshes", metavar="URI",
                      help="folder of per-link meshes, e.g. package://lirl15/meshes, "
                           "holding visual/<link>.dae and collision/<link>.dae")
    urdf.add_argument("--output", "-o", metavar="FILE",
                      help="URDF to write (default urdf/<robot>.urdf; - for stdout)")

    check = commands.add_parser(
        "check", help="check a URDF's kinematics, and compare it with a DH table",
        description="Read the URDF as robot_state_publisher does and say what "
                    "it holds: links, joints, and warnings about what does not "
                    "affect kinematics (missing mesh files among them; "
                    "--require-meshes makes those an error). With --dh, also "
                    "evaluate the DH table and the URDF at seeded random "
                    "configurations within the joint limits and print the "
                    "worst position and rotation error of every DH frame. "
                    "Exit status 1 if any exceeds the tolerance, 2 if the URDF "
                    "or the table is refused.")
    check.add_argument("--dh", metavar="FILE",
                       help="DH table (YAML) to compare the URDF with")
    check.add_argument("--urdf", required=True, metavar="FILE",
                       help="URDF file; - reads it from standard input")
    check.add_argument("--require-meshes", action="store_true",
                       help="a mesh file the URDF names that does not exist is "
                            "an error (default: a warning)")
    check.add_argument("--frames", metavar="LINK", nargs="+",
                       help="URDF links of DH frames 0..n (and optionally the "
                            "tool); default base_link link_1 .. link_n tool0")
    check.add_argument("--samples", type=_count, default=1000,
                       help="random configurations (default 1000)")
    check.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    check.add_argument("--tolerance", type=_number, default=USABLE_TOLERANCE,
                       help="largest error allowed, m and rad "
                            f"(default {USABLE_TOLERANCE:g})")

    render = commands.add_parser(
        "render", help="pictures and a video of a trajectory drawn by RViz, headless",
        description="Start a virtual display (Xvfb, software OpenGL), a ROS "
                    "master of its own, and launch/render.launch (the nodes of "
                    "display.launch, RViz full screen); hold the trajectory's "
                    "first configuration, play the trajectory once, and write "
                    "to the output folder NAME_initial.png (the first "
                    "configuration), NAME_trail.png (the end-effector trail "
                    "after the whole trajectory) and NAME_motion.gif (or "
                    ".mp4). Every process it starts is stopped at the end, "
                    "also on Ctrl-C or failure. Exit status 2 for bad input, "
                    "1 when the render fails (a missing program, RViz dying).")
    render.add_argument("--trajectory", "-t", metavar="FILE",
                        default="package://lirl15/config/trajectories/circle.yaml",
                        help="joint-space trajectory, YAML or CSV (default: the "
                             "package's circle.yaml)")
    render.add_argument("--output", "-o", required=True, metavar="DIR",
                        help="folder for the pictures (made if missing); files "
                             "already there are not overwritten without --force")
    render.add_argument("--force", action="store_true",
                        help="overwrite NAME_initial.png, NAME_trail.png and "
                             "NAME_motion.* in the output folder (e.g. the "
                             "committed pictures in docs/images)")
    render.add_argument("--name", metavar="NAME",
                        help="file name prefix (default: the trajectory's name)")
    render.add_argument("--model", metavar="URDF",
                        default="package://lirl15/urdf/lirl15.urdf",
                        help="robot URDF (default: the package's lirl15.urdf)")
    render.add_argument("--dh", metavar="FILE",
                        default="package://lirl15/config/lirl15_dh.yaml",
                        help="DH table the transform publisher computes the "
                             "frames from; '' for URDF mode (default: the "
                             "package's lirl15_dh.yaml)")
    render.add_argument("--size", metavar="WxH", type=_size, default=None,
                        help="picture size in pixels (default: --rvizconfig's "
                             "Window Geometry, 640x480)")
    render.add_argument("--fps", type=_number, default=None,
                        help="frames per second of the video (default 10, at most 30)")
    render.add_argument("--video", choices=("gif", "mp4", "none"), default="gif",
                        help="animated GIF (default), MP4 (needs ffmpeg), or none")
    render.add_argument("--scene", metavar="FILE", default="",
                        help="draw the planned tool path coloured as dq-fk verify finds "
                             "it in this scene (green clear, orange within 5 cm, red in "
                             "collision or beyond a limit); the trajectory plays anyway")
    camera = render.add_argument_group(
        "camera", "RViz's Orbit view; defaults from --rvizconfig. The camera "
                  "sits at FOCAL + DISTANCE * (cos YAW cos PITCH, sin YAW cos "
                  "PITCH, sin PITCH) in base_link, looking at FOCAL, z up")
    camera.add_argument("--yaw", type=_number, metavar="RAD", help="about z from +x")
    camera.add_argument("--pitch", type=_number, metavar="RAD",
                        help="above the horizontal")
    camera.add_argument("--distance", type=_number, metavar="M",
                        help="from the focal point")
    camera.add_argument("--focal", type=_number, nargs=3, metavar=("X", "Y", "Z"),
                        help="point looked at, m in base_link")
    camera.add_argument("--fov", type=_number, metavar="RAD",
                        help="vertical field of view")
    render.add_argument("--tf", action="store_true",
                        help="draw the TF frames' axes too")
    render.add_argument("--rvizconfig", metavar="FILE",
                        default="package://lirl15/rviz/render.rviz",
                        help="RViz configuration to start from (default: the "
                             "package's rviz/render.rviz)")
    render.add_argument("--timeout", type=_number, default=None, metavar="S",
                        help="seconds to wait for RViz to start (default 60)")

    plot = commands.add_parser(
        "plot", help="plot a trajectory's tool path with matplotlib (no RViz), "
                     "or what a controller did with one (a recorded bag)",
        description="Sample a joint-space trajectory, compute the tool pose "
                    "of every sample with one batch FK call, and draw the "
                    "tool's path in 3D and its position and orientation "
                    "(quaternion, roll-pitch-yaw) against time, as a PNG. "
                    "With --bag instead: the trajectory a controller was sent "
                    "(a FollowJointTrajectory goal or a joint_path_command) and "
                    "the joint states it reported, from a bag rosbag recorded: "
                    "joint values planned against executed, and the tool's "
                    "deviation from its path.")
    plot.add_argument("--dh", required=True, metavar="FILE", help="DH table (YAML)")
    what = plot.add_mutually_exclusive_group(required=True)
    what.add_argument("--trajectory", "-t", metavar="FILE",
                      help="joint-space trajectory, YAML or CSV")
    what.add_argument("--bag", metavar="FILE",
                      help="bag recorded while a controller ran a trajectory "
                           "(its goal or joint_path_command, and joint_states)")
    plot.add_argument("--goal", type=_count, default=1,
                      help="with --bag: which trajectory sent, 1 for the first (default 1)")
    plot.add_argument("--output", "-o", metavar="FILE",
                      help="PNG to write (default: <trajectory name>_plot.png, "
                           "<bag name>_tracking.png)")
    plot.add_argument("--samples", type=_samples, default=DEFAULT_SAMPLES,
                      help=f"sample times from start to end, 2 to {MAX_SAMPLES:,} "
                           f"(default {DEFAULT_SAMPLES})")
    plot.add_argument("--force", action="store_true",
                      help="overwrite the output PNG if it is there already")
    plot.add_argument("--scene", metavar="FILE",
                      help="colour the tool path as dq-fk verify finds it in this scene "
                           "(green clear, orange within 5 cm, red in collision or beyond "
                           "a limit); the meshes are the DH table's (meshes/ beside its "
                           "folder)")
    plot.add_argument("--limits", metavar="FILE",
                      help="joint limits, a MoveIt-style joint_limits.yaml: what a "
                           "program with timing: optimal or speed: max is timed within, "
                           "and --scene checks against (default: <robot>_joint_limits"
                           ".yaml beside the DH table or the trajectory, or in ../config)")
    from .task_space import add_parsers
    add_parsers(commands, _number)
    from . import collision
    collision.add_parsers(commands, _number, _count)
    from . import verify
    verify.add_parser(commands)
    return parser


def _count(text, least=1, most=None):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"must be at least {least}: {text!r}")
    if most is not None and value > most:
        raise argparse.ArgumentTypeError(f"must be at most {most:,}: {text!r}")
    return value


def _samples(text):
    return _count(text, 2, MAX_SAMPLES)


def _number(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {text!r}")
    return value


def _size(text):
    width, _, height = text.lower().partition("x")
    try:
        size = (int(width), int(height))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT in pixels, like 800x600: {text!r}") from None
    return size
