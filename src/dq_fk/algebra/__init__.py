"""The algebra room: quaternions, dual quaternions and the paper's types.

Holds the arithmetic on ``(..., 4)`` quaternion and ``(..., 8)`` dual
quaternion arrays (``quaternion``, ``dual_quaternion``), the paper's
TransformDualQuaternion types with an overloaded ``*``
(``transform_dual_quaternion``), the ``InputError`` every layer raises
(``errors``) and the shape checks at public entry points (``checks``).

Imports: numpy and nothing else of ours; every other room builds on this
one. A new function of rotations or rigid transforms that knows nothing of
robots goes here.
"""
