"""The description room: robot and motion files in, robot descriptions out.

Holds the file toolkit every reader shares (``files``: size caps, the field
reader that names file and field in each error, the atomic write),
``package://`` resolution (``resources``), DH tables in YAML (``dh_yaml``),
URDF reading (``urdf_reader``: the kinematics, as urdfdom reads them; the
XML and its numbers in ``urdf_xml``; the elements that do not affect
kinematics, looked over for warnings, in ``urdf_other_elements``),
trajectory files (``trajectory_files``; the pose fields that programs
and scenes share in ``pose_fields``; a program's timing fields in
``program_timing_fields``), joint limits files (``joint_limits_file``), the collision room's files
(``urdf_collisions``: a URDF's ``<collision>`` elements; ``mesh_files``;
``sphere_files``; ``scene_files``; ``srdf``; ``collision_files`` puts a
``CollisionModel`` together from them), the
URDF written from a DH table (``urdf_from_dh``, with its frame names in
``dh_urdf_names``), the comparison of a URDF with a DH table
(``model_check``).

Imports: ``dq_fk.algebra``, ``dq_fk.kinematics`` and ``dq_fk.collision``
(whose shapes and scenes the readers make), never ROS. Importing
this room registers its readers with ``kinematics.file_readers``. A new file
format, or a new way of checking one model against another, goes here.
"""

from . import (collision_files, dh_yaml, scene_files,  # noqa: F401  (registration)
               trajectory_files, urdf_reader)
