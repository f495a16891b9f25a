# LIRL15 picks a part up and puts it down elsewhere, tool pointing straight
# down throughout. From home (tool 1.07 m above the floor, 0.81 m out) it goes
# over the part at (0.9, -0.3) m, reaches down to 0.10 m, waits while the
# gripper closes, lifts to 0.35 m, turns to (0.3, 0.8) m, puts the part down
# at 0.10 m, waits while the gripper opens, lifts, and returns home, so it
# loops without a jump. joint_6 turns with joint_1 so the part keeps its
# heading. The pick and place joint values come from inverse kinematics
# (damped least squares on dq_fk's forward kinematics, as in
# tools/make_circle_trajectory.py), rounded to 0.1 deg: under 1 mm off.
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
interpolation: quintic   # stop at each waypoint, as a gripper needs
waypoints:
  - {time_from_start:  0.0, positions: [  0.0,  0.0,  0.0, 0, 90.0,   0.0]}  # home
  - {time_from_start:  2.5, positions: [-18.4, 35.2, 22.3, 0, 32.4, -18.4]}  # over the pick
  - {time_from_start:  3.5, positions: [-18.4, 55.1, 17.9, 0, 17.0, -18.4]}  # reach down
  - {time_from_start:  4.0, positions: [-18.4, 55.1, 17.9, 0, 17.0, -18.4]}  # grip
  - {time_from_start:  5.0, positions: [-18.4, 35.2, 22.3, 0, 32.4, -18.4]}  # lift
  - {time_from_start:  7.5, positions: [ 69.4, 29.3, 32.8, 0, 27.9,  69.4]}  # turn, over the place
  - {time_from_start:  8.5, positions: [ 69.4, 51.5, 28.1, 0, 10.4,  69.4]}  # put down
  - {time_from_start:  9.0, positions: [ 69.4, 51.5, 28.1, 0, 10.4,  69.4]}  # release
  - {time_from_start: 10.0, positions: [ 69.4, 29.3, 32.8, 0, 27.9,  69.4]}  # lift
  - {time_from_start: 12.5, positions: [  0.0,  0.0,  0.0, 0, 90.0,   0.0]}  # home
