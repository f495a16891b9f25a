"""Which configuration of the arm a program's moves take (``task_space``).

A ``MoveJoint`` to a pose is solved in its configuration (any labels of
``arm_configurations``), the solution nearest the joint values it starts
from: on an arm with a closed form by it, elsewhere (no configuration
given) by the numerical search from there. A task move on an arm with a
closed form keeps the shoulder, elbow and wrist of its start at every knot
(``kept``); a configuration it is given must be its start's, since a
straight line or an arc cannot change it.
"""

from ..algebra.dual_quaternion import dq_from_rotation_translation
from ..algebra.errors import InputError
from .program_segments import MoveLinear


def asked(segment):
    """The labels a move asks for (``{}``: none)."""
    return {} if segment.configuration is None else segment.configuration[1]


def joint_target(tool, segment, q, fail):
    """The joint values (the tool model's order) of a ``MoveJoint`` to a
    pose from ``q`` (same order); else raises ``fail(why)``."""
    position, rotation = segment.target
    here = tool.pose(q)
    target = dq_from_rotation_translation(here[:4] if rotation is None else rotation,
                                          position)
    if not tool.closed_form:
        result = tool.ik(target, q)
        if not result.success:
            raise fail(f"the pose is {result.status} (the closest pose found "
                             f"is {result.position_error:.3g} m and "
                             f"{result.rotation_error:.3g} rad away)")
        return result.q
    result = tool.ik(target, q, configuration=asked(segment))
    if not result.success:
        wanted = " ".join(str(v) for v in asked(segment).values())
        reach = ", ".join(tool.reaching(target, q)) or "none (out of reach within the limits)"
        raise fail(f"{segment.configuration[0]}: no solution in {wanted} "
                         f"within the limits; configurations that reach the pose: {reach}")
    return result.q


def kept(tool, segment, q, fail):
    """The shoulder, elbow and wrist a task move from ``q`` (the tool
    model's order) keeps on an arm with a closed form (None elsewhere);
    raises ``fail(why)`` if it asks for others."""
    if not tool.closed_form:
        return None
    labels = tool.configuration_of(q)
    other = {k: v for k, v in asked(segment).items() if labels[k] != v}
    if other:
        kind = "straight line" if isinstance(segment, MoveLinear) else "circular arc"
        raise fail(f"{segment.configuration[0]}: asks for "
                         f"{' '.join(other.values())}, but the segment starts in "
                         f"{' '.join(labels.values())} and a {kind} keeps the "
                         f"configuration (move_joint to a pose in it first)")
    return labels


def check_model(tool, segments, source):
    """``InputError`` if a move asks for a configuration and the model has
    no closed form, naming the field and why."""
    asking = [s for s in segments if getattr(s, "configuration", None) is not None]
    if asking and not tool.closed_form:
        raise InputError(f"{source}: {asking[0].label}: {asking[0].configuration[0]}: "
                         f"needs an arm with a closed form, and this model has none: "
                         f"{tool.no_closed_form}")


def needs_model(segment):
    """Does the move need the robot's kinematics to find its joint values?"""
    return getattr(segment, "target", None) is not None

