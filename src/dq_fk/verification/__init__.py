"""The verification room: will a robot program run safely, and how fast?

``verify`` (``verify.py``) checks a program or joint trajectory before it
runs: collisions along the whole motion, not only at samples
(``sweep``: conservative advancement over ``motion``'s exact joint travel),
the joints' position, velocity, acceleration and jerk limits
(``limit_checks``), how near it comes to a singularity, and its cycle time;
``report`` holds the result, as a table and as JSON.

Imports: ``dq_fk.algebra``, ``dq_fk.kinematics``, ``dq_fk.collision`` and
``dq_fk.description`` (the limits files), never ROS. A new check of a
program before it runs goes here.
"""

from .verify import verify

__all__ = ["verify"]
