"""A URDF tree's serial chain as an equivalent standard DH chain.

``chain_of(tree, link)`` reads the joints from the root to ``link``: fixed
joints only move frames, and the movable ones must be six revolute (or
continuous) joints that mimic no other. Their axis lines in the zero
configuration (through the joint frame's origin, along ``<axis>`` in it:
the axis's direction is the joint's positive sense) define standard DH
frames: frame ``i`` has its z axis on joint ``i + 1``'s axis and its x axis
along the common normal from joint ``i``'s axis to it (for parallel axes
the normal through frame ``i - 1``'s origin; for intersecting axes their
cross product, the origin where they meet). Frame 0 sits on joint 1's axis
where that normal starts, frame 6 is frame 5 (``d6 = a6 = alpha6 = 0``),
and the chain's ``base`` and ``tool`` carry the rest, so that the chain's
forward kinematics is the tree's of ``link``.

That is checked, not assumed: on ``CHECK_SAMPLES`` seeded configurations
within the limits (``[-pi, pi]`` for a continuous joint) the two must agree
to ``CHECK_POSITION`` m and ``CHECK_ROTATION`` rad, or the chain is refused
with ``NoClosedForm``, as it is when the DH table has no closed form
(``closed_form_arms``).
"""

import math

import numpy as np

from ..algebra.dual_quaternion import (dq_from_matrix, dq_multiply,
                                       dq_quaternion_conjugate, matrix_from_dq)
from .closed_form_arms import NoClosedForm
from .closed_form_ik import CHECK_POSITION, CHECK_ROTATION
from .dh_chain import DHChain, DHJoint
from .dls_numpy import pose_errors

CHECK_SAMPLES = 16
CHECK_SEED = 19
PARALLEL = 1e-12     # sine of the angle below which two axes count as parallel
MEETING = 1e-12      # m: axes closer than this meet


def chain_of(tree, link):
    """``(DHChain with a closed form, columns)``: ``columns`` the index in
    ``tree.joint_names`` of each of the chain's joints; or ``NoClosedForm``."""
    where = f"{tree.source}: link {link!r}"
    path = _path(tree, link)
    movable = [j for j in path if j.type != "fixed"]
    for joint in movable:
        if joint.mimic:
            raise NoClosedForm(f"{where}: joint {joint.name!r} mimics "
                               f"{joint.mimic[0]!r}: the closed form needs six "
                               f"independent revolute joints")
    if len(movable) != 6 or any(j.type == "prismatic" for j in movable):
        kinds = ", ".join(f"{j.name} ({j.type})" for j in movable) or "none"
        raise NoClosedForm(f"{where}: {len(movable)} movable joints from the root "
                           f"({kinds}): the closed form needs six revolute joints")
    lines, tip = _axis_lines(path)
    frames = _dh_frames(lines)
    joints = [DHJoint(joint.name, "revolute", *_dh_row(frames[i], frames[i + 1]),
                      lower=joint.lower, upper=joint.upper)
              for i, joint in enumerate(movable)]
    tool = np.linalg.solve(frames[6], tip)
    chain = DHChain(joints, base=dq_from_matrix(frames[0]), tool=dq_from_matrix(tool),
                    name=f"{tree.name} to {link}", source=where)
    columns = [tree.joint_names.index(j.name) for j in movable]
    _check(tree, link, chain, columns, where)
    if chain.closed_form is None:
        raise NoClosedForm(f"{where}: {chain._no_closed_form}")
    return chain, columns


def _path(tree, link):
    """The joints from the root to ``link``, root first."""
    parent_joint = {j.child: j for j in tree.joints}
    path = []
    while link in parent_joint:
        path.append(parent_joint[link])
        link = parent_joint[link].parent
    return path[::-1]


def _axis_lines(path):
    """``([(point, direction)] of each movable joint, pose of the end link)``
    in the root frame, every joint at 0 (4x4 matrices)."""
    pose, lines = np.eye(4), []
    for joint in path:
        pose = pose @ matrix_from_dq(np.asarray(joint.origin))
        if joint.type != "fixed":
            direction = pose[:3, :3] @ np.asarray(joint.axis, dtype=float)
            lines.append((pose[:3, 3].copy(), direction / np.linalg.norm(direction)))
    return lines, pose


def _dh_frames(lines):
    """Standard DH frames 0..6 (4x4, in the root) of the six axis lines."""
    frames = [None] * 7
    for i in range(5):
        (p, u), (r, v) = lines[i], lines[i + 1]
        previous = None if i == 0 else frames[i]
        start, foot, normal = _common_normal(p, u, r, v, previous)
        frames[i + 1] = _frame(foot, normal, v)
        if i == 0:
            frames[0] = _frame(start, normal, u)
    frames[6] = frames[5]
    return frames


def _common_normal(p, u, r, v, previous):
    """``(foot on line (p, u), foot on line (r, v), unit normal from the
    first to the second)``; ``previous`` the frame whose z axis is the first
    line (None for joint 1), whose origin a parallel pair's normal goes
    through and whose x axis two lines in one take."""
    w = r - p
    cross = np.cross(u, v)
    if np.linalg.norm(cross) > PARALLEL:
        b = u @ v
        s = (w @ u - b * (w @ v)) / (1.0 - b * b)
        t = (b * (w @ u) - w @ v) / (1.0 - b * b)
        start, foot = p + s * u, r + t * v
    else:
        start = p if previous is None else previous[:3, 3]
        foot = r + ((start - r) @ v) * v
    normal = foot - start
    if np.linalg.norm(cross) > PARALLEL:
        # the normal's direction is the cross product's, exactly: the feet of
        # axes that (nearly) meet far away differ by rounding alone
        normal = cross if normal @ cross >= 0 or np.linalg.norm(normal) <= MEETING \
            else -cross
    elif np.linalg.norm(normal) <= MEETING:
        normal = previous[:3, 0] if previous is not None else \
            np.cross(u, np.eye(3)[np.argmin(np.abs(u))])
    return start, foot, normal


def _frame(origin, x, z):
    """The frame at ``origin`` with z axis ``z`` and x axis ``x`` made
    perpendicular to it."""
    z = z / np.linalg.norm(z)
    x = x - (x @ z) * z
    x = x / np.linalg.norm(x)
    frame = np.eye(4)
    frame[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    frame[:3, 3] = origin
    return frame


def _dh_row(before, after):
    """``(theta_offset, d, a, alpha)`` of frame ``after`` in frame ``before``."""
    relative = np.linalg.solve(before, after)
    x, z, t = relative[:3, 0], relative[:3, 2], relative[:3, 3]
    theta = math.atan2(x[1], x[0])
    y_theta = np.array([-math.sin(theta), math.cos(theta), 0.0])
    alpha = math.atan2(-(z @ y_theta), z[2])
    return theta, float(t[2]), float(t[0] * math.cos(theta) + t[1] * math.sin(theta)), alpha


def _check(tree, link, chain, columns, where):
    """``NoClosedForm`` unless the chain's FK is the tree's on sampled
    configurations."""
    generator = np.random.default_rng(CHECK_SEED)
    lower = np.where(np.isfinite(tree.lower_limits), tree.lower_limits, -math.pi)
    upper = np.where(np.isfinite(tree.upper_limits), tree.upper_limits, math.pi)
    q = generator.uniform(lower, upper, (CHECK_SAMPLES, len(lower)))
    q[0] = np.clip(0.0, lower, upper)
    expected = tree.fk(q, backend="numpy", links=[link])[:, 0]
    reached = chain.fk(q[:, columns], backend="numpy")
    _, position, rotation = pose_errors(
        dq_multiply(dq_quaternion_conjugate(reached), expected))
    if position.max() > CHECK_POSITION or rotation.max() > CHECK_ROTATION:
        raise NoClosedForm(f"{where}: the DH table read from the joint axes does "
                           f"not reproduce the tree's poses (off by up to "
                           f"{position.max():.3g} m, {rotation.max():.3g} rad)")
