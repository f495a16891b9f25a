"""The ``dq-fk`` command line (also ``python -m dq_fk``)."""

import argparse
import json
import math
import sys

import numpy as np

from .dh import REVOLUTE
from .dh_table import load_dh_table
from .dual_quaternion import orientation, position
from .errors import InputError
from .quaternion import rpy_from_quat, xyzw_from_wxyz

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """Reports a usage error in one line, exit status 2."""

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
    return parser


def _number(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {text!r}")
    return value


def _configuration(args, chain):
    if args.named is not None:
        if args.named not in chain.named_configurations:
            names = ", ".join(chain.named_configurations) or "none"
            raise InputError(f"{args.dh}: no named configuration "
                             f"{args.named!r} (the file has: {names})")
        return chain.named_configurations[args.named]
    if len(args.q) != chain.dof:
        raise InputError(f"--q: {chain.name} has {chain.dof} joints "
                         f"({', '.join(chain.joint_names)}), got "
                         f"{len(args.q)} values")
    q = np.array(args.q)
    if args.deg:
        revolute = np.array([j.type == REVOLUTE for j in chain.joints])
        q = np.where(revolute, np.radians(q), q)
    return q


def _pose_record(name, dq):
    quat = orientation(dq)
    rpy = rpy_from_quat(quat)
    return {"frame": name, "position": position(dq).tolist(),
            "quaternion_wxyz": quat.tolist(),
            "quaternion_xyzw": xyzw_from_wxyz(quat).tolist(),
            "rpy": rpy.tolist(), "rpy_deg": np.degrees(rpy).tolist()}


def _format_pose(record):
    def row(values, digits=6):
        return "  ".join(f"{v:+.{digits}f}" for v in values)
    return "\n".join([
        f"{record['frame']}:",
        f"  position (m)          {row(record['position'])}",
        f"  quaternion (w,x,y,z)  {row(record['quaternion_wxyz'])}",
        f"  quaternion (x,y,z,w)  {row(record['quaternion_xyzw'])}  (ROS)",
        f"  rpy (rad)             {row(record['rpy'])}",
        f"  rpy (deg)             {row(record['rpy_deg'], 3)}",
    ])


def command_fk(args):
    chain = load_dh_table(args.dh)
    q = _configuration(args, chain)
    records = []
    if args.all:
        records = [_pose_record(f"frame {i + 1} ({joint.name})", dq)
                   for i, (joint, dq) in enumerate(zip(chain.joints,
                                                       chain.fk_all(q)))]
    records.append(_pose_record("tool", chain.fk(q)))
    if args.json:
        print(json.dumps({"robot": chain.name, "dh": args.dh,
                          "convention": chain.convention,
                          "joints": chain.joint_names, "q": q.tolist(),
                          "poses": records}, indent=2))
        return 0
    values = "  ".join(f"{v:+.4f}" for v in q)
    print(f"{chain.name} ({chain.convention} DH, {args.dh})"
          + (f", {args.named}" if args.named else ""))
    print(f"q (rad | m): {values}")
    print("poses in the base frame:")
    print("\n".join(_format_pose(r) for r in records))
    return 0


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return {"fk": command_fk}[args.command](args)
    except InputError as error:
        print(f"dq-fk: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        return 0
