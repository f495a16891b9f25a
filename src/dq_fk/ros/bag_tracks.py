"""What a recorded bag says a controller was asked and did: a child program
of ``dq-fk plot --bag`` (``python -m dq_fk.ros.bag_tracks BAG OUTPUT.npz
[GOAL]``), so that the render room never imports rosbag (which imports rospy).

The bag holds the trajectories sent (``control_msgs/FollowJointTrajectoryActionGoal``
on ``.../follow_joint_trajectory/goal``, or ``trajectory_msgs/JointTrajectory``
on ``joint_path_command`` or a controller's ``command``) and the
``sensor_msgs/JointState`` the arm published. For the ``GOAL``-th trajectory
(1 for the first) it writes to ``OUTPUT.npz``: the joint ``names``, the
points' ``times`` (s from the trajectory's start), ``positions``,
``velocities`` and ``accelerations`` (NaN where the points give none), and
the joint states from the last one before its start until the next
trajectory, as ``state_times`` (s from the start, by their stamps) and
``state_positions`` in the order of ``names``; ``goal`` and ``goals`` (which and how many).
The start is the trajectory's stamp; when that is zero ("start on
arrival") it is where the controller's first feedback on the goal says it
started (its stamp less its actual point's ``time_from_start``), or
without feedback the time the bag recorded the trajectory, later by the
time it took to reach the controller. Exit status 0, or 2 with one line
on stderr for a bag that holds no such trajectory or states.
"""

import sys

import numpy as np

from .follow_joint_trajectory import trajectory_arrays

GOAL_TYPE = "control_msgs/FollowJointTrajectoryActionGoal"
FEEDBACK_TYPE = "control_msgs/FollowJointTrajectoryActionFeedback"
TRAJECTORY_TYPE = "trajectory_msgs/JointTrajectory"
STATE_TYPE = "sensor_msgs/JointState"


class BagError(Exception):
    pass


def read_tracks(path, goal=1):
    """The arrays described above, as a dict; ``BagError`` for what the bag lacks."""
    import rosbag

    trajectories, states, started = [], [], {}
    try:
        with rosbag.Bag(path) as bag:
            for _, message, recorded in bag.read_messages():
                kind = message._type
                if kind == GOAL_TYPE:
                    trajectories.append((recorded, message.goal.trajectory,
                                         message.goal_id.id))
                elif kind == TRAJECTORY_TYPE and message.points:
                    trajectories.append((recorded, message, None))
                elif kind == STATE_TYPE:
                    states.append(message)
                elif kind == FEEDBACK_TYPE:
                    feedback = message.feedback
                    started.setdefault(message.status.goal_id.id, feedback.header.stamp
                                       - feedback.actual.time_from_start)
    except (rosbag.ROSBagException, OSError) as error:
        raise BagError(f"cannot read it: {error}") from None
    if not trajectories:
        raise BagError(f"no trajectory sent in it (no {GOAL_TYPE} nor {TRAJECTORY_TYPE})")
    if not 1 <= goal <= len(trajectories):
        raise BagError(f"--goal {goal}: the bag holds {len(trajectories)} trajectories")
    starts = [trajectory.header.stamp if not trajectory.header.stamp.is_zero()
              else started.get(goal_id, recorded)
              for recorded, trajectory, goal_id in trajectories]
    start = starts[goal - 1]
    end = starts[goal] if goal < len(trajectories) else None
    names, times, positions, velocities, accelerations = trajectory_arrays(
        trajectories[goal - 1][1])
    if not isinstance(positions, np.ndarray) or positions.shape[1] != len(names):
        raise BagError(f"trajectory {goal}: its points do not give one position per joint")
    state_times, state_positions = [], []
    for message in states:
        value = dict(zip(message.name, message.position))
        if (end is not None and message.header.stamp >= end
                or not all(name in value for name in names)):
            continue
        if message.header.stamp < start and state_times:   # keep the last one before
            state_times.pop()
            state_positions.pop()
        state_times.append((message.header.stamp - start).to_sec())
        state_positions.append([value[name] for name in names])
    if not state_times or state_times[-1] < 0:
        raise BagError(f"no {STATE_TYPE} of the joints {', '.join(names)} after "
                       f"trajectory {goal} started")

    def filled(values):
        if values is None or isinstance(values, list):
            return np.full(np.shape(positions), np.nan)
        return values

    return {"names": np.array(names), "times": times, "positions": positions,
            "velocities": filled(velocities), "accelerations": filled(accelerations),
            "state_times": np.array(state_times), "state_positions": np.array(state_positions),
            "goal": goal, "goals": len(trajectories)}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (2, 3):
        print("usage: python -m dq_fk.ros.bag_tracks BAG OUTPUT.npz [GOAL]", file=sys.stderr)
        return 2
    try:
        tracks = read_tracks(argv[0], int(argv[2]) if len(argv) == 3 else 1)
    except BagError as error:
        print(f"{argv[0]}: {error}", file=sys.stderr)
        return 2
    np.savez(argv[1], **tracks)
    return 0


if __name__ == "__main__":
    sys.exit(main())
