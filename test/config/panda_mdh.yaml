# A modified-DH (Craig) table for the tests: the Franka Emika Panda's
# published kinematics (joint i: Rx(alpha) Tx(a) Rz(theta_offset + q) Tz(d)),
# its flange 0.107 m along the last z axis, and the arm standing on a
# 0.5 m pedestal, turned a quarter turn. The tests generate its URDF with
# `dq-fk urdf` and run the transform publisher on it in DH mode.
robot: panda_mdh
convention: modified
units: {length: m, angle: rad}
base: {xyz: [0, 0, 0.5], rpy: [0, 0, pi/2]}
tool: {xyz: [0, 0, 0.107], rpy: [0, 0, 0]}
joints:
  - {name: panda_joint1, type: revolute, theta_offset: 0, d: 0.333, a: 0.0,     alpha: 0,     lower: -2.8973, upper: 2.8973}
  - {name: panda_joint2, type: revolute, theta_offset: 0, d: 0.0,   a: 0.0,     alpha: -pi/2, lower: -1.7628, upper: 1.7628}
  - {name: panda_joint3, type: revolute, theta_offset: 0, d: 0.316, a: 0.0,     alpha: pi/2,  lower: -2.8973, upper: 2.8973}
  - {name: panda_joint4, type: revolute, theta_offset: 0, d: 0.0,   a: 0.0825,  alpha: pi/2,  lower: -3.0718, upper: -0.0698}
  - {name: panda_joint5, type: revolute, theta_offset: 0, d: 0.384, a: -0.0825, alpha: -pi/2, lower: -2.8973, upper: 2.8973}
  - {name: panda_joint6, type: revolute, theta_offset: 0, d: 0.0,   a: 0.0,     alpha: pi/2,  lower: -0.0175, upper: 3.7525}
  - {name: panda_joint7, type: revolute, theta_offset: 0, d: 0.0,   a: 0.088,   alpha: pi/2,  lower: -2.8973, upper: 2.8973}
