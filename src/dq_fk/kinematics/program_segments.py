"""The moves of a robot program (``kinematics.task_space`` samples them):
``MoveJoint``, ``MoveLinear``, ``MoveCircular`` and ``Wait``.

A move takes its ``duration`` (s) or, for the task-space moves, its path's
length at ``speed`` (m/s, on average); or, with ``fastest`` set, the
shortest time its path takes within the joints' velocity and acceleration
limits, those limits times ``fastest`` and ``fastest^2`` (the ``scale``,
0 to 1: 0.5 takes twice as long). Its duration or speed, if given, then
only sets how densely its path is sampled (``task_space.NOMINAL_SPEED``).

A ``configuration`` is ``(field, {label: value})`` (labels of
``arm_configurations.wanted``; the field names it in messages), or None:
the configuration of a ``MoveJoint``'s pose ``target`` (then ``positions``
is empty), or the one a task move keeps (``program_configuration``).
"""

from dataclasses import dataclass

import numpy as np


@dataclass
class MoveJoint:
    label: str
    positions: dict          # joint name -> rad or m
    duration: float
    fastest: float = None     # None, or the scale of the limits
    target: tuple = None      # or (position (m), quaternion or None): a pose
    configuration: tuple = None


@dataclass
class MoveLinear:
    label: str
    position: np.ndarray      # m, base frame
    rotation: np.ndarray      # unit quaternion (w, x, y, z), or None: keep it
    duration: float = None
    speed: float = None       # m/s
    fastest: float = None
    configuration: tuple = None


@dataclass
class MoveCircular:
    label: str
    via: np.ndarray
    via_rotation: np.ndarray  # or None: ScLERP straight from start to end
    position: np.ndarray
    rotation: np.ndarray
    duration: float = None
    speed: float = None
    fastest: float = None
    configuration: tuple = None


@dataclass
class Wait:
    label: str
    duration: float


TASK_MOVES = (MoveLinear, MoveCircular)
