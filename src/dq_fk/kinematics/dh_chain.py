"""Denavit-Hartenberg chains in unit dual quaternions (paper eqs. 9-18).

``DHChain`` reads a standard DH table, ``ModifiedDHChain`` a modified
(Craig) one; ``dh_convention`` says what either means. A chain is immutable:
its joints, base and tool are fixed at construction, so the kernels it
generates on first use never go stale.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..algebra.checks import as_array, joint_values
from ..algebra.dual_quaternion import IDENTITY, dq_multiply
from ..algebra.errors import InputError
from . import (closed_form_arms, closed_form_ik, file_readers, inverse_kinematics,
               jacobians)
from .dh_convention import (AXIS_VECTORS, JOINT_TYPES, MODIFIED, REVOLUTE,
                            SCREW_ELEMENTS, STANDARD, moved, row_screws,
                            screw)
from .kernels.kernel_set import KernelSet
from .kernels.program import DualQuaternionState, Program




@dataclass(frozen=True)
class DHJoint:
    """One row of a DH table: metres and radians."""

    name: str
    type: str
    theta_offset: float
    d: float
    a: float
    alpha: float
    lower: float = -math.inf
    upper: float = math.inf

    def __post_init__(self):
        if self.type not in JOINT_TYPES:
            raise InputError(f"joint {self.name!r}: type {self.type!r} is "
                             f"not one of {', '.join(JOINT_TYPES)}")
        for field in ("theta_offset", "d", "a", "alpha"):
            if not math.isfinite(getattr(self, field)):
                raise InputError(f"joint {self.name!r}: {field} is not finite")
        if not self.lower <= self.upper:
            raise InputError(f"joint {self.name!r}: lower limit "
                             f"{self.lower} is above upper limit {self.upper}")


class DHChain:
    """A serial chain described by a standard DH table.

    ``base`` is the pose of DH frame 0 in the robot's base frame and ``tool``
    the pose of the tool in DH frame n (unit dual quaternions, default
    identity). ``fk`` gives the tool in the base frame; ``fk_all`` gives DH
    frames 1..n in the base frame. ``joints``, ``base`` and ``tool`` cannot
    be changed after construction (make a new chain instead).
    """

    convention = STANDARD

    def __init__(self, joints, base=None, tool=None, name="", source=""):
        self._joints = tuple(joints)
        if not self._joints:
            raise InputError(f"{source or 'DH chain'}: no joints")
        names = [j.name for j in self._joints]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise InputError(f"{source or 'DH chain'}: joint names repeat: "
                             f"{', '.join(duplicated)}")
        self._base = self._pose_argument(base, "base")
        self._tool = self._pose_argument(tool, "tool")
        self.name = name
        self.source = source
        self.named_configurations = {}
        self._kernels = KernelSet(self._program, f"{self.convention}_dh")
        self._fk = self._kernels.caller("dq", self.check_configuration)
        self._pose = self._kernels.caller("pose", self.check_configuration, tuples=True)

    @classmethod
    def from_yaml(cls, path):
        """The chain of a DH table file (see ``config/lirl15_dh.yaml``)."""
        return file_readers.read("DH table", path,
                                 expected_convention=cls.convention)

    @staticmethod
    def _pose_argument(pose, what):
        if pose is None:
            pose = IDENTITY.copy()
        else:
            pose = np.array(as_array(pose, 8, what))
            if pose.shape != (8,) or not np.all(np.isfinite(pose)):
                raise InputError(f"{what}: expected 8 finite numbers")
            if abs(np.linalg.norm(pose[:4]) - 1) > 1e-9 or \
                    abs(np.dot(pose[:4], pose[4:])) > 1e-9:
                raise InputError(f"{what}: not a unit dual quaternion")
        pose.flags.writeable = False
        return pose

    @property
    def joints(self):
        return self._joints

    @property
    def base(self):
        return self._base

    @property
    def tool(self):
        return self._tool

    @property
    def dof(self):
        return len(self._joints)

    @property
    def joint_names(self):
        return [j.name for j in self._joints]

    @property
    def lower_limits(self):
        return np.array([j.lower for j in self._joints])

    @property
    def upper_limits(self):
        return np.array([j.upper for j in self._joints])

    # -- the paper's algorithm, factor by factor ---------------------------

    def links(self, q):
        """``dq_{i-1,i}`` of every joint (eq. 17): ``(n, 8)`` or ``(N, n, 8)``.

        The pose of DH frame ``i`` in DH frame ``i-1``; no base or tool.
        """
        q = self.check_configuration(q)
        factors = ([], [])
        for index, joint in enumerate(self._joints):
            for order, row_screw in enumerate(row_screws(self.convention, joint)):
                factors[order].append(screw(row_screw[0],
                                            *moved(row_screw, q[..., index])))
        factors = [np.stack(f, axis=-2) for f in factors]
        return dq_multiply(*factors)

    # -- generated kernels -------------------------------------------------

    def _program(self, output):
        """The program of ``output``: "dq", "pose", "frames" or one of
        ``jacobians``' outputs."""
        program = Program([f"q{i}" for i in range(self.dof)])
        state = DualQuaternionState(program, self._base)
        screws = []   # each joint's frame, for the Jacobians
        for index, joint in enumerate(self._joints):
            q = (1.0, f"q{index}")
            for axis, angle, distance, moving in row_screws(self.convention, joint):
                if moving is not None and jacobians.is_jacobian_output(output):
                    screws.append(jacobians.JointScrew(
                        ((index, 1.0),), joint.type == REVOLUTE,
                        state.copy().components(), AXIS_VECTORS[axis]))
                rotation = _half_angle_rotation(
                    program, axis, angle, q if moving == "angle" else None)
                if moving == "distance":
                    distance = program.add([q, distance])
                translation = [0.0 if u == 0.0 else program.scale(distance, u)
                               for u in AXIS_VECTORS[axis]]
                for element in SCREW_ELEMENTS[axis]:
                    if element == "rotate":
                        state.rotate(rotation)
                    else:
                        state.translate(translation)
            if output == "frames":
                for value in state.components():
                    program.output(value)
        if output == "frames":
            return program
        state.transform(self._tool)
        if jacobians.is_jacobian_output(output):
            return jacobians.add_outputs(program, screws, state, self.dof, output)
        values = (state.pose_components() if output == "dq" else
                  state.origin_position() + state.orientation())
        for value in values:
            program.output(value)
        return program

    def fk(self, q, backend=None):
        """Tool pose in the base frame: ``(8,)`` for ``(n,)``, ``(N, 8)`` for ``(N, n)``.

        ``backend``: "numba" or "numpy" (default: ``DQ_FK_BACKEND``, else
        numba when it is installed).
        """
        return self._fk(q, backend)

    def fk_all(self, q, backend=None):
        """DH frames 1..n in the base frame: ``(n, 8)`` or ``(N, n, 8)``."""
        frames = self._kernels.call("frames", q, self.check_configuration, backend)
        return frames.reshape(frames.shape[:-1] + (self.dof, 8))

    def pose(self, q, backend=None):
        """Tool position ``(x, y, z)`` and quaternion ``(w, x, y, z)``.

        For one configuration two tuples of floats; for ``(..., n)`` two
        arrays ``(..., 3)`` and ``(..., 4)``, from one pass of the kernel.
        """
        out = self._pose(q, backend)
        if isinstance(out, tuple):
            return out[:3], out[3:]
        return out[..., :3], out[..., 3:]

    # -- Jacobians and inverse kinematics (``jacobians``, ``inverse_kinematics``)

    def pose_jacobian(self, q, backend=None):
        """``d fk / d q``: ``(8, n)`` for ``(n,)``, ``(N, 8, n)`` for ``(N, n)``.

        Rows in the component order of ``fk``; column ``i`` is
        ``0.5 xi_i fk(q)``, ``xi_i`` joint ``i``'s screw axis in the base frame.
        """
        return self._matrix("pose_jacobian", q, backend)

    def jacobian(self, q, frame="base", backend=None):
        """Geometric Jacobian ``(6, n)`` (``(N, 6, n)``): linear velocity of the
        tool point (m/s) then angular velocity (rad/s) per unit joint speed,
        in the base frame or, with ``frame="tool"``, in the tool frame."""
        return self._matrix(jacobians.jacobian_output("jacobian", frame), q, backend)

    def manipulability(self, q, backend=None):
        """Yoshikawa's manipulability of the geometric Jacobian: ``()`` or ``(N,)``."""
        return jacobians.manipulability(self.jacobian(q, backend=backend))

    def smallest_singular_value(self, q, backend=None):
        """The geometric Jacobian's smallest singular value: 0 at a singularity."""
        return jacobians.smallest_singular_value(self.jacobian(q, backend=backend))

    def ik(self, target, q0=None, configuration=None, **options):
        """Joint values that put the tool at ``target`` (an ``IKResult``).

        ``target``: a unit dual quaternion ``(8,)`` or ``(N, 8)``, or a pair
        ``(position (3,), quaternion (w, x, y, z))``, batched alike. ``q0``:
        the first seed (default: the middle of the limits). ``options``: see
        ``inverse_kinematics.solve``. A chain with a closed form
        (``closed_form``) answers by it, with the solution nearest ``q0``
        (in ``configuration``: shoulder, elbow, wrist, turns, as
        ``arm_configurations`` defines them), unless ``seeds`` is given:
        then it searches numerically from ``q0`` (``closed_form_ik.routes``).
        """
        closed_form = self.closed_form
        if configuration is not None or closed_form_ik.routes(closed_form, options):
            return closed_form_ik.solve(closed_form or self._require_closed_form(), target,
                                        q0, configuration, **options)
        return inverse_kinematics.solve(self.ik_problem(), target, q0, **options)

    @functools.cached_property
    def closed_form(self):
        """The chain's ``closed_form_ik.ClosedForm``, or None: a 6R arm with a
        spherical wrist or a UR-like one (``closed_form_arms``). (Kept in the
        instance's dict: read by every ``ik`` call, ~60 ns as a property.)"""
        try:
            return closed_form_ik.ClosedForm(self)
        except closed_form_arms.NoClosedForm as why:
            self._no_closed_form = why
        return None

    def ik_all(self, target, q0=None, respect_limits=True, backend=None):
        """Every solution of ``target`` (as ``ik`` takes it) within the limits,
        each turn of a joint that has more: ``closed_form_ik.IKSolutions``.
        ``q0`` gives free joints their values at a singularity. A chain
        without a closed form raises ``NoClosedForm`` saying why."""
        return (self.closed_form or self._require_closed_form()).every(
            target, None if q0 is None else self.check_configuration(q0), respect_limits,
            backend)

    def _require_closed_form(self):
        if self.closed_form is None:
            raise closed_form_arms.NoClosedForm(
                f"{self.name or 'this chain'}: {self._no_closed_form}")
        return self.closed_form

    def _matrix(self, output, q, backend):
        out = self._kernels.call(output, q, self.check_configuration, backend)
        return jacobians.reshape(out, jacobians.OUTPUT_ROWS[output], self.dof)

    def ik_problem(self):
        """The chain as ``inverse_kinematics`` takes it, made once (a model
        does not change)."""
        if not hasattr(self, "_ik_problem"):
            self._ik_problem = inverse_kinematics.Problem(
                self.joint_names, self.lower_limits, self.upper_limits,
                [j.type == REVOLUTE for j in self._joints],
                lambda values, backend: self._kernels.evaluate(
                    jacobians.IK_STEP, values, backend),
                lambda: self._kernels.search(jacobians.IK_STEP))
        return self._ik_problem

    # -- input checks -------------------------------------------------------

    def check_configuration(self, q):
        """``q`` as a float array ``(..., n)``, or ``InputError`` naming the joint."""
        return joint_values(q, self.joint_names)


class ModifiedDHChain(DHChain):
    """A serial chain described by a modified (Craig) DH table."""

    convention = MODIFIED


def _half_angle_rotation(program, axis, angle, q=None):
    """The rotation quaternion by ``angle`` (+ the variable ``q``) about ``axis``."""
    if q is None:
        c, s = math.cos(0.5 * angle), math.sin(0.5 * angle)
    else:
        half = program.add([program.scale(q, 0.5), 0.5 * angle])
        half = (1.0, program.materialize(half))
        c, s = program.function("cos", half), program.function("sin", half)
    return [c] + [0.0 if u == 0.0 else program.scale(s, u)
                  for u in AXIS_VECTORS[axis]]
