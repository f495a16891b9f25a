"""How far, how fast, how hard each joint may move: ``JointLimits``.

Position limits come from the model (the URDF's ``<limit lower upper>``, the
DH table's ``lower``/``upper``), velocity limits from the URDF's ``<limit
velocity>``; acceleration and jerk limits only from a MoveIt-style
``joint_limits.yaml`` (``dq_fk.description.joint_limits_file``), whose
values override the model's, as MoveIt's do. A limit not given is ``inf``.
Values are rad, rad/s, rad/s^2, rad/s^3 for rotating joints, m and m/s...
for prismatic ones, in the order of ``names``.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from ..algebra.errors import InputError

KINDS = ("position", "velocity", "acceleration", "jerk")


@dataclass(frozen=True)
class JointLimits:
    names: tuple
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    # where each kind of limit was read, for the report: {kind: source}
    sources: dict = field(default_factory=dict)

    @classmethod
    def of(cls, joints, overrides=None, source="the model"):
        """The limits of ``joints`` (objects with ``name``, ``lower``,
        ``upper`` and, optionally, ``velocity``), then ``overrides``:
        ``{joint: {kind or "lower"/"upper": value}}`` (a limits file's,
        ``source`` its name), which must name only those joints."""
        joints = list(joints)
        names = tuple(j.name for j in joints)
        table = {"lower": [j.lower for j in joints], "upper": [j.upper for j in joints],
                 "velocity": [getattr(j, "velocity", math.inf) for j in joints],
                 "acceleration": [math.inf] * len(joints), "jerk": [math.inf] * len(joints)}
        sources = {"position": "the model", "velocity": "the model"}
        overrides = overrides or {}
        unknown = sorted(set(overrides) - set(names))
        if unknown:
            raise InputError(f"{source}: joint_limits: {', '.join(unknown)}: not a "
                             f"joint of the robot (it has {', '.join(names)})")
        for i, name in enumerate(names):
            for key, value in overrides.get(name, {}).items():
                table[key][i] = float(value)
                sources["position" if key in ("lower", "upper") else key] = source
        for i, name in enumerate(names):
            if not table["lower"][i] <= table["upper"][i]:
                raise InputError(f"{source}: joint_limits.{name}: min_position "
                                 f"{table['lower'][i]:g} is above max_position "
                                 f"{table['upper'][i]:g}")
        arrays = {key: np.array(values, dtype=float) for key, values in table.items()}
        for array in arrays.values():
            array.flags.writeable = False
        return cls(names, sources=sources, **arrays)

    def of_kind(self, kind):
        """``(lower (n,), upper (n,))`` of a kind of ``KINDS``: the position
        limits, or minus and plus the others."""
        if kind == "position":
            return self.lower, self.upper
        bound = getattr(self, kind)
        return -bound, bound

    def select(self, names):
        """The limits of ``names`` (joints of these limits), in that order."""
        index = [self.names.index(n) for n in names]
        return JointLimits(tuple(names), *(getattr(self, k)[index] for k in
                                           ("lower", "upper", "velocity",
                                            "acceleration", "jerk")),
                           sources=dict(self.sources))
