# LIRL15 waves: from the zero pose it raises the forearm, then swings the
# base (joint_1) and the wrist (joint_5) against each other twice, and returns
# to the zero pose, so it loops without a jump. The same trajectory is in
# wave.csv, to show the CSV format.
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
interpolation: quintic   # the arm stops at every waypoint
waypoints:
  - {time_from_start: 0.0, positions: [  0,   0,   0, 0,   0, 0]}   # zero pose
  - {time_from_start: 2.0, positions: [  0, -10, -60, 0, -30, 0]}   # forearm up
  - {time_from_start: 3.0, positions: [ 25, -10, -60, 0,   0, 0]}   # swing left
  - {time_from_start: 4.0, positions: [-25, -10, -60, 0, -60, 0]}   # swing right
  - {time_from_start: 5.0, positions: [ 25, -10, -60, 0,   0, 0]}
  - {time_from_start: 6.0, positions: [-25, -10, -60, 0, -60, 0]}
  - {time_from_start: 7.0, positions: [  0, -10, -60, 0, -30, 0]}   # forearm up
  - {time_from_start: 9.0, positions: [  0,   0,   0, 0,   0, 0]}   # zero pose
