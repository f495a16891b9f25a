"""``verify``: will a program run clear of everything, within the limits?

``verify(program_or_trajectory, model, scene=None, limits=None)`` checks
a robot program (``segments:``) or a joint trajectory (``waypoints:``, CSV)
before it goes near a robot, and returns a ``report.Report``:

* collisions along the whole motion, the robot with itself, the scene and
  the objects it carries (``sweep``: conservative advancement, so nothing
  passes through anything between two checked instants), and the least
  clearance, where and between which pair;
* the position, velocity, acceleration and jerk limits (``limit_checks``);
* per segment, the least singular value of the tool's Jacobian and the
  manipulability there, with a warning below ``SINGULAR_WARNING``;
* the time of each segment and of the whole.

``model`` is a ``CollisionModel`` (collisions are checked) or a chain or
tree (kinematics only: collisions are not). ``program_or_trajectory``,
``scene`` and ``limits`` are objects or file paths; ``limits`` defaults to
the model's (positions, and the URDF's velocities).
"""

import os
import time

import numpy as np

from ..algebra.errors import InputError, shown
from ..collision.model import CollisionModel
from ..collision.scene import Scene
from ..description.joint_limits_file import read_joint_limits
from ..kinematics.joint_limits import JointLimits
from ..kinematics.tool_model import ToolModel
from ..kinematics.trajectory import JointTrajectory
from .limit_checks import check_limits
from .motion import Motion
from .report import Report, segments_of
from .sweep import sweep

SINGULAR_WARNING = 0.05     # least singular value of the tool's Jacobian
SINGULAR_STEP = 0.02        # s between the instants of the singularity check


def verify(program_or_trajectory, model, scene=None, limits=None, loop=False,
           backend=None):
    """The ``Report`` of a program or trajectory on ``model`` (see the
    module); ``loop``: as played over and over (its end runs into its
    start); ``backend``: of the sphere checks, as for the kinematics."""
    started = time.perf_counter()
    collision = model if isinstance(model, CollisionModel) else None
    kinematics = collision.tree if collision else model
    if not (hasattr(kinematics, "fk") and hasattr(kinematics, "jacobian")):
        raise InputError(f"model: expected a CollisionModel, DHChain or KinematicTree, "
                         f"got {shown(model)}")
    joints = list(getattr(kinematics, "commanded_joints", None) or kinematics.joints)
    trajectory = program_or_trajectory
    if isinstance(trajectory, (str, os.PathLike)):
        trajectory = JointTrajectory.from_file(trajectory, joints, model=kinematics)
    if not isinstance(trajectory, JointTrajectory):
        raise InputError(f"program_or_trajectory: expected a file or a JointTrajectory, "
                         f"got {shown(trajectory)}")
    if isinstance(limits, (str, os.PathLike)):
        limits = read_joint_limits(limits, joints)
    elif limits is None:
        limits = JointLimits.of(joints)
    if list(limits.names) != [j.name for j in joints]:
        raise InputError(f"limits: for joints {', '.join(limits.names)}, the robot's are "
                         f"{', '.join(j.name for j in joints)}")
    if isinstance(scene, (str, os.PathLike)):
        scene = Scene.from_file(scene)
    motion = Motion(trajectory, joints, loop)
    report = Report(trajectory.source, getattr(kinematics, "name", ""),
                    None if scene is None else scene.source, motion.duration,
                    segments_of(trajectory), limits)
    report.motion, report.backend = motion, backend
    report.violations = check_limits(motion, limits)
    _singularities(report, kinematics, motion)
    if collision is not None:
        stretches = collision.scenes_along(scene if scene is not None else Scene(
            source="no scene"), trajectory)
        report.stretches = stretches
        report.sweep = sweep(collision, motion, stretches, backend)
        _clearances(report, collision, motion, backend)
    report.seconds = time.perf_counter() - started
    return report


def _singularities(report, kinematics, motion):
    tool = ToolModel(kinematics)
    for segment in report.segments:
        times = np.linspace(segment.start, segment.end, max(
            2, int(np.ceil((segment.end - segment.start) / SINGULAR_STEP)) + 1))
        q = motion.at(times)
        jacobian = tool.jacobian(q)
        sigma = np.linalg.svd(jacobian, compute_uv=False)
        least = sigma.min(axis=1)
        k = int(np.argmin(least))
        segment.least_singular_value = float(least[k])
        segment.singular_time = float(times[k])
        segment.manipulability = float(np.prod(sigma[k]))
        segment.near_singularity = bool(least[k] < SINGULAR_WARNING)


def _clearances(report, model, motion, backend):
    """Each segment's least exact clearance: of the pairs' exact distances
    checked in it, and the exact clearance where its spheres come nearest."""
    found = report.sweep
    for segment in report.segments:
        best = (np.inf, None, None)
        for t, d, pair in found.checked:
            if segment.start <= t <= segment.end and d < best[0]:
                best = (d, t, pair)
        for contact in found.contacts:
            if contact.start <= segment.end and contact.end >= segment.start and \
                    -contact.depth < best[0]:
                best = (-contact.depth, contact.deepest_at, contact.pair)
        for times, least, scene in found.grids:
            inside = np.flatnonzero((times >= segment.start) & (times <= segment.end))
            if inside.size:
                g = inside[int(np.argmin(least[inside]))]
                if least[g] < best[0]:
                    exact = model.clearance(motion.at([times[g]])[0], scene, backend)
                    found.exact_checks += 1
                    if exact.pair is not None and exact.distance < best[0]:
                        best = (exact.distance, float(times[g]), exact.pair)
        segment.clearance, segment.clearance_time, segment.clearance_pair = best
