"""The collision room: will the robot hit anything?

By concern, as FCL separates them: ``geometry`` (the shapes: box,
cylinder, sphere, half-space, mesh; a part is a shape at a pose in a
body), ``scene`` (named obstacles, and the objects the robot carries),
``placement`` (bodies posed by the kinematics, the pairs that are checked,
and the fast model's arrays), and the queries: the fast model's spheres
(``spheres``, made by ``sphere_fit``) checked in batches on numpy or
compiled (``sphere_checks``, ``compiled``), the exact model asked of FCL
(``exact``), the self-collision rules computed as MoveIt's Setup
Assistant does (``self_collision``), and ``model.CollisionModel``, whose
methods are the API (``collisions``, ``clearance``, ``may_collide``, ...).

Imports: ``dq_fk.algebra`` and ``dq_fk.kinematics`` (the link poses come
from the FK kernels), numpy; python-fcl and numba only when the exact model
or the compiled backend runs. Files (URDF ``<collision>``, mesh files,
sphere YAML, scenes, SRDF) are read by ``dq_fk.description``, which
registers its readers with ``kinematics.file_readers`` as for the other
models. A new shape, query or way of checking geometry goes here.
"""
