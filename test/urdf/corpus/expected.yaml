# What each URDF of this corpus must give (test/test_urdf_corpus.py,
# test/ros/urdf_corpus.test). One file, one feature of published robot
# descriptions, written for these tests.
#
#   refused:       the start of the message after "<source>: " (absent: accepted)
#   warnings:      a piece of each of the tree's urdf_warnings, in order
#                  (absent: no warnings)
#   missing_meshes: how many mesh files dq-fk check reports missing
#   check_urdf:    "accepts" where urdfdom's check_urdf takes what dq_fk
#                  refuses on purpose (absent: check_urdf agrees with dq_fk)
#   rsp_unset:     joints robot_state_publisher publishes no transform for,
#                  though the URDF defines their value

declaration_utf8: {}
declaration_utf8_upper_case: {}
declaration_ascii: {}
byte_order_mark: {}
prolog_comments_and_instructions: {}
xacro_output: {}
gazebo_elements: {}
transmission_old_style: {}
transmission_new_style: {}
transmission_without_type:
  warnings:
    - "transmission 'steer_transmission' has no type"
    - "transmission 'wheel_transmission' has no type"
materials_by_name:
  warnings:
    - "link 'hand': <visual>: material 'chrome': neither a colour nor a texture, and not defined elsewhere"
textures:
  warnings:
    - "material 'skin': <texture> has no filename"
joints_without_limits: {}
continuous_joints: {}
mimic_chain: {}
mimic_chain_reverse_order:
  # robot_state_publisher sets mimic joints in the order of their names, in
  # one pass: a_follower_joint's target z_follower_joint is not set yet.
  rsp_unset: [a_follower_joint]
link_contents_urdfdom_skips:
  warnings:
    - "link 'base_link': <visual> <box> size: expected 3 numbers, but it is missing"
    - "link 'base_link': <collision> <geometry>: unknown shape <capsule>"
    - "link 'base_link': <inertial> <mass> value: expected a number, but it is missing"
    - "link 'upper': <visual> <origin> xyz: expected 3 numbers, got '0 0'"
    - "link 'upper': <visual> <mesh> filename: expected a file name, but it is missing"
    - "link 'upper': <inertial> has no <inertia>"
    - "link 'lower': <visual> has no <geometry>"
missing_meshes:
  missing_meshes: 5

mimic_missing_target:
  refused: "joint 'right_finger_joint' mimics 'gripper_finger_joint', which is not a joint of this URDF"
  check_urdf: accepts
floating_joint:
  refused: "joint 'world_to_base': type 'floating' is not supported: joint states cannot move a floating joint, and robot_state_publisher publishes no transform for it; remove the joint and the links above it and publish 'world' -> 'base_link' from the node that knows that pose"
  check_urdf: accepts
planar_joint:
  refused: "joint 'floor_to_puck': type 'planar' is not supported: joint states cannot move a planar joint (robot_state_publisher publishes it fixed at its origin); model it as two prismatic joints and a revolute joint"
  check_urdf: accepts
revolute_without_limit:
  refused: "joint 'joint_1': revolute joint has no <limit>"
limit_without_velocity:
  refused: "joint 'joint_1': <limit> has no velocity"
origin_with_two_numbers:
  refused: "joint 'joint_1': <origin> xyz: expected 3 numbers, got '0.1 0.2'"
parent_link_missing:
  refused: "joint 'joint_1' names parent link 'base', which does not exist"
dynamics_without_values:
  refused: "joint 'joint_1': <dynamics> has neither damping nor friction"
material_defined_twice:
  refused: "material 'steel' is defined twice at the top level"
