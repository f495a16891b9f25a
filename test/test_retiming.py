"""Programs as fast as the joint limits allow (``timing: optimal``,
``speed: max``, ``scale``), judged by oracles written here.

* the time of a joint move, a straight line in joint space, in closed form
  (accelerate, maybe cruise at the velocity limit, brake);
* the time of a task-space move by the classical integration of the phase
  plane (Bobrow; Shin and McKay): the path's derivatives from the untimed
  program's knots, a finer grid of its own, braking backwards from the end
  and accelerating forwards from the start, the lower of the two;
* the limits, on the played motion's own derivatives (the cubic Hermite
  between knots, differentiated here), to 1e-6 relative;
* the tool on its lines, by test/oracle.py's 4x4 matrices.

Tolerances, measured on LIRL15 with config/lirl15_joint_limits.yaml: a
joint move's time within 1e-4 of the closed form (measured 1.1e-5); a task
move's within 0.5 % of the phase plane's (measured 0.18 % slower: toppra
holds the limits at grid points 10 ms of the sampled path apart, the path
acceleration constant between them, and the played motion is stretched
onto the limits); at every instant of a move some limit used to 96 % or
more (measured 97.6 %: where the binding limit passes from joint to joint
within a grid interval); the tool within 1e-9 m of its lines (measured
3e-10 m).
"""

import math
import os
import textwrap

import numpy as np
import pytest

from dq_fk import DHChain, InputError, JointTrajectory
from dq_fk.description.joint_limits_file import read_joint_limits
from dq_fk.kinematics.joint_limits import JointLimits
from oracle import LIRL15_ROWS, chain_matrices

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TRAJECTORIES = os.path.join(ROOT, "config", "trajectories")
LIMITS_FILE = os.path.join(ROOT, "config", "lirl15_joint_limits.yaml")
HEADER = ("joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]\n"
          "units: {angle: deg, length: m}\n")
HOME = "  - move_joint: {positions: [0, 0, 0, 0, 90, 0]}\n"
LIMIT_SLACK = 1e-6         # relative: the limits honoured
JOINT_TIME_TOLERANCE = 1e-4   # relative: a joint move's time, closed form
TASK_TIME_TOLERANCE = 5e-3    # relative: a task move's, the phase plane
ACTIVE = 0.96              # some limit used at least this much, at every instant
LINE_TOLERANCE = 1e-9      # m and rad
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])


@pytest.fixture(scope="module")
def chain():
    return DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))


@pytest.fixture(scope="module")
def limits(chain):
    return read_joint_limits(LIMITS_FILE, chain.joints)


@pytest.fixture(scope="module")
def optimal(chain, limits):
    return JointTrajectory.from_file(os.path.join(TRAJECTORIES, "pick_and_place_optimal.yaml"),
                                     chain.joints, model=chain, limits=limits)


def program(tmp_path, body, name="program.yaml"):
    path = tmp_path / name
    path.write_text(HEADER + textwrap.dedent(body))
    return str(path)


def load(chain, path, limits=None, interpolation=None):
    return JointTrajectory.from_file(path, chain.joints, interpolation=interpolation,
                                     model=chain, limits=limits)


def played(trajectory, fractions):
    """Velocities and accelerations ``(F, K - 1, n)`` at ``fractions`` of
    every interval between knots, from the cubic Hermite through the knots'
    positions and velocities: p(u) = a + b u + c u^2 + d u^3 on each."""
    t, p = trajectory.times, trajectory.positions
    h = np.diff(t)[:, None]
    v0, v1 = trajectory.departures[:-1] * h, trajectory.arrivals[1:] * h
    dp = p[1:] - p[:-1]
    c = 3 * dp - 2 * v0 - v1
    d = -2 * dp + v0 + v1
    u = np.asarray(fractions, dtype=float)[:, None, None]
    velocity = (v0 + 2 * c * u + 3 * d * u ** 2) / h
    acceleration = (2 * c + 6 * d * u) / h ** 2
    return velocity, acceleration


def moving(trajectory):
    """Which intervals between knots lie in a move (not a wait)."""
    start = trajectory.times[:-1]
    inside = np.zeros(len(start), bool)
    for label, t0, t1 in trajectory.segments:
        if "(wait)" not in label:
            inside |= (start >= t0 - 1e-12) & (start < t1 - 1e-12)
    return inside


def segment_of(trajectory, label):
    return next((t0, t1) for name, t0, t1 in trajectory.segments if name == label)


# -- the oracles ----------------------------------------------------------------

def trapezoid_time(step, velocity, acceleration):
    """The fastest rest-to-rest time of joints moving ``step`` together on a
    line: along the path s from 0 to 1, ds/dt at most min(v / |step|),
    d2s/dt2 at most min(a / |step|)."""
    moves = np.abs(step) > 0
    top = np.min(velocity[moves] / np.abs(step[moves]))
    push = np.min(acceleration[moves] / np.abs(step[moves]))
    if top ** 2 / push >= 1:      # never reaches the velocity limit
        return 2 * math.sqrt(1 / push)
    return 1 / top + top / push


def hermite_path(trajectory, t0, t1, refine):
    """``(s, dq/ds, d2q/ds2)`` of the untimed program between ``t0`` and
    ``t1``, ``s`` its time, at ``refine`` points per knot interval."""
    k0, k1 = np.searchsorted(trajectory.times, [t0, t1])
    t, p = trajectory.times[k0:k1 + 1], trajectory.positions[k0:k1 + 1]
    v0 = trajectory.departures[k0:k1]
    v1 = trajectory.arrivals[k0 + 1:k1 + 1]
    h = np.diff(t)[:, None]
    dp = p[1:] - p[:-1]
    c = 3 * dp - 2 * v0 * h - v1 * h
    d = -2 * dp + v0 * h + v1 * h
    u = (np.arange(refine) / refine)[:, None, None]
    first = ((v0 * h + 2 * c * u + 3 * d * u ** 2) / h).transpose(1, 0, 2).reshape(-1, p.shape[1])
    second = ((2 * c + 6 * d * u) / h ** 2).transpose(1, 0, 2).reshape(-1, p.shape[1])
    s = (t[:-1, None] + np.diff(t)[:, None] * u[:, :, 0].T).ravel()
    return (np.append(s, t[-1]), np.vstack([first, v1[-1]]),
            np.vstack([second, (2 * c[-1] + 6 * d[-1]) / h[-1] ** 2]))


def phase_plane_time(s, dq, ddq, velocity, acceleration):
    """The fastest rest-to-rest time along a path with derivatives ``dq``,
    ``ddq`` at ``s``: x = (ds/dt)^2 under the velocity limit curve, braking
    as hard as the joints allow from the end backwards, accelerating as hard
    as they allow from the start forwards (explicit steps), the minimum."""
    def bounds(k, x):
        lows, highs = [], []
        for j in range(dq.shape[1]):
            if dq[k, j] == 0:
                continue
            a = (acceleration[j] - ddq[k, j] * x) / dq[k, j]
            b = (-acceleration[j] - ddq[k, j] * x) / dq[k, j]
            lows.append(min(a, b))
            highs.append(max(a, b))
        return max(lows), min(highs)

    def highest(k):
        """The largest x at s[k]: velocity limits, then feasible accelerations."""
        top = min((velocity[j] / abs(dq[k, j])) ** 2 for j in range(dq.shape[1])
                  if dq[k, j] != 0)
        if bounds(k, top)[0] <= bounds(k, top)[1]:
            return top
        low, high = 0.0, top
        for _ in range(60):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if bounds(k, middle)[0] <= bounds(k, middle)[1] \
                else (low, middle)
        return low

    count = len(s)
    ceiling = [highest(k) for k in range(count)]
    braking = [0.0] * count
    for k in range(count - 2, -1, -1):
        back = braking[k + 1] - 2 * (s[k + 1] - s[k]) * bounds(k + 1, braking[k + 1])[0]
        braking[k] = min(ceiling[k], back)
    x = [0.0] * count
    for k in range(count - 1):
        forward = x[k] + 2 * (s[k + 1] - s[k]) * bounds(k, x[k])[1]
        x[k + 1] = max(0.0, min(braking[k + 1], forward))
    root = np.sqrt(x)
    return float(np.sum(2 * np.diff(s) / (root[:-1] + root[1:])))


# -- the times ------------------------------------------------------------------

def test_a_joint_move_at_speed_max_takes_the_trapezoid_time(chain, limits, tmp_path):
    rng = np.random.default_rng(18)
    start = np.array([0, 0, 0, 0, 90, 0.0])
    for case in range(6):
        # short moves that never reach a velocity limit, long ones that do
        target = start + rng.uniform(-1, 1, 6) * (10 if case < 2 else 80)
        target = np.round(np.clip(target, np.degrees(chain.lower_limits) + 1,
                                  np.degrees(chain.upper_limits) - 1), 6)
        path = program(tmp_path, "segments:\n" + HOME + "  - move_joint: {positions: ["
                       + ", ".join(f"{v:.6f}" for v in target) + "], speed: max}\n")
        trajectory = load(chain, path, limits)
        expected = trapezoid_time(np.radians(target - start), limits.velocity,
                                  limits.acceleration)
        assert trajectory.duration == pytest.approx(expected, rel=JOINT_TIME_TOLERANCE), case
        np.testing.assert_allclose(trajectory.positions[-1], np.radians(target), atol=1e-12)


def test_a_task_move_takes_the_phase_plane_time(chain, limits, tmp_path):
    moves = {"over the pick": "{position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], ",
             "an arc": ("{via: {position: [0.85, 0.2, 0.45]}, position: [0.65, 0.0, 0.35], "
                        "rpy: [180, 0, 0], ")}
    for name, move in moves.items():
        kind = "move_circular" if "via" in move else "move_linear"
        given = program(tmp_path, "interpolation: linear\nsegments:\n" + HOME
                        + f"  - {kind}: {move}speed: 0.25}}\n", "given.yaml")
        fastest = program(tmp_path, "segments:\n" + HOME + f"  - {kind}: {move}speed: max}}\n",
                          "fastest.yaml")
        untimed = load(chain, given)
        s, dq, ddq = hermite_path(untimed, 0.0, untimed.duration, refine=4)
        expected = phase_plane_time(s, dq, ddq, limits.velocity, limits.acceleration)
        assert load(chain, fastest, limits).duration == pytest.approx(
            expected, rel=TASK_TIME_TOLERANCE), name


def test_the_optimal_pick_and_place_is_the_given_one_faster_on_the_same_lines(
        chain, optimal):
    given = load(chain, os.path.join(TRAJECTORIES, "pick_and_place_program.yaml"))
    assert [s[0] for s in optimal.segments] == [s[0] for s in given.segments]
    for (label, t0, t1), (_, g0, g1) in zip(optimal.segments, given.segments):
        if "(wait)" in label:
            assert t1 - t0 == pytest.approx(g1 - g0, abs=1e-12)
        else:
            assert t1 - t0 < g1 - g0, label
    assert optimal.duration < 0.6 * given.duration
    # attach and detach stay at the ends of the waits
    assert [a[1:] for a in optimal.attachments] == [a[1:] for a in given.attachments]
    assert [a[0] for a in optimal.attachments] == pytest.approx(
        [segment_of(optimal, "segments[3] (wait)")[1],
         segment_of(optimal, "segments[8] (wait)")[1]], abs=1e-12)
    # at rest at every segment's ends, home at the end
    _, velocities = optimal.sample([t for _, t, _ in optimal.segments] + [optimal.duration])
    assert np.abs(velocities).max() < 1e-12
    np.testing.assert_allclose(optimal.positions[-1], given.positions[-1], atol=1e-9)


def test_the_tool_stays_on_its_lines_after_retiming(optimal):
    home = chain_matrices(LIRL15_ROWS, np.radians([0, 0, 0, 0, 90, 0]))[-1][:3, 3]
    lines = {"segments[1] (move_linear)": (home, (0.9, -0.3, 0.35)),
             "segments[2] (move_linear)": ((0.9, -0.3, 0.35), (0.9, -0.3, 0.10)),
             "segments[5] (move_linear)": ((0.9, -0.3, 0.10), (0.9, -0.3, 0.35)),
             "segments[6] (move_linear)": ((0.9, -0.3, 0.35), (0.3, 0.8, 0.35)),
             "segments[7] (move_linear)": ((0.3, 0.8, 0.35), (0.3, 0.8, 0.10)),
             "segments[10] (move_linear)": ((0.3, 0.8, 0.10), (0.3, 0.8, 0.35))}
    rng = np.random.default_rng(7)
    for label, (p0, p1) in lines.items():
        p0, p1 = np.array(p0), np.array(p1)
        t0, t1 = segment_of(optimal, label)
        k0, k1 = np.searchsorted(optimal.times, [t0, t1])
        knots = optimal.times[k0:k1 + 1]
        # half-way between knots, where the cubics are farthest, and at random
        times = np.concatenate([0.5 * (knots[:-1] + knots[1:]), rng.uniform(t0, t1, 300)])
        for q in optimal.sample(times)[0]:
            m = chain_matrices(LIRL15_ROWS, q)[-1]
            fraction = np.dot(m[:3, 3] - p0, p1 - p0) / np.dot(p1 - p0, p1 - p0)
            assert -1e-9 <= fraction <= 1 + 1e-9, label
            off = np.linalg.norm(m[:3, 3] - (p0 + fraction * (p1 - p0)))
            assert off <= LINE_TOLERANCE, (label, off)
            turn = 2 * math.asin(min(1.0, np.linalg.norm(m[:3, :3] - TOOL_DOWN)
                                     / (2 * math.sqrt(2))))
            assert turn <= LINE_TOLERANCE, label


# -- the limits, and that the timing is the fastest -------------------------------

@pytest.fixture(scope="module")
def random_programs(chain, limits, tmp_path_factory):
    """Programs of random joint and task moves with random scales."""
    rng = np.random.default_rng(1818)
    folder = tmp_path_factory.mktemp("random")
    programs = []
    for k in range(3):
        x, y = rng.uniform(0.6, 0.9), rng.uniform(-0.3, 0.3)
        scale = rng.uniform(0.3, 1.0)
        body = (f"timing: optimal\nscale: {scale:.3f}\nsegments:\n" + HOME
                + f"  - move_linear: {{position: [{x:.3f}, {y:.3f}, 0.35], rpy: [180, 0, 0]}}\n"
                + f"  - move_linear: {{position: [{x:.3f}, {y:.3f}, 0.15], scale: 1}}\n"
                + "  - wait: {duration: 0.2}\n"
                + f"  - move_circular: {{via: {{position: [{x - 0.1:.3f}, {y + 0.1:.3f}, 0.3]}},"
                  f" position: [{x - 0.2:.3f}, {y:.3f}, 0.3]}}\n"
                + "  - move_joint: {positions: ["
                + ", ".join(f"{v:.3f}" for v in rng.uniform(-60, 60, 6)) + "]}\n" + HOME)
        path = folder / f"random_{k}.yaml"
        path.write_text(HEADER + body)
        programs.append(load(chain, str(path), limits))
    return programs


def test_retimed_programs_keep_their_limits(optimal, random_programs, limits):
    fractions = np.linspace(0, 1, 17)
    for trajectory in [optimal] + random_programs:
        velocity, acceleration = played(trajectory, fractions)
        worst_velocity = np.max(np.abs(velocity) / limits.velocity)
        worst_acceleration = np.max(np.abs(acceleration) / limits.acceleration)
        assert worst_velocity <= 1 + LIMIT_SLACK
        assert worst_acceleration <= 1 + LIMIT_SLACK
        # the worst of them on its limit: no faster timing keeps them
        assert max(worst_velocity, worst_acceleration) >= 1 - LIMIT_SLACK


def test_at_every_instant_of_a_move_some_limit_is_active(optimal, limits):
    velocity, acceleration = played(optimal, np.linspace(0, 1, 9))
    used = np.maximum(np.abs(velocity) / limits.velocity,
                      np.abs(acceleration) / limits.acceleration).max(axis=-1)
    used = used[:, moving(optimal)]
    assert used.min() >= ACTIVE, used.min()


# -- scale, and speed: max on one segment -------------------------------------------

def test_scale_slows_the_fastest_timing_by_exactly_its_inverse(chain, limits, tmp_path):
    moves = (HOME + "  - move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0]}\n"
             "  - wait: {duration: 0.5}\n"
             "  - move_joint: {positions: [0, 0, 0, 0, 90, 0]}\n")
    full = load(chain, program(tmp_path, "timing: optimal\nsegments:\n" + moves, "a.yaml"), limits)
    half = load(chain, program(tmp_path, "timing: optimal\nscale: 0.5\nsegments:\n" + moves,
                               "b.yaml"), limits)
    for (label, t0, t1), (_, h0, h1) in zip(full.segments, half.segments):
        factor = 1.0 if "(wait)" in label else 2.0
        assert h1 - h0 == pytest.approx(factor * (t1 - t0), rel=1e-12), label
    # the same motion, twice as long: positions at twice the time, half the velocity
    t0, t1 = segment_of(full, "segments[1] (move_linear)")
    times = np.linspace(t0, t1, 101)
    q_full, v_full = full.sample(times)
    q_half, v_half = half.sample(2 * times)
    np.testing.assert_allclose(q_half, q_full, atol=1e-12)
    np.testing.assert_allclose(v_half, 0.5 * v_full, atol=1e-12)
    # the limits scale with it: velocities by 0.5, accelerations by 0.25
    velocity, acceleration = played(half, np.linspace(0, 1, 5))
    assert np.max(np.abs(velocity) / limits.velocity) <= 0.5 * (1 + LIMIT_SLACK)
    assert np.max(np.abs(acceleration) / limits.acceleration) <= 0.25 * (1 + LIMIT_SLACK)
    # a move's own scale overrides the program's
    own = moves.replace("rpy: [180, 0, 0]}", "rpy: [180, 0, 0], scale: 1}")
    mixed = load(chain, program(tmp_path, "timing: optimal\nscale: 0.5\nsegments:\n" + own,
                                "c.yaml"), limits)
    expected = full.segments[:1] + half.segments[1:]
    assert [t1 - t0 for _, t0, t1 in mixed.segments] == pytest.approx(
        [t1 - t0 for _, t0, t1 in expected], rel=1e-12)


def test_speed_max_on_one_segment_leaves_the_others_alone(chain, limits, tmp_path):
    before = ("segments:\n" + HOME
              + "  - move_linear: {position: [0.9, -0.3, 0.35], rpy: [180, 0, 0], duration: 2.5}\n")
    after = ("  - wait: {duration: 0.5}\n"
             "  - move_linear: {position: [0.9, -0.3, 0.25], duration: 1}\n")
    down = "  - move_linear: {position: [0.9, -0.3, 0.10], "
    given = load(chain, program(tmp_path, before + down + "duration: 1}\n" + after,
                                "given.yaml"))
    fastest = load(chain, program(tmp_path, before + down + "speed: max}\n" + after,
                                  "fastest.yaml"), limits)
    labels = [s[0] for s in given.segments]
    assert labels == [s[0] for s in fastest.segments]
    first, middle = labels[0], labels[1]
    g0, g1 = segment_of(given, middle)
    f0, f1 = segment_of(fastest, middle)
    assert f0 == g0 and f1 - f0 < g1 - g0
    # before it, the same motion; after it, the same motion shifted in time
    t0, t1 = segment_of(given, first)
    times = np.linspace(t0, t1, 51)
    np.testing.assert_array_equal(fastest.sample(times)[0], given.sample(times)[0])
    times = np.linspace(g1, given.duration, 151)
    for a, b in zip(fastest.sample(times - g1 + f1), given.sample(times)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    assert fastest.duration - f1 == pytest.approx(given.duration - g1, abs=1e-12)


# -- bad input -------------------------------------------------------------------------

MOVE = "  - move_joint: {positions: [10, 0, 0, 0, 90, 0]"


@pytest.mark.parametrize("top, move, with_limits, field, words", [
    ("timing: fast\n", MOVE + "}\n", True, "timing", "'fast' is not one of given, optimal"),
    ("timing: optimal\nscale: -1\n", MOVE + "}\n", True, "scale", "-1 is not in (0, 1]"),
    ("timing: optimal\nscale: 0\n", MOVE + "}\n", True, "scale", "0 is not in (0, 1]"),
    ("", MOVE + ", speed: max, scale: 1.5}\n", True, "segments[1].move_joint.scale",
     "1.5 is not in (0, 1]"),
    ("", MOVE + ", speed: max}\n", False, "segments[1].move_joint.speed",
     "max needs the joints' acceleration limits"),
    ("timing: optimal\n", MOVE + "}\n", False, "timing",
     "optimal needs the joints' acceleration limits"),
    ("scale: 0.5\n", MOVE + ", duration: 1}\n", True, "scale", "timing: optimal"),
    ("", MOVE + ", duration: 1, scale: 0.5}\n", True, "segments[1].move_joint.scale",
     "speed: max"),
    ("", MOVE + ", duration: 1, speed: max}\n", True, "segments[1].move_joint",
     "speed: max or a duration, not both"),
    ("", MOVE + ", speed: 2}\n", True, "segments[1].move_joint.speed", "speed: max"),
    ("timing: optimal\nscale: .nan\n", MOVE + "}\n", True, "scale", "not finite"),
    ("timing: optimal\nscale: true\n", MOVE + "}\n", True, "scale", "expected a number"),
    ("", "  - wait: {duration: 1, speed: max}\n", True, "segments[1].wait",
     "unknown field(s) speed"),
    ("", "  - move_linear: {position: [0.9, -0.3, 0.35], speed: MAX}\n", True,
     "segments[1].move_linear.speed", "expected a number"),
])
def test_bad_timing_gets_one_clear_error(chain, limits, tmp_path, top, move, with_limits,
                                         field, words):
    path = program(tmp_path, top + "segments:\n" + HOME + move)
    with pytest.raises(InputError) as error:
        load(chain, path, limits if with_limits else None)
    message = str(error.value)
    assert message.startswith(f"{path}: {field}: "), message
    assert words in message and "\n" not in message


def test_optimal_timing_without_an_acceleration_limit_names_the_joint(chain, tmp_path):
    # the URDF's velocities alone, and a file that gives joint_1's acceleration only
    only_model = JointLimits.of(chain.joints)
    one = JointLimits.of(chain.joints, {"joint_1": {"acceleration": 4.0}}, "one.yaml")
    path = program(tmp_path, "timing: optimal\nsegments:\n" + HOME + MOVE + "}\n")
    for given, names in ((only_model, "joint_1, joint_2"), (one, "joint_2, joint_3")):
        with pytest.raises(InputError, match=r"^" + path + r": timing: optimal needs an "
                           r"acceleration limit for every joint; " + names):
            load(chain, path, given)
