"""The kinematics room: robot models and what is computed from them.

Holds the DH conventions (``dh_convention``, defined once), DH chains
(``dh_chain``), URDF-shaped kinematic trees (``kinematic_tree``), the
kernels generated per model behind their forward kinematics and Jacobians
(``kernels/``, ``jacobians``), inverse kinematics (``inverse_kinematics``;
in closed form with the arm's configurations: ``closed_form_arms``,
``closed_form_ik``, ``arm_configurations``; for a URDF tree's chain,
read as a DH table, ``tree_dh`` and ``tree_ik``),
joint-space trajectories as sampled in time (``trajectory``), robot
programs (``task_space``, with ``program_segments``: the moves, and
``program_events``: attach and detach), their moves made as fast as the
joint limits allow (``joint_limits``; ``program_timing`` on
``retiming``: TOPP-RA, toppra from PyPI, imported only when asked), and
trajectories as a joint trajectory controller takes and interpolates them
(``trajectory_points``, ``joint_splines``).

Imports: ``dq_fk.algebra``, numpy (and toppra), nothing else of ours. Kinematics knows
no file format: ``dq_fk.description`` reads the files and plugs its readers
into ``file_readers``, so ``DHChain.from_yaml`` and
``KinematicTree.from_file`` work without an import upwards. A new model, a
new kind of kernel or a new quantity computed from joint values (a Jacobian,
inverse kinematics) goes here.
"""
