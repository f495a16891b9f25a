"""Joint trajectories: interpolation against independent formulas, files, bad input.

Tolerances: positions against the textbook formulas 1e-12 (rad or m); a
finite-difference derivative against the returned velocity 1e-7 (step 1e-6 s:
truncation ~1e-11, rounding ~1e-10); at a waypoint, finite differences with a
1e-5 s step: velocity 1e-6, acceleration 20 |step| h / span^3 (twice the
truncation of the quintic's cubic start, here below 1e-2, against peak
accelerations of several rad/s^2).
"""

import bisect
import collections
import glob
import math
import os
import textwrap

import numpy as np
import pytest

from dq_fk import DHChain, DHJoint, InputError, position
from dq_fk import JointTrajectory
from dq_fk.description.joint_limits_file import read_joint_limits
from dq_fk.kinematics.trajectory import SampledTrajectory

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIRL15 = DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
LIRL15_LIMITS = read_joint_limits(os.path.join(ROOT, "config", "lirl15_joint_limits.yaml"),
                                  LIRL15.joints)
SHIPPED = sorted(glob.glob(os.path.join(ROOT, "config", "trajectories", "*")))

# A two-joint robot with both joint types, limits +-90 deg and 0..500 mm.
ROBOT = [DHJoint("shoulder", "revolute", 0, 0.1, 0.2, 0,
                 lower=-math.pi / 2, upper=math.pi / 2),
         DHJoint("slider", "prismatic", 0, 0, 0, 0, lower=0.0, upper=0.5)]


def random_trajectory(seed, interpolation="quintic", count=7, dof=3):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.5, 2.0, count)) - 0.2
    positions = rng.uniform(-2, 2, (count, dof))
    names = [f"j{i}" for i in range(dof)]
    return JointTrajectory(names, times, positions, interpolation)


def textbook_quintic(times, positions, t):
    """Position and velocity at one time: 10u^3 - 15u^4 + 6u^5 per segment."""
    if t <= times[0] or t >= times[-1]:
        held = positions[0] if t <= times[0] else positions[-1]
        return list(held), [0.0] * len(held)
    k = bisect.bisect_right(list(times), t) - 1
    span = times[k + 1] - times[k]
    u = (t - times[k]) / span
    s = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5
    ds = (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / span
    step = [b - a for a, b in zip(positions[k], positions[k + 1])]
    return ([a + d * s for a, d in zip(positions[k], step)],
            [d * ds for d in step])


def write(tmp_path, text, name="trajectory.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


# -- interpolation ------------------------------------------------------------

def test_quintic_matches_the_textbook_blend():
    trajectory = random_trajectory(1)
    t = np.random.default_rng(2).uniform(-1, trajectory.duration + 1, 500)
    positions, velocities = trajectory.sample(t)
    for i, time in enumerate(t):
        expected_p, expected_v = textbook_quintic(
            trajectory.times, trajectory.positions, time)
        np.testing.assert_allclose(positions[i], expected_p, rtol=0, atol=1e-12)
        np.testing.assert_allclose(velocities[i], expected_v, rtol=0, atol=1e-12)


def test_quintic_stops_at_every_waypoint():
    trajectory, h = random_trajectory(3), 1e-5
    # Zero velocity and acceleration leave p - p_k = O(h^3) near a waypoint:
    # the quintic's 10 u^3 start gives |second difference| <= 10 |step| h / span^3.
    steps = np.abs(np.diff(trajectory.positions, axis=0)).max()
    acceleration_tolerance = 20 * steps * h / np.diff(trajectory.times).min() ** 3
    assert acceleration_tolerance < 0.1
    for k, time in enumerate(trajectory.times):
        p, v = trajectory.sample(time)
        np.testing.assert_allclose(p, trajectory.positions[k], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(v, 0.0)
        (before, after), (v_before, v_after) = trajectory.sample([time - h, time + h])
        np.testing.assert_allclose((after - before) / (2 * h), 0, atol=1e-6)
        np.testing.assert_allclose((after - 2 * p + before) / h ** 2, 0,
                                   atol=acceleration_tolerance)
        np.testing.assert_allclose((v_after - v_before) / (2 * h), 0,
                                   atol=acceleration_tolerance)


@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
def test_velocities_are_the_derivative_of_positions(interpolation):
    trajectory, h = random_trajectory(4, interpolation), 1e-6
    t = np.random.default_rng(5).uniform(0, trajectory.duration, 2000)
    # Linear velocity jumps at waypoints: difference only inside segments.
    gap = np.abs(t[:, None] - trajectory.times[None, :]).min(axis=1)
    t = t[gap > 10 * h]
    finite_difference = (trajectory.sample(t + h)[0] - trajectory.sample(t - h)[0]) / (2 * h)
    np.testing.assert_allclose(trajectory.sample(t)[1], finite_difference, rtol=0, atol=1e-7)


@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
def test_each_joint_moves_monotonically_between_waypoints(interpolation):
    trajectory = random_trajectory(6, interpolation)
    t = np.linspace(trajectory.times[0], trajectory.duration, 200_001)
    positions = trajectory.sample(t)[0]
    segment = np.clip(np.searchsorted(trajectory.times, t, side="right") - 1,
                      0, len(trajectory.times) - 2)
    start, end = trajectory.positions[segment], trajectory.positions[segment + 1]
    low, high = np.minimum(start, end), np.maximum(start, end)
    assert np.all(positions >= low - 1e-15) and np.all(positions <= high + 1e-15)
    same = segment[1:] == segment[:-1]
    direction = np.sign(trajectory.positions[1:] - trajectory.positions[:-1])[segment[1:]]
    assert np.all((np.diff(positions, axis=0) * direction)[same] >= -1e-15)


def test_linear_mode_is_piecewise_linear():
    trajectory = random_trajectory(7, "linear")
    t = np.random.default_rng(8).uniform(-1, trajectory.duration + 1, 1000)
    t = np.concatenate([t, trajectory.times])
    positions, velocities = trajectory.sample(t)
    slopes = np.diff(trajectory.positions, axis=0) / np.diff(trajectory.times)[:, None]
    for j in range(positions.shape[1]):
        np.testing.assert_allclose(positions[:, j], np.interp(
            t, trajectory.times, trajectory.positions[:, j]), rtol=0, atol=1e-12)
        # At a waypoint the velocity is the next segment's; zero outside.
        segment = np.searchsorted(trajectory.times, t, side="right") - 1
        inside = (segment >= 0) & (segment < len(slopes))
        expected = np.where(inside, slopes[np.clip(segment, 0, len(slopes) - 1), j], 0)
        np.testing.assert_allclose(velocities[:, j], expected, rtol=1e-12, atol=0)


@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
@pytest.mark.parametrize("loop", [False, True])
def test_vectorized_equals_scalar_loop(interpolation, loop):
    trajectory = random_trajectory(9, interpolation)
    t = np.random.default_rng(10).uniform(-5, 3 * trajectory.duration, 300)
    positions, velocities = trajectory.sample(t, loop=loop)
    assert positions.shape == velocities.shape == (300, 3)
    for i, time in enumerate(t):
        p, v = trajectory.sample(float(time), loop=loop)
        assert p.shape == v.shape == (3,)
        np.testing.assert_allclose(positions[i], p, rtol=0, atol=1e-14)
        np.testing.assert_allclose(velocities[i], v, rtol=0, atol=1e-14)


@pytest.mark.parametrize("interpolation", ["quintic", "linear"])
def test_holds_before_the_first_and_after_the_last_waypoint(interpolation):
    trajectory = JointTrajectory(["a", "b"], [1.0, 2.0, 4.0],
                                 [[0.1, 0.2], [1.0, -1.0], [0.5, 0.7]], interpolation)
    positions, velocities = trajectory.sample([-3.0, 0.0, 0.5, 1.0 - 1e-12])
    np.testing.assert_array_equal(positions, [[0.1, 0.2]] * 4)
    np.testing.assert_array_equal(velocities, 0.0)
    positions, velocities = trajectory.sample([4.0, 4.5, 1e6])
    np.testing.assert_array_equal(positions, [[0.5, 0.7]] * 3)
    np.testing.assert_array_equal(velocities, 0.0)
    assert trajectory.duration == 4.0


def test_loop_wraps_time_modulo_the_duration():
    trajectory = random_trajectory(11)
    t = np.random.default_rng(12).uniform(0, trajectory.duration, 200)
    once = trajectory.sample(t)
    for laps in (1, 2, 7, -1):
        wrapped = trajectory.sample(t + laps * trajectory.duration, loop=True)
        for got, expected in zip(wrapped, once):
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
    # The wrap jumps from the last waypoint straight back to the start, which
    # holds the first waypoint until its time_from_start.
    end = trajectory.sample(trajectory.duration - 1e-9, loop=True)[0]
    np.testing.assert_allclose(end, trajectory.positions[-1], atol=1e-9)
    np.testing.assert_array_equal(trajectory.sample(trajectory.duration, loop=True)[0],
                                  trajectory.positions[0])


def test_single_waypoint_holds_that_pose():
    trajectory = JointTrajectory(["a", "b"], [0.5], [[0.3, -0.2]], "linear")
    assert trajectory.duration == 0.5
    for loop in (False, True):
        positions, velocities = trajectory.sample([-1.0, 0.0, 0.5, 100.0], loop=loop)
        np.testing.assert_array_equal(positions, [[0.3, -0.2]] * 4)
        np.testing.assert_array_equal(velocities, 0.0)
    p, v = trajectory.sample(3.0)
    assert p.shape == v.shape == (2,)


def test_waypoints_cannot_be_changed_afterwards():
    trajectory = random_trajectory(13)
    with pytest.raises(ValueError):
        trajectory.positions[0, 0] = 1.0
    with pytest.raises(ValueError):
        trajectory.times[0] = 1.0


# -- files --------------------------------------------------------------------

UNITS_YAML = """\
    joint_names: [slider, shoulder]
    units: {angle: deg, length: mm}
    waypoints:
      - {time_from_start: 0.5, positions: [100, 30]}
      - {time_from_start: 2, positions: [500, -90]}
"""

UNITS_CSV = """\
    # the same in CSV, with a comment
    time_from_start [s],slider [mm],shoulder [deg]

    0.5,100,30
    2,500,-90
"""


def test_degrees_and_millimetres_become_radians_and_metres(tmp_path):
    expected = [[0.1, math.radians(30)], [0.5, -math.pi / 2]]
    for path in (write(tmp_path, UNITS_YAML), write(tmp_path, UNITS_CSV, "t.csv")):
        trajectory = JointTrajectory.from_file(path, ROBOT)
        assert trajectory.joint_names == ["slider", "shoulder"]
        np.testing.assert_array_equal(trajectory.times, [0.5, 2.0])
        np.testing.assert_allclose(trajectory.positions, expected, rtol=1e-15, atol=0)
        assert trajectory.interpolation == "quintic"
        assert trajectory.source == path


def test_csv_columns_may_mix_units(tmp_path):
    path = write(tmp_path, """\
        time_from_start [s],shoulder [rad],slider [m]
        0,0.5,0.25
    """, "t.csv")
    trajectory = JointTrajectory.from_file(path, ROBOT)
    np.testing.assert_array_equal(trajectory.positions, [[0.5, 0.25]])


def test_a_file_may_move_a_subset_of_the_joints(tmp_path):
    path = write(tmp_path, """\
        joint_names: [joint_3, joint_1]
        units: {angle: rad, length: m}
        waypoints:
          - {time_from_start: 0, positions: [0.1, 0.2]}
    """)
    trajectory = JointTrajectory.from_file(path, LIRL15.joints)
    assert trajectory.joint_names == ["joint_3", "joint_1"]


def test_urdf_style_joints_are_accepted(tmp_path):
    Joint = collections.namedtuple("Joint", "name type lower upper")
    joints = [Joint("wheel", "continuous", -math.inf, math.inf),
              Joint("weld", "fixed", 0.0, 0.0)]
    path = write(tmp_path, "time_from_start [s],wheel [deg]\n0,720\n", "t.csv")
    trajectory = JointTrajectory.from_file(path, joints)
    np.testing.assert_allclose(trajectory.positions, [[4 * math.pi]], rtol=1e-15)
    path = write(tmp_path, "time_from_start [s],weld [rad]\n0,0\n", "t.csv")
    with pytest.raises(InputError, match="joint weld is fixed"):
        JointTrajectory.from_file(path, joints)


def test_a_limit_written_in_other_units_is_not_refused_for_rounding(tmp_path):
    text = "time_from_start [s],shoulder [deg]\n0,90\n1,-90\n"
    JointTrajectory.from_file(write(tmp_path, text, "t.csv"), ROBOT)
    text = "time_from_start [s],shoulder [deg]\n0,90.001\n"
    with pytest.raises(InputError, match="above the upper limit 90 deg"):
        JointTrajectory.from_file(write(tmp_path, text, "t.csv"), ROBOT)


def test_interpolation_from_the_file_or_the_argument(tmp_path):
    path = write(tmp_path, UNITS_YAML.replace("waypoints:", "interpolation: linear\n    waypoints:"))
    assert JointTrajectory.from_file(path, ROBOT).interpolation == "linear"
    assert JointTrajectory.from_file(path, ROBOT, "quintic").interpolation == "quintic"
    csv_path = write(tmp_path, UNITS_CSV, "t.csv")
    assert JointTrajectory.from_file(csv_path, ROBOT, "linear").interpolation == "linear"


def test_yaml_and_csv_of_the_same_trajectory_sample_the_same():
    trajectories = [JointTrajectory.from_file(os.path.join(ROOT, "config", "trajectories", name),
                                              LIRL15.joints)
                    for name in ("wave.yaml", "wave.csv")]
    t = np.linspace(-1, trajectories[0].duration + 1, 5001)
    yaml_samples, csv_samples = (trajectory.sample(t) for trajectory in trajectories)
    assert trajectories[0].joint_names == trajectories[1].joint_names
    assert trajectories[0].interpolation == trajectories[1].interpolation
    for from_yaml, from_csv in zip(yaml_samples, csv_samples):
        np.testing.assert_array_equal(from_yaml, from_csv)


def test_there_are_shipped_trajectories():
    names = {os.path.basename(path) for path in SHIPPED}
    assert {"wave.yaml", "wave.csv", "pick_and_place.yaml", "circle.yaml"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=os.path.basename)
def test_shipped_trajectory_loads_and_stays_sane(path):
    # (programs of task-space moves need the kinematics, programs as fast as
    # the limits allow the limits; the others ignore both)
    trajectory = JointTrajectory.from_file(path, LIRL15.joints, model=LIRL15,
                                           limits=LIRL15_LIMITS)
    assert trajectory.joint_names == LIRL15.joint_names
    t = np.linspace(0, trajectory.duration, 20_001)
    q = trajectory.sample(t)[0]
    assert np.all(q >= LIRL15.lower_limits) and np.all(q <= LIRL15.upper_limits)
    # Every one ends where it starts, so a looping player never jumps (a
    # program's last knot is solved by inverse kinematics: to 1e-9).
    np.testing.assert_allclose(trajectory.positions[0], trajectory.positions[-1],
                               rtol=0, atol=1e-9 if isinstance(trajectory, SampledTrajectory) else 0)
    frames = position(LIRL15.fk_all(q))
    assert np.all(frames[..., 2] > 0.05), "a DH frame comes within 5 cm of the floor"


def test_circle_is_a_circle_drawn_with_the_tool_pointing_down():
    trajectory = JointTrajectory.from_file(
        os.path.join(ROOT, "config", "trajectories", "circle.yaml"), LIRL15.joints)
    q = trajectory.sample(np.linspace(0, trajectory.duration, 4001))[0]
    dq_base_tool = LIRL15.fk(q)
    tip = position(dq_base_tool)
    np.testing.assert_allclose(np.hypot(tip[:, 0] - 0.85, tip[:, 1]), 0.2, atol=1e-3)
    np.testing.assert_allclose(tip[:, 2], 0.35, atol=1e-3)
    angle = np.unwrap(np.arctan2(tip[:, 1], tip[:, 0] - 0.85))
    assert angle[-1] - angle[0] == pytest.approx(2 * math.pi, abs=1e-3)
    # Tool z axis = rotation of (0, 0, 1): (2(xz + wy), 2(yz - wx), 1 - 2(x^2 + y^2)).
    x, y = dq_base_tool[:, 1], dq_base_tool[:, 2]
    assert np.all(1 - 2 * (x ** 2 + y ** 2) < -0.999)


# -- bad input ----------------------------------------------------------------

GOOD_YAML = """\
joint_names: [shoulder, slider]
units: {angle: deg, length: mm}
interpolation: quintic
waypoints:
  - {time_from_start: 0.0, positions: [0, 0]}
  - {time_from_start: 1.0, positions: [45, 250]}
  - {time_from_start: 2.0, positions: [-45, 100]}
"""


def test_good_yaml_for_the_bad_cases_loads(tmp_path):
    JointTrajectory.from_file(write(tmp_path, GOOD_YAML), ROBOT)


@pytest.mark.parametrize("change, expected", [
    (lambda t: t.replace("interpolation:", "interpolaton:"),
     r"top level: unknown field\(s\) interpolaton"),
    (lambda t: t.replace("positions: [45, 250]", "positions: [45, 250], speed: 2"),
     r"waypoints\[1\]: unknown field\(s\) speed"),
    (lambda t: t.replace("units: {angle: deg, length: mm}\n", ""), "units: missing"),
    (lambda t: t.replace("joint_names: [shoulder, slider]\n", ""), "joint_names: missing"),
    (lambda t: t.split("waypoints:")[0], "waypoints: missing"),
    (lambda t: t.split("waypoints:")[0] + "waypoints: []\n", "waypoints: expected a non-empty list"),
    (lambda t: t.replace("time_from_start: 1.0, ", ""), r"waypoints\[1\].time_from_start: missing"),
    (lambda t: t.replace(", positions: [-45, 100]", ""), r"waypoints\[2\].positions: missing"),
    (lambda t: t.replace("[45, 250]", "[45]"),
     r"waypoints\[1\].positions: expected a list of 2 numbers \(shoulder, slider\)"),
    (lambda t: t.replace("[45, 250]", "[45, far]"),
     r"waypoints\[1\].positions \(slider\): expected a number, got 'far'"),
    (lambda t: t.replace("[45, 250]", "[.nan, 250]"),
     r"waypoints\[1\].positions \(shoulder\): nan is not finite"),
    (lambda t: t.replace("time_from_start: 2.0", "time_from_start: .inf"),
     r"waypoints\[2\].time_from_start: inf is not finite"),
    (lambda t: t.replace("time_from_start: 2.0", "time_from_start: true"),
     r"waypoints\[2\].time_from_start: expected a number"),
    (lambda t: t.replace("time_from_start: 2.0", "time_from_start: 1.0"),
     r"waypoints\[2\].time_from_start: 1.0 is not after waypoints\[1\]'s 1.0"),
    (lambda t: t.replace("time_from_start: 2.0", "time_from_start: 0.5"),
     r"waypoints\[2\].time_from_start: 0.5 is not after"),
    (lambda t: t.replace("time_from_start: 0.0", "time_from_start: -0.1"),
     r"waypoints\[0\].time_from_start: -0.1 is negative"),
    (lambda t: t.replace("[45, 250]", "[95, 250]"),
     r"waypoints\[1\].positions \(shoulder\): 95 deg is above the upper limit 90 deg"),
    (lambda t: t.replace("[-45, 100]", "[-45, -1]"),
     r"waypoints\[2\].positions \(slider\): -1 mm is below the lower limit 0 mm"),
    (lambda t: t.replace("[shoulder, slider]", "[shoulder, elbow]"),
     "joint_names: unknown joint.s. elbow; the robot's joints are shoulder, slider"),
    (lambda t: t.replace("[shoulder, slider]", "[shoulder, shoulder]"),
     "joint_names: repeated: shoulder"),
    (lambda t: t.replace("[shoulder, slider]", "shoulder"), "joint_names: expected a non-empty list"),
    (lambda t: t.replace("angle: deg", "angle: grad"), "units.angle: 'grad' is not one of rad, deg"),
    (lambda t: t.replace("length: mm", "length: in"), "units.length: 'in' is not one of m, mm"),
    (lambda t: t.replace("interpolation: quintic", "interpolation: cubic"),
     "interpolation: 'cubic' is not one of quintic, linear"),
    (lambda t: "- a list\n", "top level: expected a mapping, got list"),
    (lambda t: "", "top level: expected a mapping, got nothing"),
    (lambda t: "waypoints: [unclosed\n", "YAML error at line"),
])
def test_bad_yaml_names_the_file_and_the_field(tmp_path, change, expected):
    path = write(tmp_path, change(GOOD_YAML))
    with pytest.raises(InputError, match=expected) as error:
        JointTrajectory.from_file(path, ROBOT)
    assert str(error.value).startswith(path + ": ")


GOOD_CSV = """\
# a comment
time_from_start [s],shoulder [deg],slider [mm]
0.0,0,0
1.0,45,250
2.0,-45,100
"""


def test_good_csv_for_the_bad_cases_loads(tmp_path):
    JointTrajectory.from_file(write(tmp_path, GOOD_CSV, "t.csv"), ROBOT)


@pytest.mark.parametrize("change, expected", [
    (lambda t: t.replace("slider [mm]", "slider"),
     r"line 2, column 3: 'slider' does not state its unit in brackets"),
    (lambda t: t.replace("time_from_start [s]", "time [s]"),
     r"line 2, column 1: expected 'time_from_start \[s\]', got 'time \[s\]'"),
    (lambda t: t.replace("time_from_start [s]", "time_from_start [ms]"),
     r"line 2, column 1: expected 'time_from_start \[s\]'"),
    (lambda t: t.replace("slider [mm]", "slider [deg]"),
     r"line 2, slider \[deg\]: prismatic joint slider takes m or mm"),
    (lambda t: t.replace("shoulder [deg]", "shoulder [mm]"),
     r"line 2, shoulder \[mm\]: revolute joint shoulder takes rad or deg"),
    (lambda t: t.replace("shoulder [deg]", "shoulder [grad]"),
     r"line 2, shoulder \[grad\]: revolute joint shoulder takes rad or deg"),
    (lambda t: t.replace("shoulder [deg]", "elbow [deg]"),
     "line 2: unknown joint.s. elbow; the robot's joints are shoulder, slider"),
    (lambda t: t.replace("1.0,45,250", "1.0,45"),
     r"line 4, waypoints\[1\]: expected 3 values, got 2"),
    (lambda t: t.replace("1.0,45,250", "1.0,45,far"),
     r"line 4, waypoints\[1\].positions \(slider\): expected a number, got 'far'"),
    (lambda t: t.replace("1.0,45,250", "1.0,nan,250"),
     r"line 4, waypoints\[1\].positions \(shoulder\): 'nan' is not finite"),
    (lambda t: t.replace("2.0,-45", "inf,-45"),
     r"line 5, waypoints\[2\].time_from_start: 'inf' is not finite"),
    (lambda t: t.replace("2.0,-45", "0.5,-45"),
     r"waypoints\[2\].time_from_start: 0.5 is not after waypoints\[1\]'s 1.0"),
    (lambda t: t.replace("0.0,0,0", "-1,0,0"),
     r"waypoints\[0\].time_from_start: -1.0 is negative"),
    (lambda t: t.replace("250", "501"),
     r"waypoints\[1\].positions \(slider\): 501 mm is above the upper limit 500 mm"),
    (lambda t: t.split("0.0,0,0")[0], "waypoints: none after the header"),
    (lambda t: "# only a comment\n\n", "header: missing"),
    (lambda t: "time_from_start [s]\n0\n", "line 1: no joint columns"),
])
def test_bad_csv_names_the_file_and_the_line(tmp_path, change, expected):
    path = write(tmp_path, change(GOOD_CSV), "t.csv")
    with pytest.raises(InputError, match=expected) as error:
        JointTrajectory.from_file(path, ROBOT)
    assert str(error.value).startswith(path + ": ")


def test_unknown_format_and_unreadable_files(tmp_path):
    path = write(tmp_path, GOOD_YAML, "t.json")
    with pytest.raises(InputError, match=r"t.json: unknown trajectory format '.json'"):
        JointTrajectory.from_file(path, ROBOT)
    for name in ("nope.yaml", "nope.csv"):
        with pytest.raises(InputError, match=f"{name}: cannot read"):
            JointTrajectory.from_file(str(tmp_path / name), ROBOT)
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(InputError, match="binary.csv: not UTF-8 text"):
        JointTrajectory.from_file(str(binary), ROBOT)


@pytest.mark.parametrize("arguments, expected", [
    ((["a"], [0, 1], [[0], [1, 2]]), "positions: expected numbers"),
    ((["a"], [0, 1], [[0, 0], [1, 1]]), r"positions: expected shape \(2, 1\)"),
    ((["a"], [], np.zeros((0, 1))), "waypoints: expected at least one"),
    ((["a"], 0.5, [[0]]), r"waypoints: expected at least one, got times of shape \(\)"),
    ((["a", "b"], [0, 1], [[0, 0], [1, math.nan]]), r"waypoints\[1\].positions \(b\): NaN or Inf"),
    ((["a"], [0, math.inf], [[0], [1]]), r"waypoints\[1\].time_from_start: NaN or Inf"),
    ((["a"], [0, 1, 1], [[0], [1], [2]]), r"waypoints\[2\].time_from_start: 1.0 is not after"),
    ((["a"], [-1], [[0]]), r"waypoints\[0\].time_from_start: -1.0 is negative"),
    ((["a", "a"], [0], [[0, 0]]), "joint_names: repeated: a"),
    (([], [0], [[]]), "joint_names: expected non-empty strings"),
    ((["a"], [0], [[0]], "spline"), "interpolation: 'spline' is not one of quintic, linear"),
])
def test_bad_arrays_are_refused(arguments, expected):
    with pytest.raises(InputError, match="^trajectory: " + expected):
        JointTrajectory(*arguments)


def test_bad_sample_times_are_refused():
    trajectory = random_trajectory(14)
    for t in (math.nan, [0.0, math.inf], "soon"):
        with pytest.raises(InputError, match="trajectory: t: "):
            trajectory.sample(t)
