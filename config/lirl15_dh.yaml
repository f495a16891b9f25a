# LIRL15 6-DoF arm: standard Denavit-Hartenberg table.
#
# The real LIRL15 table is not public. This is an ILLUSTRATIVE table for a
# 15 kg-class industrial arm with a spherical wrist (joints 4-6 axes meet in
# one point), with plausible joint limits. It is not the Lola Institute's
# robot.
#
# Convention: standard DH, frame i in frame i-1 is
#   Rz(theta_offset + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
# Units: lengths in metres, angles (theta_offset, alpha, revolute limits,
# named configurations) in radians; "pi" expressions are allowed.
robot: lirl15
convention: standard
units: {length: m, angle: rad}
joints:
  - {name: joint_1, type: revolute, theta_offset: 0,     d: 0.450, a: 0.150, alpha: -pi/2, lower: -2.967, upper: 2.967}
  - {name: joint_2, type: revolute, theta_offset: -pi/2, d: 0.0,   a: 0.610, alpha: 0,     lower: -1.745, upper: 2.705}
  - {name: joint_3, type: revolute, theta_offset: 0,     d: 0.0,   a: 0.110, alpha: -pi/2, lower: -2.618, upper: 1.484}
  - {name: joint_4, type: revolute, theta_offset: 0,     d: 0.660, a: 0.0,   alpha: pi/2,  lower: -3.316, upper: 3.316}
  - {name: joint_5, type: revolute, theta_offset: 0,     d: 0.0,   a: 0.0,   alpha: -pi/2, lower: -2.182, upper: 2.182}
  - {name: joint_6, type: revolute, theta_offset: 0,     d: 0.100, a: 0.0,   alpha: 0,     lower: -6.283, upper: 6.283}
named_configurations:
  zero: [0, 0, 0, 0, 0, 0]
  ready: [0, 0.3, -0.5, 0, 0.8, 0]
  reach: [pi/4, pi/6, -pi/6, pi/3, -pi/4, pi/2]
