"""Denavit-Hartenberg chains in unit dual quaternions (paper eqs. 9-18).

Standard DH (``DHChain``): the pose of frame ``i`` in frame ``i-1`` is
``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, in dual quaternions
``h_z(theta_i, d_i) * h_x(a_i, alpha_i)`` (eq. 17). Modified DH after Craig
(``ModifiedDHChain``): ``Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)``,
i.e. ``h_x * h_z``, with row ``i`` of the table holding
``alpha_{i-1}, a_{i-1}, theta_i, d_i``.

A revolute joint adds its value to ``theta_offset``; a prismatic joint adds
its value to ``d`` and keeps ``theta = theta_offset``.
"""

import math
from dataclasses import dataclass

import numpy as np

from . import kernel_codegen
from ._checks import as_array, joint_values
from .dual_quaternion import IDENTITY, dq_multiply
from .errors import InputError

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)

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


def h_z(theta, d):
    """``Rz(theta) Tz(d)`` as a unit dual quaternion (eqs. 10, 13, 15)."""
    theta, d = np.broadcast_arrays(np.asarray(theta, dtype=float),
                                   np.asarray(d, dtype=float))
    c, s = np.cos(0.5 * theta), np.sin(0.5 * theta)
    zero = np.zeros_like(c)
    # Real part (c, 0, 0, s); dual part 0.5 * (0, 0, 0, d) * real part.
    return np.stack([c, zero, zero, s, -0.5 * d * s, zero, zero, 0.5 * d * c],
                    axis=-1)


def h_x(a, alpha):
    """``Tx(a) Rx(alpha)`` as a unit dual quaternion (eqs. 12, 14, 16)."""
    a, alpha = np.broadcast_arrays(np.asarray(a, dtype=float),
                                   np.asarray(alpha, dtype=float))
    c, s = np.cos(0.5 * alpha), np.sin(0.5 * alpha)
    zero = np.zeros_like(c)
    # Real part (c, s, 0, 0); dual part 0.5 * (0, a, 0, 0) * real part.
    return np.stack([c, s, zero, zero, -0.5 * a * s, 0.5 * a * c, zero, zero],
                    axis=-1)


class DHChain:
    """A serial chain described by a standard DH table.

    ``base`` is the pose of DH frame 0 in the robot's base frame and ``tool``
    the pose of the tool in DH frame n (unit dual quaternions, default
    identity). ``fk`` gives the tool in the base frame; ``fk_all`` gives DH
    frames 1..n in the base frame.
    """

    convention = "standard"

    def __init__(self, joints, base=None, tool=None, name="", source=""):
        self.joints = tuple(joints)
        if not self.joints:
            raise InputError(f"{source or 'DH chain'}: no joints")
        names = [j.name for j in self.joints]
        duplicated = sorted({n for n in names if names.count(n) > 1})
        if duplicated:
            raise InputError(f"{source or 'DH chain'}: joint names repeat: "
                             f"{', '.join(duplicated)}")
        self.base = self._pose_argument(base, "base")
        self.tool = self._pose_argument(tool, "tool")
        self.name = name
        self.source = source
        self.named_configurations = {}
        self._kernels = {}

    @classmethod
    def from_yaml(cls, path):
        """The chain of a DH table file (see ``config/lirl15_dh.yaml``)."""
        from .dh_table import load_dh_table
        return load_dh_table(path, expected_convention=cls.convention)

    @staticmethod
    def _pose_argument(pose, what):
        if pose is None:
            return IDENTITY.copy()
        pose = as_array(pose, 8, what)
        if pose.shape != (8,) or not np.all(np.isfinite(pose)):
            raise InputError(f"{what}: expected 8 finite numbers")
        if abs(np.linalg.norm(pose[:4]) - 1) > 1e-9 or \
                abs(np.dot(pose[:4], pose[4:])) > 1e-9:
            raise InputError(f"{what}: not a unit dual quaternion")
        return pose

    @property
    def dof(self):
        return len(self.joints)

    @property
    def joint_names(self):
        return [j.name for j in self.joints]

    @property
    def lower_limits(self):
        return np.array([j.lower for j in self.joints])

    @property
    def upper_limits(self):
        return np.array([j.upper for j in self.joints])

    # -- the paper's algorithm, factor by factor ---------------------------

    def _joint_parameters(self, q):
        """``theta``, ``d`` per joint for ``q`` of shape ``(..., n)``."""
        theta = np.array([j.theta_offset for j in self.joints]) + 0.0 * q
        d = np.array([j.d for j in self.joints]) + 0.0 * q
        revolute = np.array([j.type == REVOLUTE for j in self.joints])
        theta = np.where(revolute, theta + q, theta)
        d = np.where(revolute, d, d + q)
        return theta, d

    def _link(self, theta, d, a, alpha):
        return dq_multiply(h_z(theta, d), h_x(a, alpha))

    def links(self, q):
        """``dq_{i-1,i}`` of every joint (eq. 17): ``(n, 8)`` or ``(N, n, 8)``.

        The pose of DH frame ``i`` in DH frame ``i-1``; no base or tool.
        """
        q = self.check_configuration(q)
        theta, d = self._joint_parameters(q)
        a = np.array([j.a for j in self.joints])
        alpha = np.array([j.alpha for j in self.joints])
        return self._link(theta, d, a, alpha)

    # -- generated kernels -------------------------------------------------

    def _factors(self, state, program, joint, index):
        """Multiply ``state`` by joint ``index``'s factors, standard DH."""
        rz, dz = self._joint_symbols(program, joint, index)
        state.rotate(rz)
        state.translate([joint.a, 0.0, dz])
        state.rotate(self._rx(joint.alpha))

    @staticmethod
    def _rx(alpha):
        return [math.cos(0.5 * alpha), math.sin(0.5 * alpha), 0.0, 0.0]

    @staticmethod
    def _joint_symbols(program, joint, index):
        """The rotation about z and the offset along z of one joint."""
        q = (1.0, f"q{index}")
        if joint.type == REVOLUTE:
            half = program.add([program.scale(q, 0.5),
                                0.5 * joint.theta_offset])
            half = (1.0, program.materialize(half))
            return ([program.function("cos", half), 0.0, 0.0,
                     program.function("sin", half)], joint.d)
        half = 0.5 * joint.theta_offset
        return ([math.cos(half), 0.0, 0.0, math.sin(half)],
                program.add([q, joint.d]))

    def _kernel(self, output, backend):
        """The generated function for ``output`` ("dq", "pose", "frames")."""
        key = (output, backend)
        if key not in self._kernels:
            program = kernel_codegen.Program(
                [f"q{i}" for i in range(self.dof)])
            state = kernel_codegen.DualQuaternionState(program, self.base)
            for index, joint in enumerate(self.joints):
                self._factors(state, program, joint, index)
                if output == "frames":
                    for value in state.components():
                        program.output(value)
            if output != "frames":
                state.transform(self.tool)
                values = (state.components() if output == "dq" else
                          state.position() + state.p)
                for value in values:
                    program.output(value)
            self._kernels[key] = kernel_codegen.render(
                program, f"{output}_{backend}", backend)
        return self._kernels[key]

    def _evaluate(self, q, output, width):
        q = self.check_configuration(q)
        if q.ndim == 1:
            return np.array(self._kernel(output, "scalar")(*q.tolist()))
        out = kernel_codegen.run_batch(self._kernel(output, "numpy"),
                                       q.reshape(-1, self.dof), width)
        return out.reshape(q.shape[:-1] + (width,))

    def fk(self, q):
        """Tool pose in the base frame: ``(8,)`` for ``(n,)``, ``(N, 8)`` for ``(N, n)``."""
        return self._evaluate(q, "dq", 8)

    def fk_all(self, q):
        """DH frames 1..n in the base frame: ``(n, 8)`` or ``(N, n, 8)``."""
        frames = self._evaluate(q, "frames", 8 * self.dof)
        return frames.reshape(frames.shape[:-1] + (self.dof, 8))

    def pose(self, q):
        """Tool position ``(x, y, z)`` and quaternion ``(w, x, y, z)``.

        The fast single-configuration call: ``q`` is a sequence of ``n``
        finite numbers, the result two tuples of floats.
        """
        try:
            values = [float(v) for v in q]
        except (TypeError, ValueError):
            self.check_configuration(q)
            raise
        if len(values) != self.dof or not math.isfinite(sum(values)):
            self.check_configuration(values)
        out = self._kernel("pose", "scalar")(*values)
        return out[:3], out[3:]

    # -- input checks -------------------------------------------------------

    def check_configuration(self, q):
        """``q`` as a float array ``(..., n)``, or ``InputError`` naming the joint."""
        return joint_values(q, self.joint_names)


class ModifiedDHChain(DHChain):
    """A serial chain described by a modified (Craig) DH table."""

    convention = "modified"

    def _link(self, theta, d, a, alpha):
        return dq_multiply(h_x(a, alpha), h_z(theta, d))

    def _factors(self, state, program, joint, index):
        rz, dz = self._joint_symbols(program, joint, index)
        state.rotate(self._rx(joint.alpha))
        state.translate([joint.a, 0.0, 0.0])
        state.rotate(rz)
        state.translate([0.0, 0.0, dz])
