# LIRL15's joint limits, MoveIt's format (a MoveIt config package's
# config/joint_limits.yaml): rad/s, rad/s^2 and rad/s^3. They override the
# URDF's <limit velocity> (2.5 rad/s for every joint).
#
# ILLUSTRATIVE values for a 15 kg-class arm, as the DH table is: the big
# axes are slower and accelerate less than the wrist. No jerk limits: the
# fastest timing within these (timing: optimal, TOPP-RA) switches the
# accelerations at once, as MoveIt's time parametrisations do; dq-fk verify
# checks jerk where a file gives it (has_jerk_limits, max_jerk).
joint_limits:
  joint_1:
    has_velocity_limits: true
    max_velocity: 2.0
    has_acceleration_limits: true
    max_acceleration: 6.0
  joint_2:
    has_velocity_limits: true
    max_velocity: 2.0
    has_acceleration_limits: true
    max_acceleration: 6.0
  joint_3:
    has_velocity_limits: true
    max_velocity: 2.2
    has_acceleration_limits: true
    max_acceleration: 7.0
  joint_4:
    has_velocity_limits: true
    max_velocity: 3.5
    has_acceleration_limits: true
    max_acceleration: 10.0
  joint_5:
    has_velocity_limits: true
    max_velocity: 3.5
    has_acceleration_limits: true
    max_acceleration: 10.0
  joint_6:
    has_velocity_limits: true
    max_velocity: 5.0
    has_acceleration_limits: true
    max_acceleration: 14.0
