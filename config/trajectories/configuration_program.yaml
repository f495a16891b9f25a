# LIRL15 picks a part up in one configuration of the arm and puts it down
# in another, the tool pointing straight down throughout: the program works
# with the shoulder in front, the elbow up and the wrist not flipped; the
# start and the joint moves go to poses, each solved in its configuration by
# the closed form; the straight lines keep their start's configuration at
# every knot (a line that had to leave it would be refused, naming the
# segment and the time). The place is approached with the wrist flipped
# (joint_4 turned half a turn, joint_5 the other way), asked for on the
# joint move that goes there and on the lines from it; the last joint move
# goes back over the pick in the program's configuration, where the program
# starts, so it loops without a jump. A configuration needs a model with a
# closed form: LIRL15's DH table or its URDF.
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
interpolation: quintic
configuration: {shoulder: front, elbow: up, wrist: noflip}
segments:
  - move_joint: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0]}               # over the pick
  - move_linear: {position: [0.9, -0.3, 0.10], speed: 0.25}                   # approach
  - wait: {duration: 0.5}                                                      # grip
  - move_linear: {position: [0.9, -0.3, 0.35], speed: 0.25}                   # retreat
  - move_joint: {position: [0.9, 0.05, 0.35], rpy: [180, 0, 0], duration: 2.5,
                 configuration: {wrist: flip}}                                 # over the place
  - move_linear: {position: [0.9, 0.05, 0.10], speed: 0.25, configuration: {wrist: flip}}
  - wait: {duration: 0.5}                                                      # release
  - move_linear: {position: [0.9, 0.05, 0.35], speed: 0.25, configuration: {wrist: flip}}
  - move_joint: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], duration: 2.5}  # back
