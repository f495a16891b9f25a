"""Which DH chains have a closed-form inverse, read from their geometry.

Either DH convention is first brought to one canonical product (the base and
tool folded in): the pose is ``B M(q) T`` with

    ``M = Rz(f1) X1 Z2 X2 Z3 X3 Z4 X4 Z5 X5 Rz(f6)``,

``fi = theta_i + q_i``, ``Zi = Rz(fi) Tz(di)``, ``Xi = Tx(ai) Rx(alpha_i)``:
``X_i`` is what lies between the axes of joints ``i`` and ``i + 1``
(standard row ``i``'s ``a, alpha``; modified row ``i + 1``'s), ``d1``
goes into ``B`` and ``d6`` into ``T`` (each slides along its own joint's
axis), and so do the first modified row's ``alpha, a`` and the last
standard row's. Then two kinds of six-revolute arm are recognised, every
condition to within ``TOLERANCE`` (m, and the cosine or sine of a twist):

* ``spherical``: axes 1 and 2 perpendicular, 2 and 3 parallel, 3 and 4
  perpendicular, and the axes of joints 4, 5 and 6 meeting in one point
  at right angles (``a4 = a5 = d5 = 0``, ``alpha4, alpha5 = +-pi/2``):
  Pieper's case of LIRL15, the Puma 560 and most ABB, KUKA and Fanuc arms.
  The wrist centre, ``M``'s origin, depends on joints 1 to 3 alone.
* ``ur``: axes 1 and 2 perpendicular, 2, 3 and 4 parallel, and 4, 5 and 6
  at right angles with ``a4 = a5 = 0`` (the Universal Robots family).
  ``M``'s origin is where the axes of joints 5 and 6 meet.

In both joint 1 turns a plane that holds the arm at a fixed offset
``LATERAL`` along joint 2's axis (``d2 + d3`` and, for ``ur``, ``d4``, each
signed by the direction of its axis), and the arm is planar in it.
"""

import math

import numpy as np

from ..algebra.dual_quaternion import dq_multiply, dq_quaternion_conjugate
from ..algebra.errors import InputError
from .dh_convention import MODIFIED, REVOLUTE, h_x, h_z
from .kernels import closed_form_kernel as kernel
from .kernels.closed_form_frames import pose_of

TOLERANCE = 1e-12
"""m, and cos or sin of a twist: the FK check's own tolerance, so that the
formulas, exact for the recognised geometry, are exact for the table."""
SPHERICAL, UR = "spherical", "ur"


class NoClosedForm(InputError):
    """The chain is not an arm the closed form solves; says why."""


def canonical_rows(chain):
    """``(theta, d, a, alpha)`` per joint of the canonical product, and the
    base ``B`` and tool ``T`` (dual quaternions) around it."""
    joints = chain.joints
    base, tool = chain.base, chain.tool
    if chain.convention == MODIFIED:
        base = dq_multiply(base, h_x(joints[0].a, joints[0].alpha))
        twists = [(j.a, j.alpha) for j in joints[1:]] + [(0.0, 0.0)]
    else:
        tool = dq_multiply(h_x(joints[-1].a, joints[-1].alpha), tool)
        twists = [(j.a, j.alpha) for j in joints[:-1]] + [(0.0, 0.0)]
    base = dq_multiply(base, h_z(0.0, joints[0].d))
    tool = dq_multiply(h_z(0.0, joints[-1].d), tool)
    rows = [(j.theta_offset, j.d, a, alpha) for j, (a, alpha) in zip(joints, twists)]
    rows[0] = rows[0][:1] + (0.0,) + rows[0][2:]
    rows[-1] = rows[-1][:1] + (0.0,) + rows[-1][2:]
    return rows, base, tool


def recognise(chain):
    """``(kind, geometry array)`` of the chain, or ``NoClosedForm``."""
    if chain.dof != 6 or any(j.type != REVOLUTE for j in chain.joints):
        raise NoClosedForm(f"{chain.dof} joints: the closed form needs six "
                           f"revolute joints")
    rows, base, tool = canonical_rows(chain)
    theta, d, a, alpha = (np.array(column) for column in zip(*rows))
    cos_alpha, sin_alpha = np.cos(alpha), np.sin(alpha)
    small = lambda value: abs(value) <= TOLERANCE   # noqa: E731
    perpendicular = [small(c) for c in cos_alpha[:5]]
    parallel = [small(s) for s in sin_alpha[:5]]
    need = [(perpendicular[0], "the axes of joints 1 and 2 are not perpendicular"),
            (parallel[1], "the axes of joints 2 and 3 are not parallel"),
            (perpendicular[3] and perpendicular[4],
             "the axes of joints 4, 5 and 6 are not at right angles"),
            (small(a[3]) and small(a[4]),
             "the axes of joints 4 and 5, or 5 and 6, do not meet"),
            (not small(a[1]), "joint 3's axis lies on joint 2's")]
    kind = None
    if perpendicular[2] and small(d[4]):
        kind, lateral = SPHERICAL, d[1] + np.sign(cos_alpha[1]) * d[2]
        arm_link = (a[2], -np.sign(cos_alpha[1]) * np.sign(sin_alpha[2]) * d[3])
    elif parallel[2]:
        kind = UR
        lateral = d[1] + np.sign(cos_alpha[1]) * d[2] + \
            np.sign(cos_alpha[1] * cos_alpha[2]) * d[3]
        arm_link = (a[2], 0.0)
        need.append((not small(a[2]), "joint 4's axis lies on joint 3's"))
    else:
        need.append((False, "joints 4 to 6 are neither a spherical wrist nor "
                            "a UR-like wrist"))
    if kind == SPHERICAL:
        need.append((math.hypot(*arm_link) > TOLERANCE,
                     "the wrist centre lies on joint 3's axis"))
    for ok, why in need:
        if not ok:
            raise NoClosedForm(f"no closed form: {why}")
    geometry = np.zeros(kernel.SIZE)
    geometry[kernel.KIND] = kernel.SPHERICAL if kind == SPHERICAL else kernel.UR
    geometry[kernel.SIGMA1] = np.sign(sin_alpha[0])
    geometry[[kernel.A1, kernel.A2, kernel.A3, kernel.B3]] = (a[0], a[1]) + arm_link
    geometry[kernel.EPS2] = np.sign(cos_alpha[1])
    geometry[kernel.KAPPA] = np.sign(cos_alpha[1] * cos_alpha[2])
    geometry[kernel.LATERAL] = lateral
    geometry[kernel.D5] = d[4]
    geometry[kernel.SIGMA4] = np.sign(sin_alpha[3])
    geometry[kernel.SIGMA5] = np.sign(sin_alpha[4])
    for at, values in ((kernel.THETA, theta), (kernel.COS_ALPHA, cos_alpha),
                       (kernel.SIN_ALPHA, sin_alpha), (kernel.A, a), (kernel.D, d)):
        geometry[at:at + 6] = values
    geometry[kernel.BASE_INV:kernel.BASE_INV + 12] = _stored(dq_quaternion_conjugate(base))
    geometry[kernel.TOOL:kernel.TOOL + 12] = _stored(tool)
    geometry[kernel.TOOL_INV:kernel.TOOL_INV + 12] = _stored(dq_quaternion_conjugate(tool))
    length = math.sqrt(arm_link[0] ** 2 + arm_link[1] ** 2)
    geometry[[kernel.ELBOW_SCALE, kernel.LENGTH, kernel.COS_LINK, kernel.SIN_LINK]] = (
        1.0 / (2.0 * a[1] * length), length, arm_link[0] / length, arm_link[1] / length)
    return kind, geometry


def _stored(dq):
    """Rotation (row by row) and translation of a unit dual quaternion."""
    rotation, x, y, z = pose_of(dq)
    return np.array(rotation + (x, y, z))
