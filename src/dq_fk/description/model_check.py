"""Does a URDF describe the same kinematics as a DH table?

Both models are evaluated at seeded random configurations within the DH
limits; for every DH frame the worst position and rotation error says
where they disagree. URDF joints are matched to DH joints by name; DH
frames to URDF links by the names ``dq-fk urdf`` gives them unless told.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..algebra.dual_quaternion import dq_multiply, dq_quaternion_conjugate, position
from ..algebra.errors import InputError
from ..kinematics.dh_convention import PRISMATIC
from .dh_urdf_names import TOOL_LINK, link_name

# Joints without finite limits are sampled over half a turn either way
# (-pi..pi: one whole turn in all).
_UNBOUNDED = math.pi
# Limits beyond this (rad or m) are sampled within it: a range of 1e308
# overflows the sampler, and no table is checked anywhere near there.
_WIDEST = 1e6


@dataclass(frozen=True)
class FrameError:
    frame: str
    position_error: float   # metres
    rotation_error: float   # radians
    worst_q: np.ndarray     # the DH configuration with the larger error

    def worst(self):
        return max(self.position_error, self.rotation_error)


def default_frames(chain, tree):
    """URDF links of DH frames 0..n, and the tool when the URDF has one."""
    frames = [link_name(i) for i in range(chain.dof + 1)]
    if TOOL_LINK in tree.link_names:
        frames.append(TOOL_LINK)
    return frames


def compare(chain, tree, frames=None, samples=1000, seed=0):
    """``[FrameError]`` for DH frames 1..n (and the tool), in DH frame 0.

    ``frames`` names the URDF links of DH frames 0..n and, optionally, the
    tool, in that order.
    """
    frames = frames or default_frames(chain, tree)
    if len(frames) not in (chain.dof + 1, chain.dof + 2):
        raise InputError(f"frames: expected {chain.dof + 1} links (DH frames "
                         f"0..{chain.dof}) and optionally the tool, got "
                         f"{len(frames)}")
    columns = _joint_columns(chain, tree)
    missing = [f for f in frames if f not in tree.link_names]
    if missing:
        raise InputError(f"{tree.source}: no link {missing[0]!r} for DH frame "
                         f"{frames.index(missing[0])}; name the URDF's links "
                         f"of DH frames 0..{chain.dof} with --frames")
    indices = [tree.link_index(f) for f in frames]
    rng = np.random.default_rng(seed)
    low = np.where(np.isfinite(chain.lower_limits), chain.lower_limits, -_UNBOUNDED)
    high = np.where(np.isfinite(chain.upper_limits), chain.upper_limits, _UNBOUNDED)
    low, high = np.clip(low, -_WIDEST, _WIDEST), np.clip(high, -_WIDEST, _WIDEST)
    q = rng.uniform(low, high, (samples, chain.dof))
    q_tree = np.zeros((samples, len(tree.joint_names)))
    q_tree[:, columns] = q

    base_inverse = dq_quaternion_conjugate(chain.base)
    dh = dq_multiply(base_inverse, chain.fk_all(q))
    if len(frames) == chain.dof + 2:
        dh = np.concatenate([dh, dq_multiply(base_inverse, chain.fk(q))[:, None]], 1)
    links = tree.fk(q_tree)
    urdf_base_inverse = dq_quaternion_conjugate(links[:, indices[0]])
    urdf = dq_multiply(urdf_base_inverse[:, None], links[:, indices[1:]])
    return [_frame_error(name, dh[:, k], urdf[:, k], q)
            for k, name in enumerate(frames[1:])]


def _joint_columns(chain, tree):
    """Where each DH joint's value goes among the tree's joint values."""
    missing = [n for n in chain.joint_names if n not in tree.joint_names]
    if missing:
        raise InputError(f"{tree.source}: the DH table's joints "
                         f"{', '.join(missing)} are not movable joints of the "
                         f"URDF (its joints: {', '.join(tree.joint_names)})")
    for joint in chain.joints:
        urdf_type = tree.joints_by_name[joint.name].type
        if (joint.type == PRISMATIC) != (urdf_type == PRISMATIC):
            raise InputError(f"{tree.source}: joint {joint.name!r} is "
                             f"{joint.type} in the DH table, {urdf_type} in "
                             f"the URDF")
    return [tree.joint_names.index(n) for n in chain.joint_names]


def _frame_error(name, dh, urdf, q):
    position_error = np.linalg.norm(position(dh) - position(urdf), axis=-1)
    relative = dq_multiply(dq_quaternion_conjugate(dh), urdf)[:, :4]
    rotation_error = 2.0 * np.arctan2(np.linalg.norm(relative[:, 1:], axis=-1),
                                      np.abs(relative[:, 0]))
    worst = int(np.argmax(np.maximum(position_error, rotation_error)))
    return FrameError(name, float(position_error.max()),
                      float(rotation_error.max()), q[worst])
