"""Inverse kinematics and Jacobians as ``dq-fk ik`` and ``dq-fk jacobian``
take and report them: their options (``add_parsers``), a JSON-ready record,
its text, warnings and the exit status.

The model is a DH table (its tool) or a URDF (``link``, default the tree's
one leaf). Joint values come in rad and m, or with ``degrees`` revolute ones
in degrees (and ``--rpy`` too); every problem is an ``InputError`` naming
the option.
"""

import math

import numpy as np

from ..algebra.errors import InputError
from ..algebra.quaternion import quat_from_rpy
from ..kinematics.closed_form_arms import NoClosedForm
from ..kinematics.inverse_kinematics import target_poses
from ..kinematics.kinematic_tree import ROTATING_TYPES, KinematicTree
from ..kinematics.task_space import SINGULAR_BELOW
from ..description.dh_yaml import load_dh_table
from .pose_report import DECIMALS, format_pose, limit_warnings, pose_record, row

JACOBIAN_ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")
# A joint value beyond this (rad or m) is a wrong unit or junk; 1e308 rad
# was printed as +inf degrees.
MAX_JOINT_VALUE = 1e9


class Model:
    """The robot of ``--dh`` or ``--urdf``, and the tool ``link``."""

    def __init__(self, dh=None, urdf=None, link=None):
        if (dh is None) == (urdf is None):
            raise InputError("give --dh or --urdf, one of them")
        if dh is not None:
            if link is not None:
                raise InputError("--link: names a URDF link, so needs --urdf")
            self.model, self.source, self.link = load_dh_table(dh), dh, "tool"
            self.options = {}
            self.joints = list(self.model.joints)
        else:
            self.model, self.source = KinematicTree.from_file(urdf), urdf
            self.link = self.model.end_link(link)
            self.options = {"link": self.link}
            self.joints = self.model.commanded_joints
        self.names = [j.name for j in self.joints]

    def values(self, given, option, degrees):
        """Joint values given on the command line, in rad and m."""
        if len(given) != len(self.names):
            raise InputError(f"{option}: {self.source} has {len(self.names)} joints "
                             f"({', '.join(self.names)}), got {len(given)} values")
        rotating = np.array([j.type in ROTATING_TYPES for j in self.joints])
        q = np.array(given, dtype=float)
        q = np.where(rotating, np.radians(q), q) if degrees else q
        for joint, value, given_value in zip(self.joints, q, given):
            if not abs(value) <= MAX_JOINT_VALUE:
                unit = "m" if joint.type not in ROTATING_TYPES else \
                    ("deg" if degrees else "rad")
                raise InputError(f"{option}: {joint.name} at {given_value:g} {unit} is "
                                 f"beyond {MAX_JOINT_VALUE:g} rad or m (a wrong unit?)")
        return q

    def head(self):
        return {"robot": self.model.name, "model": self.source, "link": self.link,
                "joints": self.names}


def target_of(pose, rpy, degrees):
    """The target ``(position, quaternion)`` of ``--pose`` (and ``--rpy``)."""
    if rpy is not None:
        if len(pose) != 3:
            raise InputError(f"--pose: with --rpy give x y z (m), got {len(pose)} values")
        angles = np.radians(rpy) if degrees else np.array(rpy)
        return np.array(pose), quat_from_rpy(angles)
    if len(pose) != 7:
        raise InputError(f"--pose: expected x y z (m) qw qx qy qz, or x y z with "
                         f"--rpy, got {len(pose)} values")
    return np.array(pose[:3]), np.array(pose[3:])


def add_parsers(commands, number):
    """The ``ik`` and ``jacobian`` subcommands; ``number`` parses a float."""
    for name, about in (("ik", "joint values that put the tool at a pose "
                               "(inverse kinematics)"),
                        ("jacobian", "the tool's Jacobians and manipulability at q")):
        task = commands.add_parser(name, help=about, description=about + ".")
        task.add_argument("--dh", metavar="FILE", help="DH table (YAML); or --urdf")
        task.add_argument("--urdf", metavar="FILE", help="URDF file; or --dh")
        task.add_argument("--link", help="URDF link of the tool (default: the one leaf)")
        task.add_argument("--deg", action="store_true",
                          help="revolute joint values (and --rpy) in degrees")
        task.add_argument("--json", action="store_true", help="print JSON")
        if name == "ik":
            task.add_argument("--pose", nargs="+", type=number, required=True,
                              metavar="V", help="x y z (m) qw qx qy qz, or x y z "
                                                "with --rpy")
            task.add_argument("--rpy", nargs=3, type=number, metavar=("R", "P", "Y"),
                              help="roll pitch yaw (rad; about the fixed x, y, z)")
            task.add_argument("--seed", nargs="+", type=number, metavar="Q",
                              help="joint values to start from (default: the "
                                   "middle of the limits)")
            task.add_argument("--all", action="store_true",
                              help="every solution with its configuration (a DH "
                                   "table or URDF arm with a closed form)")
        else:
            task.add_argument("--q", nargs="+", type=number, required=True,
                              metavar="Q", help="joint values: rad (deg with --deg) or m")
            task.add_argument("--frame", choices=("base", "tool"), default="base",
                              help="frame of the geometric Jacobian (default base)")


def ik_report(model, pose, rpy=None, seed=None, degrees=False):
    """``(record, text, warnings, exit status)``: 0 converged, 1 limited or
    unreachable."""
    position, quaternion = target_of(pose, rpy, degrees)
    q0 = None if seed is None else model.values(seed, "--seed", degrees)
    try:
        result = model.model.ik((position, quaternion), q0, **model.options)
        target = target_poses((position, quaternion))
    except InputError as error:
        raise InputError(f"--pose: {error}") from None
    record = dict(model.head(), status=result.status, success=bool(result.success),
                  q=result.q.tolist(), position_error=result.position_error,
                  rotation_error=result.rotation_error, seeds=result.seeds,
                  target=pose_record("target", target),
                  reached=pose_record(model.link, result.pose))
    text = "\n".join([f"{model.model.name} ({model.source}), {model.link}: "
                      f"{result.describe()}",
                      _joint_values("q", model, result.q),
                      "pose reached, in the base frame:",
                      format_pose(record["reached"])])
    return record, text, limit_warnings(model.joints, result.q, degrees), \
        0 if result.success else 1


def ik_all_report(model, pose, rpy=None, seed=None, degrees=False):
    """``(record, text, warnings, exit status)`` of every solution (``--all``):
    0 with at least one, 1 with none."""
    position, quaternion = target_of(pose, rpy, degrees)
    q0 = None if seed is None else model.values(seed, "--seed", degrees)
    try:
        solutions = model.model.ik_all((position, quaternion), q0, **model.options)
        target = target_poses((position, quaternion))
    except NoClosedForm as error:
        raise InputError(f"--all: {error}") from None
    except InputError as error:
        raise InputError(f"--pose: {error}") from None
    listed = [dict(q=s.q.tolist(), configuration=s.configuration.as_dict(),
                   singular=list(s.singular), position_error=s.position_error,
                   rotation_error=s.rotation_error) for s in solutions]
    kind = (model.model.closed_form_chain(model.link) if isinstance(
        model.model, KinematicTree) else model.model).closed_form.kind
    record = dict(model.head(), closed_form=kind,
                  count=len(listed), solutions=listed,
                  target=pose_record("target", target))
    lines = [f"{model.model.name} ({model.source}), {model.link}: {len(listed)} "
             f"solution(s) within the limits (closed form, {kind} wrist)"]
    for k, solution in enumerate(solutions, 1):
        singular = f", singular: {', '.join(solution.singular)}" if solution.singular else ""
        lines += [f"{k}: {solution.configuration}{singular} (position error "
                  f"{solution.position_error:.3g} m, rotation error "
                  f"{solution.rotation_error:.3g} rad)",
                  _joint_values("  q", model, solution.q)]
    return record, "\n".join(lines), [], 0 if listed else 1


def jacobian_report(model, q, frame="base", degrees=False):
    """``(record, text, warnings, exit status 0)`` of the Jacobians at ``--q``."""
    q = model.values(q, "--q", degrees)
    jacobian = model.model.jacobian(q, frame=frame, **model.options)
    pose_jacobian = model.model.pose_jacobian(q, **model.options)
    if not (np.all(np.isfinite(jacobian)) and np.all(np.isfinite(pose_jacobian))):
        raise InputError("--q: the Jacobian overflows (not finite): a prismatic "
                         "joint is too far out")
    singular_values = np.linalg.svd(jacobian, compute_uv=False)
    record = dict(model.head(), q=q.tolist(), frame=frame,
                  jacobian=(jacobian + 0.0).tolist(),
                  pose_jacobian=(pose_jacobian + 0.0).tolist(),
                  manipulability=float(np.prod(singular_values)),
                  smallest_singular_value=float(singular_values[-1]))
    width = max(DECIMALS + 4, *(len(n) for n in model.names))
    rows = [" " * 6 + " ".join(f"{n:>{width}}" for n in model.names)]
    rows += [f"  {label:<4}" + " ".join(f"{round(v, DECIMALS) + 0.0:>+{width}.{DECIMALS}f}"
                                       for v in row)
             for label, row in zip(JACOBIAN_ROWS, jacobian)]
    text = "\n".join([
        f"{model.model.name} ({model.source}), {model.link}",
        _joint_values("q", model, q),
        f"geometric Jacobian in the {frame} frame (v in m/s, w in rad/s, per "
        f"rad/s or m/s of each joint):", *rows,
        f"manipulability (Yoshikawa) {record['manipulability']:.6g}, smallest "
        f"singular value {record['smallest_singular_value']:.6g}"])
    warnings = limit_warnings(model.joints, q, degrees)
    if record["smallest_singular_value"] < SINGULAR_BELOW:
        warnings.append(f"near a singularity: the smallest singular value "
                        f"{record['smallest_singular_value']:.3g} is below "
                        f"{SINGULAR_BELOW:g}")
    return record, text, warnings, 0


def _joint_values(label, model, q):
    rotating = [j.type in ROTATING_TYPES for j in model.joints]
    degrees = [math.degrees(v) if r else v for v, r in zip(q, rotating)]
    return f"{label} (rad | m): {row(q)}\n{label} (deg | m): {row(degrees, 4)}"
