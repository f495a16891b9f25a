# Universal Robots UR5: the published standard DH table (Universal Robots,
# "DH parameters for calculations of kinematics and dynamics").
#
# Convention: standard DH, frame i in frame i-1 is
#   Rz(theta_offset + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
# Units: lengths in metres, angles in radians. Limits are the UR5's +-2 pi.
robot: ur5
convention: standard
units: {length: m, angle: rad}
joints:
  - {name: shoulder_pan_joint,  type: revolute, theta_offset: 0, d: 0.089159, a: 0.0,      alpha: pi/2,  lower: -2*pi, upper: 2*pi}
  - {name: shoulder_lift_joint, type: revolute, theta_offset: 0, d: 0.0,      a: -0.425,   alpha: 0,     lower: -2*pi, upper: 2*pi}
  - {name: elbow_joint,         type: revolute, theta_offset: 0, d: 0.0,      a: -0.39225, alpha: 0,     lower: -2*pi, upper: 2*pi}
  - {name: wrist_1_joint,       type: revolute, theta_offset: 0, d: 0.10915,  a: 0.0,      alpha: pi/2,  lower: -2*pi, upper: 2*pi}
  - {name: wrist_2_joint,       type: revolute, theta_offset: 0, d: 0.09465,  a: 0.0,      alpha: -pi/2, lower: -2*pi, upper: 2*pi}
  - {name: wrist_3_joint,       type: revolute, theta_offset: 0, d: 0.0823,   a: 0.0,      alpha: 0,     lower: -2*pi, upper: 2*pi}
named_configurations:
  zero: [0, 0, 0, 0, 0, 0]
  up: [0, -pi/2, 0, -pi/2, 0, 0]
