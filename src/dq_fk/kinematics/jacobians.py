"""Jacobians of a tool pose, generated symbolically like the forward kinematics.

A joint turns about (revolute) or slides along (prismatic) a line fixed in
the frame it moves: its screw axis. With ``F`` the pose of that frame in the
base and ``a`` the axis in it, the line in the base frame is the pure dual
quaternion

    ``l = F (0, a) F^*``  (quaternion conjugate): real part the direction
    ``w``, dual part the moment ``p x w`` (``p`` any point of the line).

A revolute joint moving at ``dq/dt`` gives the tool the spatial twist
``xi = l dq/dt``, a prismatic one ``xi = eps w dq/dt``, and the tool pose
``x`` then moves as ``dx/dt = 0.5 xi x`` (Adorno's dual-quaternion
kinematics). So, per joint column:

* pose Jacobian (``8 x n``, the components of ``fk``): ``0.5 xi x``;
* geometric Jacobian in the base frame (``6 x n``, linear rows first, then
  angular: Robotics Toolbox's ``jacob0``, KDL's order): angular ``w``,
  linear ``v = moment + w x t``, the velocity of the tool point ``t``;
* in the tool frame: both rotated by ``R^T`` (``R`` the tool's rotation).

``JointScrew`` records, while a model multiplies its factors symbolically,
the pose of each joint's frame and the columns its value feeds (a mimic
joint feeds its master's, times its multiplier); ``add_outputs`` writes the
products above into the same ``Program``, so the Jacobian is one straight-line
kernel with the pose, on every backend, exact to rounding.
"""

from dataclasses import dataclass

import numpy as np

from ..algebra.errors import InputError

# Outputs a model's program may have besides its forward kinematics:
# name -> rows of the matrix (the outputs are row by row, n per row).
OUTPUT_ROWS = {"pose_jacobian": 8, "jacobian": 6, "jacobian_tool": 6}
# One pass of IK, from the joint values and a goal pose (inputs g0..g7):
# the pose of the goal in the tool frame, ``x^* goal`` (8), and then the
# tool-frame Jacobian.
IK_STEP = "ik_step"
FRAMES = ("base", "tool")


@dataclass
class JointScrew:
    """One joint of a symbolic pose: ``columns`` ``((input index, weight),
    ...)`` it moves with, ``revolute`` or not, the symbolic components of its
    frame's pose (8 values) and its axis in that frame (3 floats)."""

    columns: tuple
    revolute: bool
    frame: list
    axis: tuple


def jacobian_output(name, frame="base"):
    """The output name of a geometric Jacobian in ``frame``."""
    if frame not in FRAMES:
        raise InputError(f"frame: {frame!r} is not one of {', '.join(FRAMES)}")
    return name if frame == "base" else f"{name}_tool"


def is_jacobian_output(output):
    return output in OUTPUT_ROWS or output == IK_STEP


def add_outputs(program, screws, tool, dof, output):
    """Write ``output`` of the tool pose ``tool`` (a ``DualQuaternionState``)
    into ``program``: one of ``OUTPUT_ROWS``, or ``IK_STEP``."""
    x = tool.components()
    columns = [_column_twist(program, [s for s in screws
                                       if any(c == i for c, _ in s.columns)], i)
               for i in range(dof)]
    if output == "pose_jacobian":
        values = [_half_twist_times(program, xi, x) for xi in columns]
        rows = 8
    else:
        t = tool.position()
        values = [_velocity(program, xi, t) for xi in columns]
        if output != "jacobian":
            rotation = program.rotation_matrix(x[:4])
            values = [_rotate_back(program, rotation, v[:3]) +
                      _rotate_back(program, rotation, v[3:]) for v in values]
        rows = 6
    if output == IK_STEP:
        for value in _pose_to_goal(program, x):
            program.output(value)
    for row in range(rows):
        for column in range(dof):
            program.output(values[column][row])
    return program


def reshape(out, rows, dof):
    """Kernel outputs ``(..., rows * dof)`` as matrices ``(..., rows, dof)``."""
    return out.reshape(out.shape[:-1] + (rows, dof))


def manipulability(jacobian):
    """Yoshikawa's measure ``sqrt(det(J J^T))`` of ``(..., 6, n)`` Jacobians.

    The product of the singular values, so for fewer than 6 joints it is
    ``sqrt(det(J^T J))``, the volume the joints' velocities span.
    """
    return np.prod(np.linalg.svd(jacobian, compute_uv=False), axis=-1)


def smallest_singular_value(jacobian):
    """The smallest of ``min(6, n)`` singular values: 0 at a singularity."""
    return np.linalg.svd(jacobian, compute_uv=False)[..., -1]


# -- symbolic pieces ---------------------------------------------------------


def _column_twist(program, screws, column):
    """The twist (8 symbolic values, pure) of one unit of input ``column``."""
    total = [0.0] * 8
    for screw in screws:
        weight = sum(w for c, w in screw.columns if c == column)
        line = _screw_line(program, screw)
        total = [program.add([a, program.scale(b, weight)])
                 for a, b in zip(total, line)]
    return total


def _screw_line(program, screw):
    """``F (0, a) F^*`` for a revolute joint, ``eps P (0, a) P^*`` for a
    prismatic one (8 symbolic values, scalar parts zero).

    The direction ``P (0, a) P^*`` as ``R a`` (``R`` the rotation matrix of
    ``P``: fewer operations than the two products); the moment, for a
    revolute joint, the dual part ``D (0, a) P^* + P (0, a) D^*``.
    """
    p, d = screw.frame[:4], screw.frame[4:]
    direction = program.rotated(p, [float(u) for u in screw.axis])
    if not screw.revolute:
        return [0.0] * 5 + direction
    axis = [0.0] + [float(u) for u in screw.axis]
    p_conj = _conjugate(program, p)
    p_axis = program.quat_product(p, axis)
    moment_terms = [a + b for a, b in zip(
        program.quat_product_terms(program.quat_product(d, axis), p_conj),
        program.quat_product_terms(p_axis, _conjugate(program, d)))]
    return [0.0] + direction + [0.0] + [program.add(t) for t in moment_terms[1:]]


def _pose_to_goal(program, x):
    """``x^* goal``, the goal ``g0..g7`` made inputs of the program."""
    program.inputs.extend(f"g{i}" for i in range(8))
    goal = [(1.0, f"g{i}") for i in range(8)]
    p_conj, d_conj = _conjugate(program, x[:4]), _conjugate(program, x[4:])
    real = program.quat_product(p_conj, goal[:4])
    dual = [program.add(a + b) for a, b in zip(
        program.quat_product_terms(p_conj, goal[4:]),
        program.quat_product_terms(d_conj, goal[:4]))]
    return real + dual


def _conjugate(program, quaternion):
    return [quaternion[0]] + [program.scale(v, -1.0) for v in quaternion[1:]]


def _half_twist_times(program, xi, x):
    """``0.5 xi x`` (8 symbolic values)."""
    half = [program.scale(v, 0.5) for v in xi]
    real = program.quat_product(half[:4], x[:4])
    dual = [program.add(a + b) for a, b in zip(
        program.quat_product_terms(half[:4], x[4:]),
        program.quat_product_terms(half[4:], x[:4]))]
    return real + dual


def _cross(program, a, b):
    return [program.add([program.multiply(a[i], b[j]),
                         program.scale(program.multiply(a[j], b[i]), -1.0)])
            for i, j in ((1, 2), (2, 0), (0, 1))]


def _velocity(program, xi, t):
    """``(v, w)`` of a twist at the tool point ``t``: ``v = moment + w x t``."""
    w, moment = xi[1:4], xi[5:8]
    v = [program.add([m, c]) for m, c in zip(moment, _cross(program, w, t))]
    return v + w


def _rotate_back(program, rotation, v):
    """``R^T v``."""
    return [program.add([program.multiply(rotation[j][i], v[j]) for j in range(3)])
            for i in range(3)]
