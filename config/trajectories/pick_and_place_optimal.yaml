# pick_and_place_program.yaml's task as fast as LIRL15's joint limits allow
# (config/lirl15_joint_limits.yaml): the same lines and the same waits,
# each move from rest to rest (the gripper acts at the ends; the lines meet
# at corners) in the shortest time within the velocity and acceleration
# limits, by TOPP-RA over the sampled path (docs/timing.md). The moves give
# no duration: loading needs the limits (dq-fk --limits; the player's
# ~limits; found beside the model as <robot>_joint_limits.yaml).
# A move slows by its scale: `scale: 0.5` on the approach takes twice as
# long, within half the velocity and a quarter of the acceleration limits.
joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
units: {angle: deg, length: m}
timing: optimal
segments:
  - move_joint: {positions: [0, 0, 0, 0, 90, 0]}                  # home
  - move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0]}  # over the pick
  - move_linear: {position: [0.9, -0.3, 0.10]}                    # approach
  - wait: {duration: 0.5}                                         # grip
  - attach: {object: part, link: tool0}
  - move_linear: {position: [0.9, -0.3, 0.35]}                    # retreat
  - move_linear: {position: [0.3, 0.8, 0.35]}                     # carry, over the place
  - move_linear: {position: [0.3, 0.8, 0.10]}                     # approach
  - wait: {duration: 0.5}                                         # release
  - detach: {object: part}
  - move_linear: {position: [0.3, 0.8, 0.35]}                     # retreat
  - move_joint: {positions: [0, 0, 0, 0, 90, 0]}                  # home
