"""Where config/trajectories/pick_and_place_program.yaml puts the tool,
written out from the file's points and times (as test/ros/program_on_tf.py
does): its move_linear segments follow the quintic time law along their
lines, its waits hold; nothing here imports dq_fk."""

import numpy as np

DURATION = 12.5
HOME = (0.81, 0.0, 1.07)       # tool0 at joints (0, 0, 0, 0, 90 deg, 0)
PICK_HIGH, PICK_LOW = (0.9, -0.3, 0.35), (0.9, -0.3, 0.10)
PLACE_HIGH, PLACE_LOW = (0.3, 0.8, 0.35), (0.3, 0.8, 0.10)
LINES = [(0.0, 2.5, HOME, PICK_HIGH), (2.5, 3.5, PICK_HIGH, PICK_LOW),
         (4.0, 5.0, PICK_LOW, PICK_HIGH), (5.0, 7.5, PICK_HIGH, PLACE_HIGH),
         (7.5, 8.5, PLACE_HIGH, PLACE_LOW), (9.0, 10.0, PLACE_LOW, PLACE_HIGH)]
# (start s, end s, where) the tool rests: the two waits, and home after the end
WAITS = [(3.5, 4.0, PICK_LOW), (8.5, 9.0, PLACE_LOW), (12.5, float("inf"), HOME)]
DOWN = np.diag([1.0, -1.0, -1.0])   # the tool's orientation throughout, but in the joint move


def program_tool(t):
    """Where the program puts the tool at ``t`` s, or None in its joint move
    (10 to 12.5 s)."""
    for start, end, a, b in LINES:
        if start <= t <= end:
            u = (t - start) / (end - start)
            s = u ** 3 * (10 - 15 * u + 6 * u * u)
            return np.array(a) + s * (np.array(b) - np.array(a))
    for start, end, at in WAITS:
        if start <= t <= end:
            return np.array(at)
    return None
