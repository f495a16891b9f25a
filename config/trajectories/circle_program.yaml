# LIRL15 draws the circle of circle.yaml as a robot program: the tool points
# straight down and goes once round the horizontal circle of radius 0.2 m
# round (0.85, 0.0, 0.35) m in the base frame, in 8 s, with two
# move_circular segments (each through a via point, half the circle).
# Inverse kinematics runs when the file is loaded: the player, dq-fk plot
# and dq-fk render play the sampled trajectory, the tool within 1e-9 m of
# the circle. Linear interpolation: constant speed round the circle, also
# where the two halves meet and where the loop starts again.
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
interpolation: linear
segments:
  # the start, tool at (1.05, 0, 0.35) pointing down (inverse kinematics,
  # to 1e-10 deg: the circle closes on itself)
  - move_joint: {positions: [0, 41.9785587087, 10.1501912482, 0, 37.8712500431, 0]}
  - move_circular: {via: {position: [0.85, 0.2, 0.35]}, position: [0.65, 0.0, 0.35], duration: 4.0}
  - move_circular: {via: {position: [0.85, -0.2, 0.35]}, position: [1.05, 0.0, 0.35], duration: 4.0}
