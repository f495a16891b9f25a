"""The ``configuration:`` fields of a program file (``trajectory_files``)::

    configuration: {shoulder: front, elbow: up, wrist: noflip}   # the program's
    segments:
      - move_joint: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0]}   # the start
      - move_joint: {position: [0.9, 0.3, 0.35], rpy: [180, 0, 0], duration: 2,
                     configuration: {wrist: flip}}                    # this move's
      - move_linear: {position: [0.9, 0.3, 0.10], speed: 0.25}

A configuration names any of ``shoulder`` (front, back), ``elbow`` (up,
down), ``wrist`` (noflip, flip) and ``turns`` (a whole number per joint),
as ``kinematics.arm_configurations`` defines them, and needs an arm with a
closed form. A move's configuration is that of its target (what an
industrial controller's confdata is); the labels it does not give are
the program's. A ``move_joint`` to a pose solves its target in it; one to
joint values has the configuration of those and takes none. A
``move_linear`` or ``move_circular`` keeps its start's shoulder, elbow and
wrist at every knot (the turns follow by continuity, so it takes no
``turns``), and is refused when its configuration is not its start's.
"""

from ..algebra.errors import InputError
from ..kinematics import arm_configurations

FIELD = "configuration"
DOF = 6   # (the closed form solves six-joint arms)
# What ``arm_configurations.wanted`` says is expected, as the file shows it.
_VALID = ", ".join(f"{name}: {' | '.join(values)}"
                   for name, values in arm_configurations.CHOICES.items())


def read_configuration(reader, body, where, turns=True):
    """``(name, {label: value})`` of ``body``'s configuration (``where``:
    its field, ``""`` at the top level; ``name`` what messages after the
    move's label call it), or None without one; ``turns``: whether this
    move takes turns."""
    if FIELD not in body:
        return None
    field = f"{where}.{FIELD}" if where else FIELD
    try:
        asked = arm_configurations.wanted(body[FIELD], DOF)
    except InputError as error:
        # ("configuration.elbow: expected ..." -> that field of this move)
        inner, _, message = str(error).partition(": ")
        reader.fail(field + inner[len(FIELD):], f"{message} (valid: {_VALID}, "
                                                f"turns: {DOF} whole numbers)")
    if "turns" in asked and not turns:
        reader.fail(f"{field}.turns", "a move_linear or move_circular keeps its "
                                      "start's turns by continuity; give turns on "
                                      "a move_joint to a pose")
    return (FIELD if where else f"the program's {FIELD}"), asked


def move_configuration(own, program, turns=True):
    """A move's configuration: the ``program``'s labels (without the turns
    on a move that takes none), those of its ``own`` in their place."""
    if program is None:
        return own
    name, asked = program if own is None else own
    labels = {k: v for k, v in program[1].items() if turns or k != "turns"}
    labels.update({} if own is None else own[1])
    return (name, labels) if labels else None
