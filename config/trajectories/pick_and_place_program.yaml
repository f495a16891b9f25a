# LIRL15 picks a part up and puts it down elsewhere, written as a robot
# program: the tool points straight down throughout, goes over the part at
# (0.9, -0.3) m, approaches it in a straight line down to 0.10 m, waits
# while the gripper closes, retreats straight up to 0.35 m, carries the
# part in a straight line to over (0.3, 0.8) m, puts it down in a straight
# line, waits while the gripper opens, retreats, and goes home in joint
# space, so it loops without a jump. The heading of the part stays the
# same (yaw 0) all the way. From the grip to the release the arm carries
# the part (the object "part" of config/scenes/lirl15_cell.yaml): attach
# and detach take no time, and the collision checks move the part with
# tool0 between them.
#
# Inverse kinematics runs when the file is loaded; the tool stays within
# 1e-9 m of every line. config/trajectories/pick_and_place.yaml is the same
# task as joint-space waypoints, solved beforehand and rounded.
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
interpolation: quintic   # stop at the end of each segment, as a gripper needs
segments:
  - move_joint: {positions: [0, 0, 0, 0, 90, 0]}                                  # home
  - move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], duration: 2.5}  # over the pick
  - move_linear: {position: [0.9, -0.3, 0.10], speed: 0.25}                     # approach
  - wait: {duration: 0.5}                                                        # grip
  - attach: {object: part, link: tool0}
  - move_linear: {position: [0.9, -0.3, 0.35], speed: 0.25}                     # retreat
  - move_linear: {position: [0.3, 0.8, 0.35], duration: 2.5}                     # carry, over the place
  - move_linear: {position: [0.3, 0.8, 0.10], speed: 0.25}                      # approach
  - wait: {duration: 0.5}                                                        # release
  - detach: {object: part}
  - move_linear: {position: [0.3, 0.8, 0.35], speed: 0.25}                      # retreat
  - move_joint: {positions: [0, 0, 0, 0, 90, 0], duration: 2.5}                  # home
