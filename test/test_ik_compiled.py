"""The compiled damped-least-squares search against the numpy one and the matrix oracles.

The numba backend runs the whole search compiled (kernels/dls_kernel.py);
the numpy backend is the fallback. The two draw their random seeds in a
different order, so they may land on different solutions: each solution is
judged by test/oracle.py's (and test/urdf_oracle.py's) 4x4 matrices, which
share no code with dq_fk, and the statuses must agree.
"""

import math
import os

import numpy as np
import pytest

pytest.importorskip("numba")   # (a skip fails in CI: test/conftest.py)

from dq_fk import DHChain, InputError, KinematicTree, ModifiedDHChain  # noqa: E402
from dq_fk.kinematics.kernels import kernel_set  # noqa: E402
from oracle import (LIRL15_ROWS, PANDA_MDH_BASE, PANDA_MDH_ROWS, PANDA_MDH_TOOL,  # noqa: E402
                    chain_matrices, dq_of_matrix)
from test_inverse_kinematics import REACH, pose_distance, planar_arm, planar_target  # noqa: E402
from urdf_oracle import MatrixURDF  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TOLERANCE = 1e-9          # m and rad, the solver's defaults
ORACLE_SLACK = 1e-12      # the oracle's own rounding


def panda():
    chain = ModifiedDHChain.from_yaml(os.path.join(HERE, "config", "panda_mdh.yaml"))
    return chain, lambda q: PANDA_MDH_BASE @ chain_matrices(
        PANDA_MDH_ROWS, q, "modified")[-1] @ PANDA_MDH_TOOL


def branchy():
    """A URDF tree with a prismatic lift, a continuous joint and a branch."""
    path = os.path.join(HERE, "urdf", "branchy.urdf")
    tree = KinematicTree.from_file(path)
    with open(path, encoding="utf-8") as stream:
        oracle = MatrixURDF(stream.read())
    return tree, lambda q: oracle.link_poses(dict(zip(tree.joint_names, q)))["left_tool"]


def random_within(model, rng, count):
    lower, upper = model.lower_limits, model.upper_limits
    return rng.uniform(np.where(np.isfinite(lower), lower, -math.pi),
                       np.where(np.isfinite(upper), upper, math.pi),
                       (count, len(lower)))


def check_at_targets(result, matrix, q_true, model):
    """Every target converged, within the limits, and there by the oracle."""
    assert list(result.status) == ["converged"] * len(q_true)
    assert np.all((result.q >= model.lower_limits) & (result.q <= model.upper_limits))
    for k, q in enumerate(q_true):
        position, rotation = pose_distance(matrix(result.q[k]), matrix(q))
        assert position <= TOLERANCE + ORACLE_SLACK, k
        assert rotation <= TOLERANCE + ORACLE_SLACK, k
    assert np.all(result.position_error <= TOLERANCE)
    assert np.all(result.rotation_error <= TOLERANCE)


@pytest.mark.parametrize("make, link", [(panda, None), (branchy, "left_tool")])
def test_300_reachable_targets_from_random_starts_all_converge(make, link):
    model, matrix = make()
    rng = np.random.default_rng(19)
    q_true, starts = random_within(model, rng, 300), random_within(model, rng, 300)
    targets = np.array([dq_of_matrix(matrix(q)) for q in q_true])
    options = {} if link is None else {"link": link}
    result = model.ik(targets, q0=starts, seed=4, backend="numba", **options)
    check_at_targets(result, matrix, q_true, model)
    assert np.all((result.seeds >= 1) & (result.seeds <= 200))
    assert result.iterations > 0
    # the pose it reports is the oracle's at its q, up to the sign
    for k in range(0, 300, 37):
        oracle = dq_of_matrix(matrix(result.q[k]))
        np.testing.assert_allclose(result.pose[k] * np.sign(result.pose[k] @ oracle),
                                   oracle, atol=1e-12)


@pytest.mark.parametrize("make, link", [(panda, None), (branchy, "left_tool")])
def test_compiled_and_numpy_agree_on_status_and_reach_the_target(make, link):
    model, matrix = make()
    rng = np.random.default_rng(7)
    q_true, starts = random_within(model, rng, 30), random_within(model, rng, 30)
    targets = np.array([dq_of_matrix(matrix(q)) for q in q_true])
    options = {} if link is None else {"link": link}
    results = {backend: model.ik(targets, q0=starts, seed=1, backend=backend, **options)
               for backend in ("numba", "numpy")}
    for result in results.values():
        check_at_targets(result, matrix, q_true, model)
    # a start that is already a solution: no step, the same answer on both
    at = {backend: model.ik(targets[0], q0=q_true[0], backend=backend, **options)
          for backend in ("numba", "numpy")}
    for result in at.values():
        assert result.status == "converged" and result.seeds == 1 and result.iterations == 0
        np.testing.assert_allclose(result.q, q_true[0], atol=1e-15)
    np.testing.assert_allclose(at["numba"].pose, at["numpy"].pose, atol=1e-15)


def test_a_nearby_start_stays_on_its_branch_single_and_batch():
    chain, matrix = panda()
    rng = np.random.default_rng(5)
    q_true = random_within(chain, rng, 20)
    q_true = np.clip(q_true, chain.lower_limits + 0.05, chain.upper_limits - 0.05)
    targets = np.array([dq_of_matrix(matrix(q)) for q in q_true])
    near = q_true + rng.uniform(-0.02, 0.02, q_true.shape)
    batch = chain.ik(targets, q0=near, backend="numba")
    for k in range(20):
        one = chain.ik(targets[k], q0=near[k], backend="numba")
        assert one.status == batch.status[k] == "converged" and one.seeds == 1
        assert isinstance(one.position_error, float) and one.q.shape == (7,)
        assert pose_distance(matrix(one.q), matrix(q_true[k]))[0] <= TOLERANCE + ORACLE_SLACK
        # seven joints: a solution near the start on the self-motion through
        # q_true, the same one alone as in the batch (the same descent)
        assert np.abs(one.q - q_true[k]).max() < 0.1
        np.testing.assert_allclose(batch.q[k], one.q, atol=1e-6)


def test_the_same_seed_gives_the_same_answer():
    tree, matrix = branchy()
    rng = np.random.default_rng(3)
    targets = np.array([dq_of_matrix(matrix(q)) for q in random_within(tree, rng, 40)])
    first, again = (tree.ik(targets, link="left_tool", seed=9, backend="numba")
                    for _ in range(2))
    np.testing.assert_array_equal(first.q, again.q)
    np.testing.assert_array_equal(first.seeds, again.seeds)
    assert first.iterations == again.iterations


def test_targets_out_of_reach_are_unreachable_and_report_the_closest_pose():
    chain = DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(6, 3))
    positions = 3.5 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    quaternions = rng.normal(size=(6, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    # (seeds given: the numerical search, not the closed form)
    for backend in ("numba", "numpy"):
        result = chain.ik((positions, quaternions), seeds=10, backend=backend)
        assert list(result.status) == ["unreachable"] * 6
        assert np.all((result.q >= chain.lower_limits) & (result.q <= chain.upper_limits))
        assert np.all(result.seeds == 10)
        for k in range(6):
            reached = chain_matrices(LIRL15_ROWS, result.q[k])[-1]
            assert math.isclose(result.position_error[k],
                                np.linalg.norm(reached[:3, 3] - positions[k]),
                                abs_tol=1e-9)
    one = chain.ik((positions[0], quaternions[0]), seeds=10, backend="numba")
    assert one.status == "unreachable" and one.seeds == 10


def test_a_seed_that_does_not_close_in_gives_way_to_the_next():
    """Out of reach, no seed quarters its error in 5 steps for long: each
    stops within a few checks, on both backends alike (without the check a
    seed there runs until its steps no longer move it: 1,289 steps for
    these 40 seeds), and the closest pose is still reported honestly."""
    chain = DHChain.from_yaml(os.path.join(ROOT, "config", "lirl15_dh.yaml"))
    target = np.array([3.5, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0])
    answers = [chain.ik(target, seeds=40, backend=backend) for backend in ("numba", "numpy")]
    for result in answers:
        assert result.status == "unreachable" and result.seeds == 40
        assert result.iterations <= 40 * 2 * 5
        reached = chain_matrices(LIRL15_ROWS, result.q)[-1]
        assert math.isclose(result.position_error, np.linalg.norm(reached[:3, 3] - target[0]),
                            abs_tol=1e-9)
        assert result.position_error >= 3.5 - REACH
    # (one target: both backends draw the same seeds, and take the same steps)
    assert answers[0].iterations == answers[1].iterations


def test_bad_input_gets_the_numpy_backends_message():
    chain, matrix = panda()
    target = dq_of_matrix(matrix(np.full(7, 0.1)))
    for q0 in (np.zeros(6), np.array([0.1] * 6 + [np.nan])):
        for backend in ("numba", "numpy"):
            with pytest.raises(InputError, match="q0"):
                chain.ik(target, q0=q0, backend=backend)
    for backend in ("numba", "numpy"):
        with pytest.raises(InputError, match="not a unit dual quaternion"):
            chain.ik(2.0 * target, q0=np.zeros(7), backend=backend)


def test_beyond_the_limits_is_limited_and_without_limits_converges():
    arm = planar_arm(0.1, 0.5)
    result = arm.ik(planar_target(0.3, 1.0), backend="numba")
    assert result.status == "limited" and 0.1 <= result.q[1] <= 0.5
    free = arm.ik(planar_target(0.3, 1.0), respect_limits=False, backend="numba")
    assert free.status == "converged"
    np.testing.assert_allclose(free.q, [0.3, 1.0], atol=1e-9)
    # the start clipped into the limits, as on the numpy backend
    inside = arm.ik(planar_target(0.3, 0.4), q0=np.array([0.3, 3.0]), backend="numba")
    assert inside.status == "converged"
    np.testing.assert_allclose(inside.q, [0.3, 0.4], atol=1e-9)


def test_a_model_numba_does_not_compile_solves_on_the_numpy_search(monkeypatch):
    monkeypatch.setattr(kernel_set, "COMPILE_MAX", 0)
    chain, matrix = panda()   # (a new chain: nothing compiled kept)
    assert chain.ik_problem().search() is None
    q = np.array([0.1, -0.4, 0.2, -1.8, 0.3, 1.5, 0.6])
    result = chain.ik(dq_of_matrix(matrix(q)), q0=q + 0.01, backend="numba")
    assert result.status == "converged"
    assert pose_distance(matrix(result.q), matrix(q))[0] <= TOLERANCE + ORACLE_SLACK
