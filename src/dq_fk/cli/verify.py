"""``dq-fk verify``: check a program or trajectory before it runs.

Collisions along the whole motion (the robot, the scene, what it carries),
the joints' limits, singularities and the cycle time, as a table or JSON
(``verification.verify``), and with ``--plot`` a PNG of the clearance and
of each joint's speed and acceleration against its limits. Exit status 0
when every check holds, 1 when one fails, 2 for bad input.
"""

import argparse
import json
import os

import numpy as np

from ..algebra.backend import numba_available
from ..algebra.errors import InputError
from ..collision.scene import Scene
from ..kinematics.trajectory import JointTrajectory
from ..description.joint_limits_file import limits_for
from ..verification import verify
from ..render.verify_plot import WARNING_DISTANCE
from ..verification.profile import clearance_profile, path_states
from .collision import load_model, robot_arguments

EXIT_FAILED = 1


def add_parser(commands):
    parser = commands.add_parser(
        "verify", help="check a program or trajectory: collisions all along, limits, "
                       "singularities, cycle time",
        description="Check a robot program (segments:) or joint trajectory (waypoints:, "
                    "CSV) before it runs: collisions of the robot with itself, the "
                    "scene and what it carries at every instant (conservative "
                    "advancement, not only at samples), position, velocity, "
                    "acceleration and jerk limits, the least singular value of the "
                    "tool's Jacobian per segment, and the time of each segment. Exit "
                    "status 0 when every check holds, 1 when one fails, 2 for bad input.")
    parser.add_argument("program", metavar="FILE",
                        help="program or trajectory, YAML or CSV")
    robot_arguments(parser)
    parser.add_argument("--scene", metavar="FILE",
                        help="scene YAML (default: none, self-collision only)")
    parser.add_argument("--limits", metavar="FILE",
                        help="MoveIt-style joint_limits.yaml (default: <robot>_joint_limits"
                             ".yaml beside the model, or in ../config; none: the URDF's "
                             "positions and velocities)")
    parser.add_argument("--loop", action="store_true",
                        help="as played in a loop: the end runs into the start")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.add_argument("--plot", metavar="PNG",
                        help="also draw the clearance and the joints' speeds and "
                             "accelerations against their limits")
    parser.add_argument("--force", action="store_true",
                        help="overwrite the --plot PNG if it is there already")


def path_states_of(args, trajectory, limits):
    """For ``dq-fk plot --scene``: the states of the sample times (clear,
    near, bad) of ``trajectory`` verified on ``args.dh``'s model within
    ``limits`` (None: the model's)."""
    model, _, _ = load_model(argparse.Namespace(urdf=None, dh=args.dh, meshes=None,
                                                spheres=None, srdf=None))
    # (thousands of sphere checks: compiled where numba is, as dq-fk verify)
    backend = "numba" if numba_available() else None
    report = verify(trajectory, model, Scene.from_file(args.scene), limits, backend=backend)
    profile_times, clearance = clearance_profile(report, model,
                                                 scene_within=WARNING_DISTANCE)

    def states(times):
        return path_states(report, times, np.interp(times, profile_times, clearance),
                           WARNING_DISTANCE)
    return states


def command_verify(args):
    if args.plot and os.path.lexists(args.plot) and not args.force:
        raise InputError(f"{args.plot}: already there; give --force to overwrite, or "
                         f"another --plot")
    model, source, _ = load_model(args)
    limits = limits_for(args.limits, model.tree.name, model.tree.commanded_joints,
                        [source, args.program])
    scene = Scene.from_file(args.scene) if args.scene else None
    trajectory = JointTrajectory.from_file(args.program, model.tree.commanded_joints,
                                           model=model.tree, limits=limits)
    report = verify(trajectory, model, scene, limits, loop=args.loop)
    if args.plot:
        from ..render.verify_plot import plot_verification
        times, clearance = clearance_profile(report, model)
        plot_verification(report, times, clearance, args.plot)
    if args.json:
        print(json.dumps(report.as_dict(), indent=2))
    else:
        print(report.text())
        if args.plot:
            print(f"wrote {args.plot}")
    return 0 if report.ok else EXIT_FAILED
