"""Closed-form inverse kinematics (issue 19), judged by oracles that share no code.

Every solution goes back through test/oracle.py's 4x4 DH matrices; the set
of solutions is compared with a brute-force search written here (damped
least squares on the oracle from 1,000 seeded random starts per pose); the
labels are computed here from the oracle's frames by their definitions
(``dq_fk.kinematics.arm_configurations``). Tolerances: the closed form's
check, 1e-12 m and rad, plus the oracle's own rounding (1e-13); solutions
are the same when every joint agrees within 1e-6 rad (what the search's
1e-11 convergence pins a joint to, away from singularities).
"""

import math

import numpy as np
import pytest

from dq_fk import DHChain, DHJoint, InputError, ModifiedDHChain
from dq_fk.kinematics.kernels import closed_form_frames as frames
from dq_fk.kinematics.kernels import closed_form_kernel as kernel
from oracle import (LIRL15_ROWS, PANDA_MDH_ROWS, chain_matrices, dq_of_matrix,
                    matrix_of_dq, rot_x, rot_z, trans)

CHECK = 1e-12 + 1e-13     # m and rad: the closed form's check and the oracle's rounding
SAME = 1e-6               # rad
PI = math.pi
# (type, theta_offset, d, a, alpha): written out here from the published tables.
UR5_ROWS = [("revolute", 0.0, 0.089159, 0.0, PI / 2), ("revolute", 0.0, 0.0, -0.425, 0.0),
            ("revolute", 0.0, 0.0, -0.39225, 0.0), ("revolute", 0.0, 0.10915, 0.0, PI / 2),
            ("revolute", 0.0, 0.09465, 0.0, -PI / 2), ("revolute", 0.0, 0.0823, 0.0, 0.0)]
PUMA560_ROWS = [("revolute", 0.0, 0.0, 0.0, PI / 2), ("revolute", 0.0, 0.0, 0.4318, 0.0),
                ("revolute", 0.0, 0.15005, 0.0203, -PI / 2),
                ("revolute", 0.0, 0.4318, 0.0, PI / 2),
                ("revolute", 0.0, 0.0, 0.0, -PI / 2), ("revolute", 0.0, 0.0, 0.0, 0.0)]
# Craig's Puma 560, modified DH: (type, theta_offset, d_i, a_{i-1}, alpha_{i-1})
PUMA560_MDH_ROWS = [("revolute", 0.0, 0.0, 0.0, 0.0), ("revolute", 0.0, 0.0, 0.0, -PI / 2),
                    ("revolute", 0.0, 0.15005, 0.4318, 0.0),
                    ("revolute", 0.0, 0.4318, 0.0203, -PI / 2),
                    ("revolute", 0.0, 0.0, 0.0, PI / 2), ("revolute", 0.0, 0.0, 0.0, -PI / 2)]
# A KUKA KR-like table with offsets in theta (standard DH)
KUKA_ROWS = [("revolute", 0.0, 0.675, 0.26, -PI / 2), ("revolute", -PI / 2, 0.0, 0.68, 0.0),
             ("revolute", PI / 2, 0.0, 0.035, PI / 2), ("revolute", 0.0, -0.67, 0.0, -PI / 2),
             ("revolute", 0.0, 0.0, 0.0, PI / 2), ("revolute", PI, -0.158, 0.0, 0.0)]
BASE = trans(0.3, -0.2, 0.5) @ rot_z(0.7) @ rot_x(0.2)
TOOL = trans(0.01, 0.02, 0.12) @ rot_x(-0.4)
LIMITS = {"lirl15": [(-2.967, 2.967), (-1.745, 2.705), (-2.618, 1.484), (-3.316, 3.316),
                     (-2.182, 2.182), (-6.283, 6.283)]}


class Arm:
    """A table, its convention, base and tool (4x4), and the chain made of it."""

    def __init__(self, rows, convention="standard", base=None, tool=None, limits=None):
        self.rows, self.convention = rows, convention
        self.base = np.eye(4) if base is None else base
        self.tool = np.eye(4) if tool is None else tool
        limits = limits or [(-2 * PI, 2 * PI)] * len(rows)
        joints = [DHJoint(f"j{i + 1}", kind, theta, d, a, alpha, *limits[i])
                  for i, (kind, theta, d, a, alpha) in enumerate(rows)]
        make = DHChain if convention == "standard" else ModifiedDHChain
        self.chain = make(joints, base=dq_of_matrix(self.base), tool=dq_of_matrix(self.tool))

    def frames(self, q):
        return [self.base @ m for m in chain_matrices(self.rows, q, self.convention)]

    def pose(self, q):
        return self.frames(q)[-1] @ self.tool

    def axes(self, q):
        """(point, direction) of each joint's axis in the world."""
        frames = self.frames(q)
        if self.convention == "standard":
            frames = [self.base] + frames[:-1]
        return [(m[:3, 3], m[:3, 2]) for m in frames]


ARMS = {"lirl15": lambda: Arm(LIRL15_ROWS, limits=LIMITS["lirl15"]),
        "ur5": lambda: Arm(UR5_ROWS, base=BASE, tool=TOOL),
        "puma560": lambda: Arm(PUMA560_ROWS, tool=TOOL),
        "puma560_mdh": lambda: Arm(PUMA560_MDH_ROWS, "modified", BASE, TOOL),
        "kuka": lambda: Arm(KUKA_ROWS, base=BASE)}


def distance(a, b):
    """Position (m) and rotation (rad) between two 4x4 poses."""
    chord = np.linalg.norm(a[:3, :3] - b[:3, :3]) / (2 * math.sqrt(2))
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3])), 2 * math.asin(min(1.0, chord))


def wrapped(q):
    return np.angle(np.exp(1j * np.asarray(q)))


def meeting_point(p1, u1, p2, u2):
    """The point nearest both lines (their meeting point when they meet)."""
    w = p1 - p2
    b, d, e = u1 @ u2, u1 @ w, u2 @ w
    s, t = (b * e - d) / (1 - b * b), (e - b * d) / (1 - b * b)
    return 0.5 * (p1 + s * u1 + p2 + t * u2)


def labels(arm, q, kind):
    """(shoulder, elbow, wrist) by the definitions, and the three
    quantities whose signs they are."""
    axes = arm.axes(q)
    (o1, z1), (o2, _), (o3, _), (o4, z4), (o5, z5), (o6, z6) = axes
    x1 = arm.frames(q)[0][:3, 0]      # DH frame 1's x axis, in either convention
    if kind == "spherical":
        w = meeting_point(o4, z4, o5, z5)
        p = w
    else:
        w = meeting_point(o5, z5, o6, z6)
        p = o4
    r = x1 @ (w - o1)
    e = np.sign(r) * np.cross(p - o2, o3 - o2) @ np.cross(x1, z1)
    f = np.cross(z4, z6) @ z5
    names = ("front" if r >= 0 else "back", "up" if e >= 0 else "down",
             "noflip" if f >= 0 else "flip")
    return names, (r, e, f)


def batch_frames(arm, q):
    """DH frames 1..n in the world for every row of ``q (N, n)``: the
    oracle's matrices, entry by entry, on arrays."""
    m = np.broadcast_to(arm.base, (len(q), 4, 4))
    frames = []
    for (_, theta, d, a, alpha), angle in zip(arm.rows, q.T):
        ct, st = np.cos(theta + angle), np.sin(theta + angle)
        ca, sa = math.cos(alpha), math.sin(alpha)
        link = np.zeros((len(q), 4, 4))
        link[:, 3, 3] = 1.0
        if arm.convention == "standard":
            link[:, 0] = np.stack([ct, -st * ca, st * sa, a * ct], axis=1)
            link[:, 1] = np.stack([st, ct * ca, -ct * sa, a * st], axis=1)
            link[:, 2, 1:] = (sa, ca, d)
        else:
            link[:, 0, :2], link[:, 0, 3] = np.stack([ct, -st], axis=1), a
            link[:, 1] = np.stack([st * ca, ct * ca, -sa + 0 * ct, -sa * d + 0 * ct], axis=1)
            link[:, 2] = np.stack([st * sa, ct * sa, ca + 0 * ct, ca * d + 0 * ct], axis=1)
        m = m @ link
        frames.append(m)
    return frames


def brute_force(arm, target, seeds=1000, seed=7):
    """Distinct solutions (wrapped into (-pi, pi]) of the oracle's pose
    ``target`` from ``seeds`` random starts: damped least squares on the
    oracle's frames, vectorised over the starts."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-PI, PI, (seeds, 6))
    for _ in range(150):
        frames = batch_frames(arm, q)
        pose = frames[-1] @ arm.tool
        axes = [np.broadcast_to(arm.base, pose.shape)] + frames[:-1] \
            if arm.convention == "standard" else frames
        jacobian = np.stack([np.concatenate([np.cross(m[:, :3, 2], pose[:, :3, 3] - m[:, :3, 3]),
                                             m[:, :3, 2]], axis=1) for m in axes], axis=2)
        error_p = target[:3, 3] - pose[:, :3, 3]
        skew = target[:3, :3] @ np.swapaxes(pose[:, :3, :3], 1, 2)
        error_r = 0.5 * np.stack([skew[:, 2, 1] - skew[:, 1, 2], skew[:, 0, 2] - skew[:, 2, 0],
                                  skew[:, 1, 0] - skew[:, 0, 1]], axis=1)
        e = np.concatenate([error_p, error_r], axis=1)
        size = np.einsum("ij,ij->i", e, e)
        normal = jacobian @ np.swapaxes(jacobian, 1, 2) + \
            (1e-3 * np.minimum(size, 1.0) + 1e-30)[:, None, None] * np.eye(6)
        step = np.einsum("nji,nj->ni", jacobian, np.linalg.solve(normal, e))
        q = wrapped(q + np.clip(step, -0.5, 0.5))
    converged = [row for row in q if max(distance(arm.pose(row), target)) < 1e-11]
    return distinct(converged)


def distinct(rows):
    kept = []
    for row in rows:
        if all(np.abs(wrapped(row - k)).max() > SAME for k in kept):
            kept.append(row)
    return kept


def random_q(arm, count, seed):
    limits = np.array([(j.lower, j.upper) for j in arm.chain.joints])
    return np.random.default_rng(seed).uniform(limits[:, 0], limits[:, 1], (count, 6))


@pytest.mark.parametrize("name", sorted(ARMS))
def test_every_solution_is_at_the_target_by_the_oracle_and_labelled_by_definition(name):
    arm = ARMS[name]()
    kind = arm.chain.closed_form.kind
    assert kind == ("ur" if name == "ur5" else "spherical")
    for q_true in random_q(arm, 40, seed=len(name)):
        target = arm.pose(q_true)
        solutions = arm.chain.ik_all(dq_of_matrix(target))
        assert len(solutions) >= 1
        for solution in solutions:
            assert np.all(np.isfinite(solution.q))
            assert max(distance(arm.pose(solution.q), target)) <= CHECK
            assert solution.position_error <= 1e-12 and solution.rotation_error <= 1e-12
            assert np.all(solution.q >= arm.chain.lower_limits)
            assert np.all(solution.q <= arm.chain.upper_limits)
            names, values = labels(arm, solution.q, kind)
            config = solution.configuration
            for label, got, value in zip(("shoulder", "elbow", "wrist"),
                                         (config.shoulder, config.elbow, config.wrist),
                                         values):
                if label not in solution.singular:
                    assert got == names[("shoulder", "elbow", "wrist").index(label)], \
                        (name, label, value)
            assert list(config.turns) == [round((v - w) / (2 * PI)) for v, w in
                                          zip(solution.q, wrapped(solution.q))]
        # the joint values the target came from are among them
        assert min(np.abs(s.q - q_true).max() for s in solutions) < SAME


@pytest.mark.parametrize("name", ["lirl15", "ur5", "puma560_mdh", "kuka"])
def test_the_solutions_are_those_a_brute_force_search_finds(name):
    arm = ARMS[name]()
    for q_true in random_q(arm, 2, seed=11):
        target = arm.pose(q_true)
        found = brute_force(arm, target)
        solutions = arm.chain.ik_all(dq_of_matrix(target), respect_limits=False)
        closed = [s.q for s in solutions]
        assert len(distinct(closed)) == len(closed)          # none twice
        assert len(closed) == len(found), (len(closed), len(found))
        for row in found:
            assert min(np.abs(wrapped(row - c)).max() for c in closed) < SAME


def test_within_the_limits_every_turn_that_fits():
    arm = ARMS["lirl15"]()
    lower, upper = arm.chain.lower_limits, arm.chain.upper_limits
    for q_true in random_q(arm, 20, seed=3):
        target = dq_of_matrix(arm.pose(q_true))
        free = arm.chain.ik_all(target, respect_limits=False)
        expected = []
        for s in free:
            options = [[v + 2 * PI * k for k in range(-3, 4) if lower[i] <= v + 2 * PI * k
                        <= upper[i]] for i, v in enumerate(s.q)]
            expected += [np.array(c) for c in np.array(np.meshgrid(*options)).reshape(6, -1).T]
        limited = arm.chain.ik_all(target)
        assert len(limited) == len(expected)
        for row in expected:
            assert min(np.abs(row - s.q).max() for s in limited) < 1e-12


def singular_cases():
    """(name, q) at singularities: the wrist straight, LIRL15's wrist
    centre on joint 1's axis, the elbow stretched."""
    lirl15_stretched = -math.atan2(0.66, 0.11)     # q3 lining a3 up with d4
    return [("lirl15", [0.3, 0.2, -0.4, 0.7, 0.0, 0.5], "wrist"),
            ("lirl15", [0.3, 0.2, lirl15_stretched, 0.7, 0.8, 0.5], "elbow"),
            ("puma560", [0.3, 0.2, -0.4, 0.7, 0.0, 0.5], "wrist"),
            ("ur5", [0.3, -1.2, 0.8, 0.7, 0.0, 0.5], "wrist"),
            ("ur5", [0.3, -1.2, 0.0, 0.7, 0.6, 0.5], "elbow")]


@pytest.mark.parametrize("name, q, singularity", singular_cases())
def test_at_a_singularity_one_solution_marked_and_none_nan(name, q, singularity):
    arm = ARMS[name]()
    target = arm.pose(q)
    solutions = arm.chain.ik_all(dq_of_matrix(target), q0=q, respect_limits=False)
    marked = [s for s in solutions if singularity in s.singular]
    assert marked
    for s in solutions:
        assert np.all(np.isfinite(s.q))
        assert max(distance(arm.pose(s.q), target)) <= CHECK
    # the branches that meet there count once: no two marked solutions
    # differ in that label alone
    others = [name for name in ("shoulder", "elbow", "wrist") if name != singularity]
    keys = [tuple(getattr(s.configuration, n) for n in others) for s in marked]
    assert len(keys) == len(set(keys))
    if singularity == "wrist":    # joints 4 and 6 free together: q0's joint 4 taken
        assert any(abs(wrapped(s.q[3] - q[3])) < 1e-9 for s in marked)


def test_a_straight_wrist_keeps_a_family_its_preferred_joint_6_puts_out_of_reach():
    """UR5's wrist exactly straight, its elbow near stretched: joint 6 is
    free, frame 4's point goes round a circle of radius d5 with it, and
    at the preferred 0 the elbow of q's shoulder side does not reach it.
    That side's solutions are there all the same (marked, at the target by
    the oracle), for one target and in a batch (across targets from 64)."""
    arm = ARMS["ur5"]()
    q = [0.3, 0.2, -0.4, 0.7, 0.0, 0.5]
    target = arm.pose(q)
    one = arm.chain.ik_all(dq_of_matrix(target), respect_limits=False)
    batch = arm.chain.ik_all(np.stack([dq_of_matrix(target)] * 70), respect_limits=False)
    for solutions in (one, batch.for_target(0), batch.for_target(69)):
        same_side = [s for s in solutions if abs(wrapped(s.q[0] - q[0])) < 1e-9]
        assert same_side and all("wrist" in s.singular for s in same_side)
        for s in solutions:
            assert np.all(np.isfinite(s.q))
            assert max(distance(arm.pose(s.q), target)) <= CHECK


def test_the_wrist_centre_at_the_shoulder_offset_merges_the_shoulders():
    """The Puma's wrist centre on the plane of joint 1's axis and joint 2's
    (r = 0, found by bisection on the oracle's r): front and back meet,
    and a solution there is marked."""
    arm = ARMS["puma560"]()

    def r_at(q3):
        return labels(arm, [0.3, 0.9, q3, 0.7, 0.8, 0.5], "spherical")[1][0]
    low, high = -1.0, 1.0
    assert r_at(low) * r_at(high) < 0
    for _ in range(200):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if r_at(low) * r_at(middle) > 0 else (low, middle)
    q = [0.3, 0.9, 0.5 * (low + high), 0.7, 0.8, 0.5]
    assert abs(r_at(q[2])) < 1e-12
    target = arm.pose(q)
    solutions = arm.chain.ik_all(dq_of_matrix(target), respect_limits=False)
    marked = [s for s in solutions if "shoulder" in s.singular]
    assert marked
    keys = [(s.configuration.elbow, s.configuration.wrist) for s in marked]
    assert len(keys) == len(set(keys))
    for s in solutions:
        assert np.all(np.isfinite(s.q))
        assert max(distance(arm.pose(s.q), target)) <= CHECK
    assert min(np.abs(wrapped(s.q - q)).max() for s in solutions) < SAME


def test_the_wrist_centre_on_joint_1s_axis_leaves_joint_1_free():
    arm = ARMS["lirl15"]()
    rotation = rot_z(0.4) @ rot_x(2.5)
    target = trans(0, 0, 1.2) @ rotation @ trans(0, 0, 0.1)   # the wrist centre at (0, 0, 1.2)
    solutions = arm.chain.ik_all(dq_of_matrix(target), q0=[0.25, 0, 0, 0, 0, 0],
                                 respect_limits=False)
    assert len(solutions) >= 1
    for s in solutions:
        assert "shoulder" in s.singular
        assert abs(s.q[0] - 0.25) < 1e-12
        assert max(distance(arm.pose(s.q), target)) <= CHECK


@pytest.mark.parametrize("q, near", [([0.3, 0.2, -0.4, 0.7, 1e-7, 0.5], "wrist"),
                                     ([0.3, 0.2, -math.atan2(0.66, 0.11) + 1e-5, 0.7, 0.8, 0.5],
                                      "elbow")])
def test_near_a_singularity_the_solutions_are_exact_and_complete(q, near):
    """Near it the branches are apart again: every solution has its partner
    that differs in that label alone."""
    arm = ARMS["lirl15"]()
    target = arm.pose(q)
    solutions = arm.chain.ik_all(dq_of_matrix(target), respect_limits=False)
    for s in solutions:
        assert max(distance(arm.pose(s.q), target)) <= CHECK
    # (joints 4 and 6 are pinned only to ~1e-16 / sin q5 there)
    assert min(np.abs(wrapped(s.q - q)).max() for s in solutions) < SAME
    keys = [(s.configuration.shoulder, s.configuration.elbow, s.configuration.wrist)
            for s in solutions]
    assert len(set(keys)) == len(keys)
    index = ("shoulder", "elbow", "wrist").index(near)
    for key in keys:
        partner = list(key)
        partner[index] = [c for c in {"wrist": ("noflip", "flip"), "elbow": ("up", "down")}[near]
                          if c != key[index]][0]
        assert tuple(partner) in keys


def test_ik_picks_the_solution_nearest_q0_or_in_the_configuration():
    arm = ARMS["lirl15"]()
    q = np.array([0.4, 0.3, -0.5, 1.0, 0.7, -0.3])
    target = dq_of_matrix(arm.pose(q))
    solutions = arm.chain.ik_all(target)
    for s in solutions:
        near = arm.chain.ik(target, q0=s.q + 0.01)
        assert near.status == "converged" and near.iterations == 0
        np.testing.assert_allclose(near.q, s.q, atol=1e-12)
        picked = arm.chain.ik(target, configuration=s.configuration.as_dict())
        np.testing.assert_allclose(picked.q, s.q, atol=1e-12)
    flipped = arm.chain.ik(target, configuration={"wrist": "flip"})
    assert labels(arm, flipped.q, "spherical")[0][2] == "flip"
    # a batch, in the form of the pair (position, quaternion)
    rows = random_q(arm, 30, seed=5)
    batch = np.array([dq_of_matrix(arm.pose(r)) for r in rows])
    result = arm.chain.ik(batch, q0=rows)
    assert np.all(result.success)
    np.testing.assert_allclose(result.q, rows, atol=1e-9)
    # with seeds the numerical search from q0, as before
    assert arm.chain.ik(target, q0=q + 0.01, seeds=1).iterations > 0



def test_equally_near_turns_go_to_the_larger_whatever_the_sign_of_zero():
    """Joint 4 at a half turn (LIRL15's range is +-3.316 rad, so +pi and
    -pi both fit) asked from joint 4 at +-1e-13: both turns are equally
    near but for rounding, and either sign of the start gets +pi, so the
    URDF and the DH model of one arm, whose FK round differently, agree."""
    arm = ARMS["lirl15"]()
    q = np.array([0.1, 0.5, 0.2, math.pi, 0.6, 0.3])
    target = dq_of_matrix(arm.pose(q))
    for start in (1e-13, -1e-13):
        result = arm.chain.ik(target, q0=[0.1, 0.5, 0.2, start, 0.6, 0.3])
        assert result.q[3] == pytest.approx(math.pi, abs=1e-9)
        assert max(distance(arm.pose(result.q), arm.pose(q))) <= 1e-12

def test_a_configuration_that_does_not_reach_says_so():
    arm = ARMS["lirl15"]()
    target = dq_of_matrix(arm.pose([0.4, 0.3, -0.5, 1.0, 0.7, -0.3]))
    result = arm.chain.ik(target, configuration={"shoulder": "back", "elbow": "down"})
    assert result.status in ("limited", "unreachable") and not result.success
    with pytest.raises(InputError, match="configuration.elbow: expected up or down"):
        arm.chain.ik(target, configuration={"elbow": "sideways"})
    with pytest.raises(InputError, match="configuration: unknown key"):
        arm.chain.ik(target, configuration={"knee": "up"})


def test_other_chains_have_no_closed_form_and_say_why():
    panda = Arm(PANDA_MDH_ROWS, "modified").chain
    assert panda.closed_form is None
    with pytest.raises(InputError, match="7 joints: the closed form needs six revolute"):
        panda.ik_all(dq_of_matrix(np.eye(4)))
    offset = [r if i != 4 else (r[0], r[1], r[2], 0.05, r[4]) for i, r in enumerate(LIRL15_ROWS)]
    arm = Arm(offset, limits=LIMITS["lirl15"])
    assert arm.chain.closed_form is None
    with pytest.raises(InputError, match="no closed form: the axes of joints 4 and 5"):
        arm.chain.ik_all(dq_of_matrix(arm.pose(np.zeros(6))))
    # ik still solves it, numerically
    q = np.array([0.4, 0.3, -0.5, 1.0, 0.7, -0.3])
    result = arm.chain.ik(dq_of_matrix(arm.pose(q)), q0=q + 0.01)
    assert result.success and result.iterations > 0


def test_backends_and_batches_agree():
    arm = ARMS["ur5"]()
    rows = random_q(arm, 50, seed=9)
    batch = np.array([dq_of_matrix(arm.pose(r)) for r in rows])
    numpy_all = arm.chain.ik_all(batch, backend="numpy")
    numba_all = arm.chain.ik_all(batch, backend="numba")
    np.testing.assert_allclose(numpy_all.q, numba_all.q, atol=1e-12)
    for k in (0, 17, 49):
        one = arm.chain.ik_all(batch[k])
        np.testing.assert_allclose(one.q, numba_all.for_target(k).q, atol=1e-12)


def test_a_batch_on_every_core_is_the_batch_in_pieces():
    arm = ARMS["lirl15"]()
    q = random_q(arm, 20000, seed=13)          # above numba_backend.PARALLEL_MIN
    batch = arm.chain.fk(q)
    whole = arm.chain.ik_all(batch, backend="numba")
    pieces = [arm.chain.ik_all(batch[k:k + 5000], backend="numba") for k in range(0, 20000, 5000)]
    np.testing.assert_array_equal(whole.q, np.concatenate([p.q for p in pieces]))
    np.testing.assert_array_equal(whole.target,
                                  np.concatenate([p.target + 5000 * k for k, p in enumerate(pieces)]))


def test_a_solution_that_fails_the_fk_check_is_repaired(nudged_batch):
    """The kernel's answer nudged by 1e-7 rad (as rounding near a
    singularity might leave it): the check refuses it, a few damped
    least-squares steps bring it back to 1e-12, and it is returned. A batch
    of one target: a single target's compiled call checks inside itself
    and would not meet the nudged batch."""
    arm = ARMS["puma560"]()
    target = dq_of_matrix(arm.pose([0.3, 0.2, -0.4, 0.7, 0.9, 0.5]))
    exact = arm.chain.closed_form.every(target, respect_limits=False)
    repaired = arm.chain.ik_all(target[None], respect_limits=False)
    assert len(repaired) == len(exact)
    np.testing.assert_allclose(repaired.q, exact.q, atol=1e-9)
    for s in repaired:
        assert max(distance(arm.pose(s.q), matrix_of_dq(target))) <= CHECK
        assert s.position_error <= 1e-12 and s.rotation_error <= 1e-12


@pytest.mark.parametrize("name", ["ur5", "puma560", "puma560_mdh"])
def test_the_fk_check_measures_a_wrong_solution_as_the_oracle_does(name):
    """The kernel's FK check (``fk_errors``: the wrist's links row by row,
    the tool folded off the target instead of composed) on joint values
    1e-3 rad off a solution, with a base and a tool: its errors are the
    oracle's 4x4 distance of their pose from the target."""
    arm = ARMS[name]()
    g = arm.chain.closed_form.geometry
    rng = np.random.default_rng(193)
    for _ in range(20):
        q = rng.uniform(-PI, PI, 6)
        target = arm.pose(q)
        wrong = q + rng.uniform(-1e-3, 1e-3, 6)
        f = [g[kernel.THETA + i] + wrong[i] for i in range(6)]
        cs = [v for angle in f for v in (math.cos(angle), math.sin(angle))]
        rt, tx, ty, tz = frames.pose_of(dq_of_matrix(target))
        rb, bx, by, bz = frames.stored(g, kernel.BASE_INV)
        r, x, y, z = kernel.compose(rb, bx, by, bz, rt, tx, ty, tz)
        goal = kernel.compose(r, x, y, z, *frames.stored(g, kernel.TOOL_INV))
        distance2, chord = kernel.fk_errors(g, kernel.arm_fk(g, *cs[:6]), tuple(cs[6:]), goal)
        expected = distance(arm.pose(wrong), target)
        assert expected[0] > 1e-5 and expected[1] > 1e-5
        np.testing.assert_allclose(math.sqrt(distance2), expected[0], rtol=1e-9)
        np.testing.assert_allclose(2 * math.asin(math.sqrt(chord) * kernel.CHORD_TO_SINE),
                                   expected[1], rtol=1e-9)


def perturbed_puma():
    """The Puma 560 with its wrist within the closed form's tolerance of
    spherical, not on it: the solutions are ~6e-13 off their targets."""
    rows = [list(row) for row in PUMA560_ROWS]
    rows[3][3], rows[4][2], rows[4][4] = 4e-13, -3e-13, -PI / 2 + 6e-13
    return Arm([tuple(row) for row in rows], base=BASE, tool=TOOL)


@pytest.mark.parametrize("name", ["lirl15", "ur5", "puma560", "puma560_mdh", "kuka", "perturbed"])
def test_every_solution_reports_its_own_poses_errors(name):
    """Each solution's reported FK errors, the flipped wrists' included, are
    the oracle's distance of its own pose from the target, to the oracle's
    rounding (5e-15: up to 2.4e-15 seen on KUKA); on a wrist within the
    tolerance of spherical too, whose errors (~6e-13) the check must see."""
    arm = perturbed_puma() if name == "perturbed" else ARMS[name]()
    flipped = 0
    for q_true in random_q(arm, 60, seed=195):
        target = arm.pose(q_true)
        for solution in arm.chain.ik_all(dq_of_matrix(target)):
            # wrapped: the kernel checks the angles before their turns are added
            expected = distance(arm.pose(wrapped(solution.q)), target)
            assert abs(solution.position_error - expected[0]) <= 5e-15
            assert abs(solution.rotation_error - expected[1]) <= 5e-15
            flipped += solution.configuration.wrist == "flip"
    assert flipped > 60
