"""The closed-form kernel across a block of targets (``closed_form_lanes``,
and ``closed_form_lanes_ur`` for UR-like arms) against ``solve`` on each
target alone, and against the oracle's 4x4 matrix
FK (``test_closed_form_ik.Arm``): the same counts, codes and solutions to
the bit (no FMA contraction on either side, so each runs the same IEEE
operations), on seeded targets of several arms, at singularities that
``solve`` treats on its own path (the flag), and in blocks of 1, an odd
count and more than ``BLOCK``. Both backends."""

import inspect
import itertools
import math

import numpy as np
import pytest

from dq_fk.algebra import backend as backends
from dq_fk.kinematics.kernels import closed_form_kernel as kernel
from dq_fk.kinematics.kernels import closed_form_lanes as lanes
from dq_fk.kinematics.kernels import closed_form_lanes_ur as lanes_ur
from dq_fk.kinematics.kernels import closed_form_solve
from oracle import dq_of_matrix
from test_closed_form_ik import ARMS, CHECK, PI, TOOL, Arm, distance, labels

# a UR10-like table (other lengths than UR5's, no base): both UR-like arms
# run ``closed_form_lanes_ur``'s passes
UR10_ROWS = [("revolute", 0.0, 0.1273, 0.0, PI / 2), ("revolute", 0.0, 0.0, -0.612, 0.0),
             ("revolute", 0.0, 0.0, -0.5723, 0.0), ("revolute", 0.0, 0.163941, 0.0, PI / 2),
             ("revolute", 0.0, 0.1157, 0.0, -PI / 2), ("revolute", 0.0, 0.0922, 0.0, 0.0)]
ARMS = dict(ARMS, ur10=lambda: Arm(UR10_ROWS, tool=TOOL))
UR_LIKE = ("ur5", "ur10")

BACKENDS = ["numpy"] + (["numba"] if backends.numba_available() else [])
COUNT = {"numpy": 300, "numba": 4000}   # targets an arm (Python runs ~0.2 ms a target)
SINGULAR_BITS = kernel.SHOULDER_SINGULAR | kernel.ELBOW_SINGULAR | kernel.WRIST_SINGULAR


def modules(arm, backend):
    """``(module with solve_batch, module with solve)`` as ``backend`` runs them."""
    closed_form = arm.chain.closed_form
    return closed_form._run(backend, lanes_ur), closed_form._run(backend, closed_form_solve)


def outputs(n):
    return (np.full((n, 8, 6), np.nan), np.full((n, 8), -1, dtype=np.int64),
            np.full((n, 8, 2), np.nan), np.full(n, -1, dtype=np.int64))


def both(arm, goal, prefer, backend):
    """The block's answer and ``solve``'s on each target, on ``goal (N, 8)``."""
    batch, single = modules(arm, backend)
    g = arm.chain.closed_form.geometry
    block, alone = outputs(len(goal)), outputs(len(goal))
    batch.solve_batch(g, prefer, goal, *block)
    for n in range(len(goal)):
        alone[3][n] = single.solve(g, prefer[n], goal[n], alone[0][n], alone[1][n],
                                   alone[2][n])
    return block, alone


def assert_same(block, alone):
    q, code, errors, count = block
    np.testing.assert_array_equal(count, alone[3])
    for n in range(len(count)):
        k = count[n]
        np.testing.assert_array_equal(code[n, :k], alone[1][n, :k])
        np.testing.assert_array_equal(q[n, :k], alone[0][n, :k])
        np.testing.assert_array_equal(errors[n, :k], alone[2][n, :k])


def goals(arm, qs):
    """The oracle's poses of ``qs`` as the kernel's unit dual quaternions."""
    return np.ascontiguousarray(
        [dq_of_matrix(arm.pose(q)) for q in qs]).reshape(len(qs), 8)


def random_q(arm, n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(arm.chain.lower_limits, arm.chain.upper_limits, (n, 6))
    # some near the singular sets: the wrist nearly straight, joint 3 at 0
    # or a quarter turn (the elbow's branches then far from each other)
    q[: n // 20, 4] = rng.choice([1e-3, -1e-6, 1e-9], n // 20)
    q[n // 20: n // 10, 2] = rng.choice([0.0, math.pi / 2, -math.pi / 2], n // 10 - n // 20)
    return q


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["lirl15", "puma560", "puma560_mdh", "kuka", "ur5", "ur10"])
def test_the_block_is_solve_on_each_target_and_the_oracle_agrees(backend, name):
    arm = ARMS[name]()
    n = COUNT[backend] if name == "lirl15" else COUNT[backend] // 4
    q = random_q(arm, n, seed=20)
    goal = goals(arm, q)
    block, alone = both(arm, goal, np.zeros((n, 6)), backend)
    assert_same(block, alone)
    solutions, code, errors, count = block
    assert count.min() >= 1 and count.max() <= 8
    for t in range(0, n, max(1, n // 200)):    # the oracle on 200 of them (4x4 products)
        target = arm.pose(q[t])
        found = False
        for k in range(count[t]):
            position, rotation = distance(arm.pose(solutions[t, k]), target)
            # the reported FK errors are the distances of the solution's own
            # pose (over the check near a straight wrist: ``all`` repairs those)
            assert abs(errors[t, k, 0] - position) < 1e-13 + 1e-9 * position
            assert abs(errors[t, k, 1] - rotation) < 2e-8   # (the chord's asin near 0)
            if max(errors[t, k]) <= CHECK:
                assert position <= CHECK and rotation <= CHECK
                found |= np.abs(np.angle(np.exp(1j * (solutions[t, k] - q[t])))).max() < 1e-6
        # the configuration the target was made from is among them (unless
        # its wrist is within 1e-6 of straight: joints 4 and 6 then turn together)
        assert found or abs(math.sin(q[t, 4])) < 1e-5, t


def singular_q(name):
    """Configurations where ``solve`` leaves its general path."""
    stretched = {"lirl15": -math.atan2(0.66, 0.11), "ur5": 0.0, "ur10": 0.0}
    cases = [[0.3, 0.2, -0.4, 0.7, 0.0, 0.5],        # the wrist straight
             [0.3, 0.2, 0.0, 0.7, 0.0, 0.5],         # ... and joint 3 at 0
             [0.3, 0.2, math.pi / 2, 0.7, 1e-15, 0.5]]
    if name in stretched:
        cases.append([0.3, 0.2, stretched[name], 0.7, 0.8, 0.5])   # the elbow stretched
    return cases


def on_joint_1(arm, kind="spherical"):
    """A configuration with the wrist centre on the plane of joints 1 and 2
    (the shoulder's branches one, ``r = 0``: on joint 1's axis where the
    arm has no lateral offset), by bisection on the oracle's ``r`` (an arm
    where it changes sign with joint 3 at joint 2's 0.9)."""
    def r_at(q3):
        return labels(arm, [0.3, 0.9, q3, 0.7, 0.8, 0.5], kind)[1][0]
    grid = np.linspace(-math.pi, math.pi, 64)
    signs = np.sign([r_at(q3) for q3 in grid])
    i = int(np.flatnonzero(signs[:-1] != signs[1:])[0])
    low, high = grid[i], grid[i + 1]
    for _ in range(200):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if r_at(low) * r_at(middle) > 0 else (low, middle)
    return [0.3, 0.9, 0.5 * (low + high), 0.7, 0.8, 0.5]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["lirl15", "puma560", "kuka", "ur5", "ur10"])
def test_a_singular_target_in_a_block_takes_solves_own_path(backend, name):
    """One singular target a block among random ones, with a preference for
    the free angles that only ``solve``'s own path takes (joint 4 where the
    spherical wrist is straight, joint 6 where the UR's is): missed by the
    flag, the block's answer differs."""
    arm = ARMS[name]()
    singular = singular_q(name) + ([on_joint_1(arm)] if name == "puma560" else []) + (
        [on_joint_1(arm, "offset")] if name in UR_LIKE else [])
    q = random_q(arm, lanes.BLOCK * len(singular), seed=21)
    for i, row in enumerate(singular):
        q[lanes.BLOCK * i + 17] = row
    goal = goals(arm, q)
    prefer = np.tile([0.0, 0.0, 0.0, 1.1, 0.0, -0.6], (len(q), 1))
    block, alone = both(arm, goal, prefer, backend)
    assert_same(block, alone)
    for i in range(len(singular)):
        t = lanes.BLOCK * i + 17
        assert (block[1][t, :block[3][t]] & SINGULAR_BITS).any()   # a singular flag in a code
        for k in range(block[3][t]):
            assert max(distance(arm.pose(block[0][t, k]), arm.pose(q[t]))) <= CHECK


def passes_flagged(name, q):
    """Which targets of ``q`` (a block) the passes (plain Python) flag."""
    arm = ARMS[name]()
    goal, g = goals(arm, q), arm.chain.closed_form.geometry
    rows = lanes.rows_for_block()
    lanes.goals(g, goal, len(q), rows[0])
    for side in range(2):
        if name in UR_LIKE:
            for flipped in range(2):
                lanes_ur.elbows(g, side, flipped, len(q), rows[0], rows[1][2 * side + flipped])
        else:
            lanes.shoulders(g, side, len(q), rows[0], rows[1][side])
            for up in range(2):
                lanes.wrists(g, up, len(q), rows[0], rows[1][side], rows[2][2 * side + up])
    counts = (4, 0) if name in UR_LIKE else (2, 4)
    return [lanes.flagged(rows[0], rows[1], counts[0], rows[2], counts[1], j)
            for j in range(len(q))]


@pytest.mark.parametrize("name", UR_LIKE)
def test_the_flag_marks_exactly_the_degenerate_ur_targets(name):
    """The UR passes' flags on a block: set on the wrist straight, the elbow
    stretched and the shoulder's branches one, on none of the random
    targets around them (none near the singular sets: no singular code in
    ``solve``'s answer for them)."""
    arm = ARMS[name]()
    rng = np.random.default_rng(25)
    q = rng.uniform(-math.pi, math.pi, (40, 6))
    q[:, 4] = rng.choice([-1.0, 1.0], 40) * rng.uniform(0.3, 2.8, 40)    # the wrist bent
    q[:, 2] = rng.choice([-1.0, 1.0], 40) * rng.uniform(0.3, 2.8, 40)    # the elbow too
    singular = singular_q(name) + [on_joint_1(arm, "offset")]
    at = [3, 11, 12, 25, 39]
    for i, row in zip(at, singular):
        q[i] = row
    assert passes_flagged(name, q) == [j in at for j in range(len(q))]
    goal = goals(arm, q)
    block, alone = both(arm, goal, np.zeros((len(q), 6)), "numpy")
    assert_same(block, alone)
    singular = block[1] & SINGULAR_BITS
    for j in set(range(len(q))) - set(at):
        assert not singular[j, :block[3][j]].any(), j


def near_singular_q(name):
    """Configurations from 1e-12 to 4e-6 (rad, or of ``h``) from where two of
    a target's candidates meet: the elbow stretched, the wrist straight, the
    shoulder's branches one (on arms with a lateral offset)."""
    stretched = {"lirl15": -math.atan2(0.66, 0.11), "ur5": 0.0, "ur10": 0.0}
    near = (1e-12, 1e-10, 3e-10, 1e-9, 3e-9, 1e-8, 1e-7, 3e-7, -1e-6, 4e-6)
    cases = [[0.3, 0.2, -0.4, 0.7, v, 0.5] for v in near]
    if name in stretched:
        cases += [[0.3, 0.2, stretched[name] + d, 0.7, 0.8, 0.5] for d in near]
    arm = ARMS[name]()
    if name == "puma560" or name in UR_LIKE:
        row = on_joint_1(arm, "offset" if name in UR_LIKE else "spherical")
        cases += [[*row[:2], row[2] + d, *row[3:]] for d in near]
    return cases


def apart(solutions):
    """Whether every two rows of ``solutions`` differ by more than ``SAME``
    in a joint (angles: modulo 2 pi)."""
    for a, b in itertools.combinations(solutions, 2):
        if np.abs(np.remainder(a - b + math.pi, 2 * math.pi) - math.pi).max() <= kernel.SAME:
            return False
    return True


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", ["lirl15", "puma560", "ur5", "ur10"])
def test_targets_no_pass_flags_have_no_two_solutions_the_same(backend, name):
    """Of a target no pass flags, ``keep`` writes each candidate without its
    search for an earlier one the same (``solve`` and the block alike): no
    two are within ``SAME`` of each other, near the singular sets too
    (checked here on the answers); the block's answer is ``solve``'s.
    (With ``SAME`` at 1e-5 this fails: two branches within it, not
    flagged.)"""
    arm = ARMS[name]()
    near = near_singular_q(name)
    q = random_q(arm, lanes.BLOCK * 2, seed=26)
    at = list(range(3, 3 + 4 * len(near), 4))
    for i, row in zip(at, near):
        q[i] = row
    goal = goals(arm, q)
    block, alone = both(arm, goal, np.zeros((len(q), 6)), backend)
    assert_same(block, alone)
    flags = passes_flagged(name, q[:lanes.BLOCK]) + passes_flagged(name, q[lanes.BLOCK:])
    assert 0 < sum(flags[i] for i in at) < len(near)   # (both sides of the flags' edge)
    for t in range(len(q)):
        if not flags[t]:
            assert apart(block[0][t, :block[3][t]]), t


def test_the_flag_marks_exactly_the_degenerate_targets():
    """The passes' flags (plain Python) on a block: set on each singular
    target, on none of the random ones around it."""
    arm = ARMS["puma560"]()
    q = random_q(arm, 20, seed=22)[10:]   # (none near the singular sets)
    singular = singular_q("puma560")[:1] + [on_joint_1(arm)]
    q = np.vstack([q[:4], singular[0], q[4:], singular[1]])
    assert passes_flagged("puma560", q) == [j in (4, len(q) - 1) for j in range(len(q))]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n", [1, 37, 2 * lanes.BLOCK + 5])
@pytest.mark.parametrize("name", ["lirl15", "ur5"])
def test_blocks_of_any_size(backend, n, name):
    arm = ARMS[name]()
    goal = goals(arm, random_q(arm, n, seed=23))
    assert_same(*both(arm, goal, np.zeros((n, 6)), backend))


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_batch_through_ik_all_is_the_block(backend):
    """``ik_all``'s batch (``ClosedForm.all``: ``closed_form_call.solved`` calls the block)
    gives each target's solutions as ``solve`` alone does, in its order."""
    arm = ARMS["lirl15"]()
    rng = np.random.default_rng(24)
    q = rng.uniform(arm.chain.lower_limits, arm.chain.upper_limits, (150, 6))
    goal = arm.chain.closed_form.goal(goals(arm, q), backend)[0]   # (as ``ik_all`` makes it)
    block, alone = both(arm, goal, np.zeros((len(q), 6)), backend)
    result = arm.chain.closed_form.all(goal, None, False, backend)
    for t in range(len(q)):
        mine = result.q[result.target == t]
        np.testing.assert_array_equal(mine, alone[0][t, :alone[3][t]])


def test_no_name_is_two_things_in_the_compiled_module():
    """``closed_form_numba`` runs all the modules' source as one: a constant
    of one module named like another's (a row of the lanes called ``Q1``,
    the ``atan2``'s coefficient ``Q1``) would change the other's value."""
    from dq_fk.kinematics.kernels import closed_form_numba
    seen, defined = {}, {}
    for module in closed_form_numba.MODULES + (lanes, lanes_ur):
        for name, value in vars(module).items():
            if name.isupper() and isinstance(value, (int, float)):
                assert seen.setdefault(name, value) == value, (name, module.__name__)
            # a function too (the UR passes' ``kept`` once replaced the spherical one's)
            if inspect.isfunction(value) and value.__module__ == module.__name__:
                assert defined.setdefault(name, module) is module, (name, module.__name__)
